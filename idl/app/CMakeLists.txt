# scantwin_app: what every executable's main shares (process skeleton, signal handling).
add_library(scantwin_app INTERFACE)
target_include_directories(scantwin_app INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_app INTERFACE Threads::Threads)
