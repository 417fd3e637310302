# Fast DDS tests (only with SCANTWIN_WITH_DDS=ON): real participants, real processes,
# each on a private domain id (tests/dds/dds_test_util.h), each with a ctest timeout.
add_executable(dds_test_peer peer/dds_test_peer.cpp)
target_link_libraries(dds_test_peer PRIVATE scantwin_idl CLI11::CLI11)

file(GLOB _dds_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_dds ${_dds_test_srcs})
target_link_libraries(test_dds PRIVATE scantwin_idl GTest::gtest GTest::gtest_main)
add_dependencies(test_dds dds_test_peer)
target_compile_definitions(test_dds PRIVATE
  SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
  SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SCANTWIN_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SCANTWIN_DDS_PEER="$<TARGET_FILE:dds_test_peer>")
# RESOURCE_LOCK: tests that open DDS participants never run at the same time as each other or the
# scenario suite. Their domain ids are hashed (100..199) and the suite picks its own; two runs that
# met on one domain saw each other's samples (a late-joiner test got a scenario's filter set, and a
# scenario's twin rejected a test peer's set).
gtest_discover_tests(test_dds DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds" TIMEOUT 300 RESOURCE_LOCK scantwin_dds_domains)

# ---- the distributed twin's processes (stage 2 of issue 4) ---------------------------------
# The real `stage_sim` / `designer` programs once their main.cpp dispatch `serve`; until then
# the shims with exactly that dispatch line.
set(_dds_exes "")
foreach(_p stage_sim designer)
  set(_main ${PROJECT_SOURCE_DIR}/${_p}/main.cpp)
  set(_has_serve FALSE)
  if(EXISTS ${_main})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_main})  # re-check when main.cpp changes
  endif()
  if(TARGET ${_p} AND EXISTS ${_main})
    file(READ ${_main} _txt)
    string(FIND "${_txt}" "run_${_p}_serve" _pos)
    if(NOT _pos EQUAL -1)
      set(_has_serve TRUE)
    endif()
  endif()
  string(TOUPPER ${_p} _P)
  if(_has_serve)
    list(APPEND _dds_exes SCANTWIN_DDS_${_P}="$<TARGET_FILE:${_p}>")
    add_dependencies(test_dds ${_p})
  else()
    add_executable(dds_${_p}_shim shim/${_p}_serve_shim.cpp)
    target_link_libraries(dds_${_p}_shim PRIVATE scantwin_${_p})
    list(APPEND _dds_exes SCANTWIN_DDS_${_P}="$<TARGET_FILE:dds_${_p}_shim>")
    add_dependencies(test_dds dds_${_p}_shim)
  endif()
endforeach()
target_link_libraries(test_dds PRIVATE scantwin_stage_sim scantwin_designer scantwin_monitor)
target_compile_definitions(test_dds PRIVATE ${_dds_exes}
  SCANTWIN_DDS_MONITOR="$<TARGET_FILE:monitor>" SCANTWIN_DDS_TWIN="$<TARGET_FILE:twin>")
add_dependencies(test_dds monitor twin)
