# scantwin_socp: our primal-dual interior-point SOCP solver (CHOLMOD normal equations) and CBF I/O.
file(GLOB SOCP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_socp STATIC ${SOCP_SOURCES})
target_include_directories(scantwin_socp PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_socp PUBLIC Eigen3::Eigen SuiteSparse::cholmod)
