# Scenario regression suite (issue 5), only with SCANTWIN_WITH_DDS=ON (tests/CMakeLists.txt).
#   test_regress     unit tests of the expectation parser/evaluation and the JUnit/table output
#   scenario_suite   `twin regress scenarios/ --jobs 2 --junit ...`: every scenario as a real
#                    multi-process run on its own DDS domain (ctest label `scenario`)
file(GLOB _regress_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_regress ${_regress_srcs})
target_link_libraries(test_regress PRIVATE scantwin_monitor tinyxml2 GTest::gtest GTest::gtest_main)
target_compile_definitions(test_regress PRIVATE
  SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
  SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SCANTWIN_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SCANTWIN_TWIN_EXE="$<TARGET_FILE:twin>")
add_dependencies(test_regress twin)
gtest_discover_tests(test_regress DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "regress" TIMEOUT 120)

add_test(NAME scenario_suite
         COMMAND twin regress ${PROJECT_SOURCE_DIR}/scenarios --jobs 2
                 --junit ${CMAKE_CURRENT_BINARY_DIR}/scenarios.junit.xml --out ${CMAKE_CURRENT_BINARY_DIR}/runs)
set_tests_properties(scenario_suite PROPERTIES LABELS "scenario" TIMEOUT 900 RESOURCE_LOCK scantwin_dds_domains)
