# Tests mirror the source layout; each folder is one GoogleTest executable.
include(GoogleTest)
set(SCANTWIN_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# scantwin_add_test_folder(<folder> <libs...>): one gtest executable from tests/<folder>/*.cpp
function(scantwin_add_test_folder folder)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  string(REPLACE "/" "_" _name "test_${folder}")
  add_executable(${_name} ${_srcs})
  target_link_libraries(${_name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${_name} PRIVATE
    SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
    SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCANTWIN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${folder}" TIMEOUT 300)
endfunction()

scantwin_add_test_folder(twin scantwin_twin)
scantwin_add_test_folder(io scantwin_io)
scantwin_add_test_folder(socp scantwin_socp)
scantwin_add_test_folder(designer scantwin_designer)
scantwin_add_test_folder(stage_sim scantwin_stage_sim)
scantwin_add_test_folder(report scantwin_report)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(SCANTWIN_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
if(SCANTWIN_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regress/CMakeLists.txt)
  add_subdirectory(regress)
endif()
