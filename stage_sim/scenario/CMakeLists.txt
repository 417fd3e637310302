# scantwin_scenario: the strict scenario YAML loader (twin::Scenario, OperationParams, expect: kept raw).
scantwin_library(scantwin_scenario scantwin_twin scantwin_io yaml-cpp)
