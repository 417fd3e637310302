# scantwin_regress: `twin regress` (every scenario as a real multi-process run, expect: blocks, golden
# figures, JUnit). scantwin_twin_node: the twin's realization of a received cascade (axis_filter_chain),
# on which `margins_held` and `binding` are evaluated.
scantwin_library(scantwin_regress scantwin_launcher scantwin_monitor_node scantwin_scenario scantwin_design
                 scantwin_design_io scantwin_twin_node scantwin_fastdds scantwin_app scantwin_cli yaml-cpp)
# `twin regress` without arguments: ./scenarios, the installed ones, then this source tree's (idl/app/data_dirs.h).
target_compile_definitions(scantwin_regress PRIVATE SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SCANTWIN_BUILD_TREE="${PROJECT_BINARY_DIR}")
