# cmake -DSOURCE_DIR=... -DBINARY_DIR=... [-DSECONDS=N] [-DTARGETS=a;b] -P run_fuzz.cmake
# The short fuzz run of CI (ctest fuzz_short): configures the fuzz tree (clang-14, -DSCANTWIN_FUZZ=ON:
# ASan + UBSan + libFuzzer), builds the harnesses, replays every committed regression input
# (tests/fuzz/regressions/<target>/) once, then fuzzes each target for SECONDS s from its seed corpus
# (tests/fuzz/corpus/<target>/; new inputs go to BINARY_DIR/work/<target>, not into the sources).
# A crash, a leak, a sanitizer report, an uncaught exception or a timeout fails the test; the input
# that did it is in BINARY_DIR/artifacts/ (copy it into regressions/<target>/ with the fix).
foreach(v SOURCE_DIR BINARY_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzz: ${v} not given")
  endif()
endforeach()
if(NOT DEFINED SECONDS)
  set(SECONDS 15)
endif()
set(_all fuzz_csv fuzz_filter_json fuzz_design_yaml fuzz_scenario_yaml fuzz_cbf fuzz_dds_decode)
if(NOT DEFINED TARGETS)
  set(TARGETS ${_all})
endif()
find_program(_clang NAMES clang++-14 clang++)
find_program(_clangc NAMES clang-14 clang)
if(NOT _clang OR NOT _clangc)
  message(FATAL_ERROR "run_fuzz: clang++-14 not found (setup.sh installs clang-14 and libclang-rt-14-dev)")
endif()
find_program(_ccache ccache)
if(_ccache)
  set(_launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${_ccache} -DCMAKE_C_COMPILER_LAUNCHER=${_ccache})
else()
  set(_launcher "")
endif()
# At most 2 jobs: the CI machine and the agents' machine have 2 cores shared with the other tests.
set(_jobs 2)
string(TIMESTAMP _t0 "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR} -DCMAKE_BUILD_TYPE=RelWithDebInfo
                        -DCMAKE_C_COMPILER=${_clangc} -DCMAKE_CXX_COMPILER=${_clang} -DSCANTWIN_FUZZ=ON ${_launcher}
                COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY_DIR} -j${_jobs} --target ${TARGETS} COMMAND_ERROR_IS_FATAL ANY)
string(TIMESTAMP _t1 "%s")
math(EXPR _build_s "${_t1} - ${_t0}")
message(STATUS "run_fuzz: fuzz tree built in ${_build_s} s")
file(MAKE_DIRECTORY ${BINARY_DIR}/artifacts)
foreach(t IN LISTS TARGETS)
  set(_exe ${BINARY_DIR}/tests/fuzz/${t})
  set(_opts -rss_limit_mb=2048 -timeout=10 -artifact_prefix=${BINARY_DIR}/artifacts/${t}-)
  file(GLOB _regressions ${SOURCE_DIR}/tests/fuzz/regressions/${t}/*)
  if(_regressions)
    execute_process(COMMAND ${_exe} ${_opts} ${_regressions} COMMAND_ERROR_IS_FATAL ANY)  # each input once
  endif()
  file(MAKE_DIRECTORY ${BINARY_DIR}/work/${t})
  execute_process(COMMAND ${_exe} ${_opts} -max_total_time=${SECONDS} -print_final_stats=1
                          ${BINARY_DIR}/work/${t} ${SOURCE_DIR}/tests/fuzz/corpus/${t}
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" _execs "${err}")
  string(REGEX MATCHALL "cov: [0-9]+ ft: [0-9]+" _covs "${err}")
  set(_cov "")
  if(_covs)
    list(GET _covs -1 _cov)
  endif()
  if(NOT rc EQUAL 0)
    string(LENGTH "${err}" _len)
    if(_len GREATER 6000)
      math(EXPR _from "${_len} - 6000")
      string(SUBSTRING "${err}" ${_from} 6000 err)
    endif()
    message(FATAL_ERROR "run_fuzz: ${t} failed (${rc}) after ${SECONDS} s:\n${err}")
  endif()
  message(STATUS "run_fuzz: ${t}: ${SECONDS} s, ${_execs}, last ${_cov}, no crash")
endforeach()
