# Tests mirror the source layout: tests/<folder>/ holds the tests of the target in <folder>/, one
# GoogleTest executable each (test_<folder with _>). tests/system runs the whole distributed twin.
include(GoogleTest)
set(SCANTWIN_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(SCANTWIN_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# scantwin_test_folder(<folder> LIBS <libs...> [DEFS <defs...>] [DEPENDS <targets...>] [LABEL <label>] [LOCK])
# LABEL: the ctest label instead of <folder> (one value: gtest_discover_tests flattens lists).
# LOCK: the tests open DDS participants; they never run at the same time as each other or the scenario
# suite (two runs that met on one domain saw each other's samples).
function(scantwin_test_folder folder)
  cmake_parse_arguments(A "LOCK" "LABEL" "LIBS;DEFS;DEPENDS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${SCANTWIN_TESTS_DIR}/${folder}/*.cpp)
  string(REPLACE "/" "_" _name "test_${folder}")
  add_executable(${_name} ${_srcs})
  target_link_libraries(${_name} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${_name} PRIVATE
    SCANTWIN_TEST_DATA="${SCANTWIN_TEST_DATA}"
    SCANTWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCANTWIN_BINARY_DIR="${PROJECT_BINARY_DIR}" ${A_DEFS})
  if(A_DEPENDS)
    add_dependencies(${_name} ${A_DEPENDS})
  endif()
  set(_label "${folder}")
  if(A_LABEL)
    set(_label "${A_LABEL}")
  endif()
  set(_props LABELS "${_label}" TIMEOUT 300)
  if(A_LOCK)
    list(APPEND _props RESOURCE_LOCK scantwin_dds_domains)
  endif()
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES ${_props})
endfunction()

add_subdirectory(support)  # scantwin_test_support: checks of a page rendered by headless Chromium

scantwin_test_folder(twin LIBS scantwin_twin)
scantwin_test_folder(twin/io LIBS scantwin_io)
scantwin_test_folder(designer/socp LIBS scantwin_socp scantwin_design_io)
scantwin_test_folder(designer/core LIBS scantwin_design scantwin_design_io scantwin_io)
scantwin_test_folder(designer/io LIBS scantwin_design_io)
scantwin_test_folder(designer/report LIBS scantwin_report scantwin_designer_app scantwin_test_support)
scantwin_test_folder(designer/node LIBS scantwin_designer_node scantwin_twin_node)
scantwin_test_folder(designer/app LIBS scantwin_io DEFS SCANTWIN_DESIGNER_EXE="$<TARGET_FILE:designer>"
                     DEPENDS designer)
scantwin_test_folder(stage_sim/scenario LIBS scantwin_scenario)
scantwin_test_folder(stage_sim/node LIBS scantwin_twin_node)
scantwin_test_folder(stage_sim/app LIBS scantwin_stage_sim_app)
scantwin_test_folder(idl LIBS scantwin_msgs)
scantwin_test_folder(idl/app LIBS scantwin_cli)
scantwin_test_folder(monitor/node LIBS scantwin_monitor_node scantwin_design_io)  # design_io: the strict filter.json reader

if(SCANTWIN_WITH_DDS)
  add_subdirectory(idl/fastdds)     # test_idl_fastdds: real participants, real processes
  add_subdirectory(monitor/regress) # test_monitor_regress and the scenario suite
  scantwin_test_folder(system LIBS scantwin_fastdds scantwin_io scantwin_test_support
    DEFS SCANTWIN_DDS_STAGE_SIM="$<TARGET_FILE:stage_sim>" SCANTWIN_DDS_DESIGNER="$<TARGET_FILE:designer>"
         SCANTWIN_DDS_MONITOR="$<TARGET_FILE:monitor>" SCANTWIN_DDS_TWIN="$<TARGET_FILE:twin>"
    DEPENDS stage_sim designer monitor twin LOCK)
  # DDS-Security and run isolation of `twin run`: secure runs under attack by dds_test_peer.
  scantwin_test_folder(monitor/launcher LIBS scantwin_launcher
    DEFS SCANTWIN_TWIN="$<TARGET_FILE:twin>" SCANTWIN_STAGE_SIM="$<TARGET_FILE:stage_sim>"
         SCANTWIN_DDS_PEER="$<TARGET_FILE:dds_test_peer>"
    DEPENDS twin stage_sim designer monitor dds_test_peer LABEL system LOCK)  # system: whole runs, out of the quick suite
  # The live page (monitor --http): its HTTP edge on real sockets, no DDS (test_monitor_app); the page in
  # headless Chromium against a running `twin run --http` (live_page_chromium, whole run: system).
  scantwin_test_folder(monitor/app LIBS scantwin_live_http)
  add_test(NAME live_page_chromium COMMAND /usr/bin/python3 ${SCANTWIN_TESTS_DIR}/monitor/app/live_page_chromium.py
           $<TARGET_FILE:twin> ${PROJECT_SOURCE_DIR}/scenarios/paper_x_axis.yaml)
  set_tests_properties(live_page_chromium PROPERTIES LABELS "system" TIMEOUT 300 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK scantwin_dds_domains)
endif()

include(${SCANTWIN_TESTS_DIR}/system/multihost.cmake)  # several hosts in network namespaces

scantwin_test_folder(twin/io/mat LIBS scantwin_mat scantwin_io)
if(SCANTWIN_WITH_PYTHON)
  add_subdirectory(python)          # python_scantwin: pytest of the Python module (and the MAT files)
endif()
if(SCANTWIN_WITH_DDS AND SCANTWIN_WITH_CYCLONEDDS AND SCANTWIN_WITH_PYTHON)
  add_subdirectory(interop)         # a Cyclone DDS C subscriber reads a `twin run`
endif()

# The Debian package (cmake/Install.cmake): cpack, dpkg -x into a temporary root, `twin run` and
# `import scantwin` from there (tests/packaging/package_deb.sh); a whole run: system.
if(SCANTWIN_WITH_DDS AND SCANTWIN_WITH_PYTHON)
  add_test(NAME package_deb COMMAND bash ${SCANTWIN_TESTS_DIR}/packaging/package_deb.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_deb PROPERTIES LABELS "system" TIMEOUT 600 RESOURCE_LOCK scantwin_dds_domains)
endif()

# The layer rules (ARCHITECTURE.md), on the sources.
add_test(NAME layers_point_down COMMAND bash ${SCANTWIN_TESTS_DIR}/layers/check_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layers_point_down PROPERTIES LABELS "layers")

# Everything but the Fast DDS layer builds and passes its tests with Fast DDS absent: a second tree
# configured with SCANTWIN_WITH_DDS=OFF and Fast DDS's packages hidden from find_package.
if(SCANTWIN_WITH_DDS)
  add_test(NAME build_without_fastdds
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}/tree_without_dds
                   -P ${SCANTWIN_TESTS_DIR}/layers/build_without_fastdds.cmake)
  set_tests_properties(build_without_fastdds PROPERTIES LABELS "layers" TIMEOUT 3000)
endif()

# Issue 19's hostile inputs against the real executables: exit status, the one stderr line, no output
# and no temporary left behind, under a time and address-space limit (tests/hostile/run_hostile.sh).
add_test(NAME hostile_inputs COMMAND bash ${SCANTWIN_TESTS_DIR}/hostile/run_hostile.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(hostile_inputs PROPERTIES LABELS "hostile" TIMEOUT 600)
if(NOT SCANTWIN_WITH_DDS)
  set_tests_properties(hostile_inputs PROPERTIES ENVIRONMENT "SCANTWIN_HOSTILE_WITHOUT_TWIN=1")
endif()

# The short fuzz run (tests/fuzz/run_fuzz.cmake): its own clang tree with ASan + UBSan + libFuzzer,
# the committed regression inputs replayed, then each harness for SCANTWIN_FUZZ_SECONDS (15) s.
if(NOT SCANTWIN_FUZZ)
  set(SCANTWIN_FUZZ_SECONDS 15 CACHE STRING "seconds per harness of ctest fuzz_short")
  add_test(NAME fuzz_short
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}/tree_fuzz
                   -DSECONDS=${SCANTWIN_FUZZ_SECONDS} -P ${SCANTWIN_TESTS_DIR}/fuzz/run_fuzz.cmake)
  set_tests_properties(fuzz_short PROPERTIES LABELS "fuzz" TIMEOUT 1800)
endif()
