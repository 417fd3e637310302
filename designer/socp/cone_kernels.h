// Inline per-block cone arithmetic shared by the cone passes (cones.cpp) and the normal-equation
// backend's fused passes (kkt_cholmod.cpp). Formulas: see cones.h.
#pragma once

#include <cmath>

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

}  // namespace scantwin::socp::kernels
