# scantwin_fastdds: DDS topic types (fastddsgen, at build time) + the Fast DDS message-bus
# (idl/fastdds/fastdds_bus.cpp). Only built with SCANTWIN_WITH_DDS=ON.
set(_idl ${PROJECT_SOURCE_DIR}/idl/scantwin_msgs.idl)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen)
set(_gen_tmp ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp)
set(_gen_sources ${_gen_dir}/scantwin_msgs.cxx ${_gen_dir}/scantwin_msgsPubSubTypes.cxx)
set(_gen_headers ${_gen_dir}/scantwin_msgs.h ${_gen_dir}/scantwin_msgsPubSubTypes.h)
# -replace: otherwise fastddsgen silently keeps stale files; -cs: case-sensitive names;
# both the output and the temporary directory must exist.
add_custom_command(
  OUTPUT ${_gen_sources} ${_gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir} ${_gen_tmp}
  COMMAND ${FASTDDSGEN} -replace -cs -t ${_gen_tmp} -d ${_gen_dir} ${_idl}
  DEPENDS ${_idl}
  COMMENT "fastddsgen scantwin_msgs.idl"
  VERBATIM)
# Generated code is not ours to lint.
set_source_files_properties(${_gen_sources} PROPERTIES COMPILE_OPTIONS "-w")

file(GLOB IDL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_fastdds STATIC ${IDL_SOURCES} ${_gen_sources} ${_gen_headers})
# The generated headers are public for the raw Fast DDS benchmark (bench/bench_dds_*.cpp).
target_include_directories(scantwin_fastdds PUBLIC ${PROJECT_SOURCE_DIR} ${_gen_dir})

target_link_libraries(scantwin_fastdds PUBLIC scantwin_msgs scantwin_app PRIVATE fastrtps fastcdr)
target_compile_definitions(scantwin_fastdds
  # the profile of the source tree: the last place looked, and only by executables of this build tree
  # (idl/app/data_dirs.h; an installed copy finds share/scantwin next to its bin/)
  PRIVATE SCANTWIN_DDS_PROFILES_FILE="${PROJECT_SOURCE_DIR}/idl/scantwin_dds_profiles.xml"
          SCANTWIN_BUILD_TREE="${PROJECT_BINARY_DIR}"
  INTERFACE SCANTWIN_HAVE_DDS=1)
