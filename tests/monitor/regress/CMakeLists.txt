# The scenario regression suite (only with SCANTWIN_WITH_DDS=ON):
#   test_monitor_regress  unit tests of the expectation parser/evaluation and the JUnit/table output
#   scenario_suite        `twin regress scenarios/ --jobs 2 --junit ...`: every scenario as a real
#                         multi-process run on its own DDS domain (ctest label `scenario`)
scantwin_test_folder(monitor/regress LIBS scantwin_regress tinyxml2 DEFS SCANTWIN_TWIN_EXE="$<TARGET_FILE:twin>"
                     DEPENDS twin)

add_test(NAME scenario_suite
         COMMAND twin regress ${PROJECT_SOURCE_DIR}/scenarios --jobs 2
                 --junit ${CMAKE_CURRENT_BINARY_DIR}/scenarios.junit.xml --out ${CMAKE_CURRENT_BINARY_DIR}/runs)
set_tests_properties(scenario_suite PROPERTIES LABELS "scenario" TIMEOUT 900 RESOURCE_LOCK scantwin_dds_domains)
