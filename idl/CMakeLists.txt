# scantwin_msgs: the plain message types, the bus interface, the in-process bus (header-only,
# no middleware). The Fast DDS implementation is idl/fastdds (only with SCANTWIN_WITH_DDS); the
# process skeleton shared by the executables is idl/app.
add_library(scantwin_msgs INTERFACE)
target_include_directories(scantwin_msgs INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_msgs INTERFACE Eigen3::Eigen Threads::Threads)
if(SCANTWIN_WITH_DDS)
  add_subdirectory(fastdds)
endif()
add_subdirectory(app)
