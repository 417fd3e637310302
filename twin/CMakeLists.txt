# scantwin_twin: the twin's physics and shared numerics. Pure C++: no DDS, no file I/O.
file(GLOB TWIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_twin STATIC ${TWIN_SOURCES})
target_include_directories(scantwin_twin PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_twin PUBLIC Eigen3::Eigen PkgConfig::FFTW3)
