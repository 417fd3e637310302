# scantwin_socp: our primal-dual interior-point SOCP solver (CHOLMOD normal equations) and CBF I/O.
file(GLOB SOCP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scantwin_socp STATIC ${SOCP_SOURCES})
target_include_directories(scantwin_socp PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scantwin_socp PUBLIC Eigen3::Eigen SuiteSparse::cholmod)
# SuiteSparseQR (presolve.cpp: rank of A'); Debian's libsuitesparse-dev ships it next to CHOLMOD.
find_library(SCANTWIN_SPQR_LIBRARY NAMES spqr REQUIRED)
target_link_libraries(scantwin_socp PUBLIC ${SCANTWIN_SPQR_LIBRARY})
# SuiteSparse's LDL and AMD (kkt_sparse.cpp: the full KKT system); also in libsuitesparse-dev.
find_library(SCANTWIN_LDL_LIBRARY NAMES ldl REQUIRED)
find_library(SCANTWIN_AMD_LIBRARY NAMES amd REQUIRED)
target_link_libraries(scantwin_socp PUBLIC ${SCANTWIN_LDL_LIBRARY} ${SCANTWIN_AMD_LIBRARY})

# SCANTWIN_SOCP_NATIVE: compile the per-cone passes (functions marked SCANTWIN_SOCP_HOT, target.h) for
# AVX2 if the build machine has it. Safe by default because setup.sh always builds from source on the
# machine that runs the code; turn it OFF for a binary that must run on CPUs without AVX2.
# Deliberately not -march=native for the whole library: that changes Eigen's alignment and heap-block
# scheme (EIGEN_MAX_ALIGN_BYTES 16 -> 64) against the rest of the program (a vector allocated here and
# freed elsewhere corrupts the heap), and forcing them back breaks Eigen's own AVX-512 kernels.
option(SCANTWIN_SOCP_NATIVE "Compile scantwin_socp's per-cone passes for AVX2 if the build machine has it" ON)
if(SCANTWIN_SOCP_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND
   CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  include(CheckCXXSourceRuns)
  check_cxx_source_runs("
    __attribute__((target(\"avx2\"))) static double twice(double x) { return 2.0 * x; }
    int main() { return __builtin_cpu_supports(\"avx2\") && twice(1.0) == 2.0 ? 0 : 1; }"
    SCANTWIN_BUILD_MACHINE_HAS_AVX2)
  if(SCANTWIN_BUILD_MACHINE_HAS_AVX2)
    target_compile_definitions(scantwin_socp PRIVATE SCANTWIN_SOCP_AVX2)
  endif()
endif()
