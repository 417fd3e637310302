# The live page's HTTP edge (live_http.h): cpp-httplib from Debian (libcpp-httplib-dev), read-only.
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
scantwin_library(scantwin_live_http scantwin_monitor_node PkgConfig::CPPHTTPLIB Threads::Threads)
# The `monitor` process and the `twin` launcher (`twin run`, `twin regress`), in build/monitor/.
scantwin_executable(monitor monitor SOURCES monitor_main.cpp
                    LIBS scantwin_monitor_node scantwin_live_http scantwin_fastdds scantwin_app scantwin_cli)
scantwin_executable(twin monitor SOURCES twin_main.cpp
                    LIBS scantwin_regress scantwin_launcher scantwin_live_http scantwin_cli)
add_dependencies(twin monitor stage_sim designer)
target_compile_definitions(twin PRIVATE
  SCANTWIN_MONITOR_EXE="$<TARGET_FILE:monitor>"
  SCANTWIN_STAGE_SIM_EXE="$<TARGET_FILE:stage_sim>"
  SCANTWIN_DESIGNER_EXE="$<TARGET_FILE:designer>"
  SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCANTWIN_BUILD_TREE="${PROJECT_BINARY_DIR}")  # the last place a bare scenario name is looked up
