# CLI tests: run the real `designer` executable and check exit codes, stderr and output files.
if(NOT TARGET designer)
  return()
endif()
file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_cli ${_cli_srcs})
target_link_libraries(test_cli PRIVATE scantwin_io GTest::gtest GTest::gtest_main)
add_dependencies(test_cli designer)
target_compile_definitions(test_cli PRIVATE
  SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
  SCANTWIN_DESIGNER_EXE="$<TARGET_FILE:designer>")
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cli" TIMEOUT 300)
