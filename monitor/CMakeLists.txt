# monitor/: the operator's side of the distributed twin (issue 4), only with SCANTWIN_WITH_DDS=ON.
#   scantwin_monitor  node logic (monitor_node.*) and the launcher (launcher.*), no Fast DDS header
#   monitor           the monitor process (monitor_main.cpp)
#   twin              the launcher `twin run SCENARIO` (twin_main.cpp)
if(NOT SCANTWIN_WITH_DDS)
  return()
endif()
file(GLOB MONITOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER MONITOR_SOURCES EXCLUDE REGEX ".*_main\\.cpp$")
add_library(scantwin_monitor STATIC ${MONITOR_SOURCES})
target_include_directories(scantwin_monitor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_monitor PUBLIC scantwin_idl nlohmann_json::nlohmann_json)

add_executable(monitor monitor_main.cpp)
target_link_libraries(monitor PRIVATE scantwin_monitor CLI11::CLI11)

add_executable(twin twin_main.cpp)
target_link_libraries(twin PRIVATE scantwin_monitor CLI11::CLI11)
set(_exe_defs SCANTWIN_MONITOR_EXE="$<TARGET_FILE:monitor>")
add_dependencies(twin monitor)
foreach(_t stage_sim designer)
  string(TOUPPER ${_t} _T)
  if(TARGET ${_t})
    list(APPEND _exe_defs SCANTWIN_${_T}_EXE="$<TARGET_FILE:${_t}>")
    add_dependencies(twin ${_t})
  else()
    list(APPEND _exe_defs SCANTWIN_${_T}_EXE="")
  endif()
endforeach()
target_compile_definitions(twin PRIVATE ${_exe_defs})

# `twin regress` (issue 5: monitor/regress.*, monitor/expectations.*): the scenario loader, the
# designer's constraint check and design.yaml loader, yaml-cpp for the expect: blocks.
target_link_libraries(scantwin_monitor PUBLIC scantwin_stage_sim scantwin_designer yaml-cpp)
# run_report.*: the HTML page of every run (monitor/report).
target_link_libraries(scantwin_monitor PUBLIC scantwin_report)
