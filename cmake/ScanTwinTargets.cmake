# scantwin_library(<name> <deps...>): a static library of the current folder's *.cpp (main.cpp and
# *_main.cpp excluded), headers included as "folder/file.h" from the project root.
function(scantwin_library name)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(FILTER _srcs EXCLUDE REGEX "(/main|_main)\\.cpp$")
  add_library(${name} STATIC ${_srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

# scantwin_executable(<name> <output folder> <sources> LIBS <libs...>): the executables keep their
# documented paths build/<folder>/<name> (README, setup.sh).
function(scantwin_executable name folder)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${folder})
endfunction()
