# libFuzzer harnesses (clang, ASan + UBSan), built only in the fuzz tree (-DSCANTWIN_FUZZ=ON, see
# tests/fuzz/README.md); every library of that tree is instrumented by the flags of the top-level
# CMakeLists. Target fuzz_all builds them all.
function(scantwin_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all ${name})
endfunction()

add_custom_target(fuzz_all)
scantwin_fuzzer(fuzz_csv scantwin_io)
scantwin_fuzzer(fuzz_filter_json scantwin_io)
scantwin_fuzzer(fuzz_design_yaml scantwin_design_io)
scantwin_fuzzer(fuzz_scenario_yaml scantwin_scenario)
scantwin_fuzzer(fuzz_cbf scantwin_design_io)
if(SCANTWIN_WITH_DDS)
  # The bus's translation unit is compiled into the harness (its decode path is internal): the
  # generated types and Fast DDS come from scantwin_fastdds's usage requirements.
  scantwin_fuzzer(fuzz_dds_decode scantwin_fastdds fastrtps fastcdr)
  target_compile_definitions(fuzz_dds_decode PRIVATE
    SCANTWIN_DDS_PROFILES_FILE="${PROJECT_SOURCE_DIR}/idl/scantwin_dds_profiles.xml"
    SCANTWIN_BUILD_TREE="${PROJECT_BINARY_DIR}")
endif()
