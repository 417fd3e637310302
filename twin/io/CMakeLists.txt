# scantwin_io: readers/writers of the files in shared/spec/data-formats.md and scenario YAML helpers.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_io STATIC ${IO_SOURCES})
target_include_directories(scantwin_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_io PUBLIC scantwin_twin nlohmann_json::nlohmann_json yaml-cpp)
