// Inline per-block cone arithmetic shared by the cone passes (cones.cpp) and the normal-equation
// backend's fused passes (kkt_cholmod.cpp). Formulas: see cones.h.
#pragma once

#include <cmath>

#include "designer/socp/target.h"
#if defined(SCANTWIN_SOCP_AVX2)
#include <immintrin.h>
#endif

namespace scantwin::socp::kernels {

// u0^2 - ||u1||^2 computed as (u0 - ||u1||)(u0 + ||u1||) to avoid cancellation near the boundary.
inline double soc_residual(const double* u, int q) {
  double n2 = 0.0;
  for (int i = 1; i < q; ++i) n2 += u[i] * u[i];
  const double nrm = std::sqrt(n2);
  return (u[0] - nrm) * (u[0] + nrm);
}

// Arithmetic-form Wbar (sign = +1) or Wbar^{-1} = J Wbar J (sign = -1), times factor, on one block.
// out may alias u.
inline void apply_wbar(const double* w, int q, double factor, double sign, double inv_1pa, const double* u,
                       double* out) {
  const double a = w[0];
  if (q == 3) {  // the CCP shape: unrolled
    const double u0 = u[0], qu1 = w[1] * u[1] + w[2] * u[2];
    const double coef = sign * u0 + qu1 * inv_1pa;
    out[0] = factor * (a * u0 + sign * qu1);
    out[1] = factor * (u[1] + coef * w[1]);
    out[2] = factor * (u[2] + coef * w[2]);
    return;
  }
  const double u0 = u[0];
  double qu1 = 0.0;
  for (int i = 1; i < q; ++i) qu1 += w[i] * u[i];
  const double coef = sign * u0 + qu1 * inv_1pa;
  out[0] = factor * (a * u0 + sign * qu1);
  for (int i = 1; i < q; ++i) out[i] = factor * (u[i] + coef * w[i]);
}

// ---- Four 3-dim cones side by side (one vector lane per cone, component-major), for the 4-cone groups
// of the square-root and division heavy passes. Each lane does exactly the operations of the scalar code,
// in the same order (no fused multiply-adds: target.h; sqrt and division are correctly rounded either
// way), so results are bit-identical; one instruction serves 4 cones with AVX2 (2 x 2 with SSE2).
// GCC/Clang vector extension; passed by reference so that the 32-byte type never crosses a function
// boundary in registers (that ABI differs with and without AVX).
typedef double Lane4 __attribute__((vector_size(32)));
// The same vector at any 8-byte aligned address (unaligned vector load / store, no memcpy: GCC expands a
// memcpy through the stack in 16-byte pieces, and reading those back as one 32-byte vector stalls).
typedef double Lane4u __attribute__((vector_size(32), aligned(8), may_alias));
struct Cones4 {
  Lane4 v[3];  // v[i][c] = component i of cone c
};
// Two-vector shuffle of Lane4s, result lane k = element i_k of the concatenation (a, b).
#if defined(__clang__)
#define SCANTWIN_SHUFFLE4(a, b, i0, i1, i2, i3) __builtin_shufflevector(a, b, i0, i1, i2, i3)
#else
typedef long long Mask4 __attribute__((vector_size(32)));
#define SCANTWIN_SHUFFLE4(a, b, i0, i1, i2, i3) __builtin_shuffle(a, b, Mask4{i0, i1, i2, i3})
#endif
// Writes the 4 cones' 3-vectors to p, p + 3, p + 6, p + 9 (rows of 4 consecutive 3-dim cones): a 3 x 4
// transpose by 6 two-vector shuffles (vperm2f128 / vshufpd with AVX2) and 3 unaligned vector stores.
SCANTWIN_SOCP_HOT inline void store_cones4(const Cones4& u, double* p) {
  const Lane4 x = SCANTWIN_SHUFFLE4(u.v[0], u.v[1], 0, 4, 2, 6);  // c0.0 c0.1 c2.0 c2.1
  const Lane4 y = SCANTWIN_SHUFFLE4(u.v[2], u.v[0], 0, 5, 2, 7);  // c0.2 c1.0 c2.2 c3.0
  const Lane4 z = SCANTWIN_SHUFFLE4(u.v[1], u.v[2], 1, 5, 3, 7);  // c1.1 c1.2 c3.1 c3.2
  const Lane4 a = SCANTWIN_SHUFFLE4(x, y, 0, 1, 4, 5);
  const Lane4 b = SCANTWIN_SHUFFLE4(z, x, 0, 1, 6, 7);
  const Lane4 c = SCANTWIN_SHUFFLE4(y, z, 2, 3, 6, 7);
  *reinterpret_cast<Lane4u*>(p) = a;
  *reinterpret_cast<Lane4u*>(p + 4) = b;
  *reinterpret_cast<Lane4u*>(p + 8) = c;
}
// The inverses: 4 consecutive 3-dim cones' rows at p (component-major lanes), 4 consecutive scalars.
SCANTWIN_SOCP_HOT inline void load_cones4(const double* p, Cones4& u) {
  // c0.0 c0.1 c0.2 c1.0 | c1.1 c1.2 c2.0 c2.1 | c2.2 c3.0 c3.1 c3.2
  const Lane4 a = *reinterpret_cast<const Lane4u*>(p), b = *reinterpret_cast<const Lane4u*>(p + 4),
              c = *reinterpret_cast<const Lane4u*>(p + 8);
  const Lane4 x = SCANTWIN_SHUFFLE4(a, b, 0, 1, 6, 7);  // c0.0 c0.1 c2.0 c2.1
  const Lane4 y = SCANTWIN_SHUFFLE4(a, c, 2, 3, 4, 5);  // c0.2 c1.0 c2.2 c3.0
  const Lane4 z = SCANTWIN_SHUFFLE4(b, c, 0, 1, 6, 7);  // c1.1 c1.2 c3.1 c3.2
  u.v[0] = SCANTWIN_SHUFFLE4(x, y, 0, 5, 2, 7);
  u.v[1] = SCANTWIN_SHUFFLE4(x, z, 1, 4, 3, 6);
  u.v[2] = SCANTWIN_SHUFFLE4(y, z, 0, 5, 2, 7);
}
SCANTWIN_SOCP_HOT inline void load4(const double* p, Lane4& u) { u = *reinterpret_cast<const Lane4u*>(p); }
SCANTWIN_SOCP_HOT inline void store4(const Lane4& u, double* p) { *reinterpret_cast<Lane4u*>(p) = u; }
// u'v per lane, summed as ((u0 v0 + u1 v1) + u2 v2) like the scalar loops that start from 0.
SCANTWIN_SOCP_HOT inline void dot3_4(const Cones4& u, const Cones4& v, Lane4& out) {
  const Lane4 zero = {0.0, 0.0, 0.0, 0.0};
  out = ((zero + u.v[0] * v.v[0]) + u.v[1] * v.v[1]) + u.v[2] * v.v[2];
}
// True if every lane of a comparison result (Lane4 op Lane4: all bits set per true lane) is true: one
// sign-bit mask instead of four extractions and branches.
template <class Mask>
SCANTWIN_SOCP_HOT inline bool all4(const Mask& m) {
#if defined(SCANTWIN_SOCP_AVX2)
  return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) == 0xF;
#else
  return m[0] && m[1] && m[2] && m[3];
#endif
}
SCANTWIN_SOCP_HOT inline void sqrt4(const Lane4& x, Lane4& out) {
#if defined(SCANTWIN_SOCP_AVX2)
  out = reinterpret_cast<Lane4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
#else
  for (int c = 0; c < 4; ++c) out[c] = std::sqrt(x[c]);
#endif
}
// apply_wbar for q = 3 on 4 cones (same operations per lane); out may alias u.
SCANTWIN_SOCP_HOT inline void apply_wbar4(const Cones4& w, const Lane4& factor, double sign, const Lane4& inv_1pa, const Cones4& u,
                        Cones4& out) {
  const Lane4 u0 = u.v[0], qu1 = w.v[1] * u.v[1] + w.v[2] * u.v[2];
  const Lane4 coef = sign * u0 + qu1 * inv_1pa;
  out.v[0] = factor * (w.v[0] * u0 + sign * qu1);
  out.v[1] = factor * (u.v[1] + coef * w.v[1]);
  out.v[2] = factor * (u.v[2] + coef * w.v[2]);
}

}  // namespace scantwin::socp::kernels
