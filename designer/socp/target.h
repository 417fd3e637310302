// SCANTWIN_SOCP_HOT: marks the per-cone passes of the solver (one loop over all cones each) so that they
// are compiled for AVX2 when the build machine has it (CMake option SCANTWIN_SOCP_NATIVE, on by default;
// setup.sh always builds on the machine that runs the code). Only these functions get the wider
// instruction set, through a function attribute: the rest of the library, and Eigen's own alignment and
// allocation choices (fixed by the preprocessor, e.g. __AVX__), stay those of the portable build, which
// the rest of the program shares. "avx2" without "fma": no fused multiply-adds, so the arithmetic rounds
// exactly as in the portable build (Eigen code inlined here keeps its SSE2 packets and summation order).
#pragma once

#if defined(SCANTWIN_SOCP_AVX2)
#define SCANTWIN_SOCP_HOT __attribute__((target("avx2")))
#else
#define SCANTWIN_SOCP_HOT
#endif
// SCANTWIN_SOCP_HOT_INLINE: a named piece of one hot pass (e.g. a member of ResidualPass, termination.cpp),
// forced inline into it as a lambda would be, so that the pass's running sums stay in registers.
#define SCANTWIN_SOCP_HOT_INLINE SCANTWIN_SOCP_HOT __attribute__((always_inline)) inline
