# scantwin_app: what every DDS process's main shares (process skeleton, signal handling).
add_library(scantwin_app INTERFACE)
target_include_directories(scantwin_app INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_app INTERFACE Threads::Threads)
# scantwin_cli: every executable's command-line prologue and exit-status mapping (idl/app/cli.h);
# the Fast DDS options from its flags are idl/fastdds/dds_cli.h (scantwin_fastdds).
add_library(scantwin_cli INTERFACE)
target_include_directories(scantwin_cli INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_cli INTERFACE CLI11::CLI11 scantwin_io)
