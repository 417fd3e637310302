// CCP-shaped SOCP generator for the SOCP benchmark (paper sec. 3.5, eqs. 26-28, linearized at a previous
// iterate (rho0, eta0)): per frequency point w_k three 3-dimensional cones
//   | w F_d(j w_k, eta) |  <=  Re( conj(u_k) / |u_k| * (L(j w_k) F_n(j w_k, rho) + c F_d(j w_k, eta)) ),
//     (26) w = |W_S(j w_k)|, c = 1;   (27) w = r_m, c = sigma;   (28) w = r_g(j w_k), c = 1,
// with u_k the bracket evaluated at (rho0, eta0), F_n, F_d of eq. (1) (affine in rho resp. eta), plus
// the linear rows (22): eta >= 0, rho - beta eta >= 0, rho <= 1. Objective: minimize -sum rho.
// Several filters (one per simulated axis/loop, own (rho, eta), own cones) can be stacked into one
// problem: the normal matrix is then block sparse. Synthetic loop L(s) = (w_c/s)^2 (1 + s/w_z)/(1 + s/w_p).
// Header-only so the benchmark and its export share it; it lives in bench/ (not a library API).
#pragma once

#include <Eigen/SparseCore>
#include <cmath>
#include <complex>
#include <vector>

#include "designer/socp/problem.h"

namespace scantwin::bench {

struct CcpShape {
  int frequency_points = 100;  // N
  int filters = 1;             // variables = 2 * filters
};

inline socp::Problem make_ccp_problem(const CcpShape& shape) {
  using cd = std::complex<double>;
  const int N = shape.frequency_points, F = shape.filters;
  const double two_pi = 2.0 * M_PI;
  const double beta = 2.0;                     // eq. (22), 6 dB minimum peak gain
  const double gm = 2.0, pm = 30.0 * M_PI / 180.0;  // gain margin (6 dB), phase margin (rad)
  const double sigma = (gm * gm - 1.0) / (2.0 * gm * (gm * std::cos(pm) - 1.0));               // eq. (14)
  const double rm = ((gm - 1.0) * (gm - 1.0) + 2.0 * gm * (1.0 - std::cos(pm))) /
                    (2.0 * gm * (gm * std::cos(pm) - 1.0));                                   // eq. (15)
  const double rho0 = 0.02, eta0 = 0.005;      // previous CCP iterate
  std::vector<Eigen::Triplet<double>> T;
  socp::Problem P;
  const int l = 3 * F, m = l + 9 * N * F;
  P.num_nonneg = l;
  P.soc_dims.assign(3 * N * F, 3);
  P.c = Eigen::VectorXd::Zero(2 * F);
  P.h = Eigen::VectorXd::Zero(m);
  T.reserve(4 * F + 6 * N * F);
  for (int f = 0; f < F; ++f) {
    const int ir = 2 * f, ie = 2 * f + 1;  // rho_f, eta_f
    P.c[ir] = -1.0;
    // Linear rows as G x + s = h: -eta <= 0, -(rho - beta eta) <= 0, rho <= 1.
    T.emplace_back(3 * f, ie, -1.0);
    T.emplace_back(3 * f + 1, ir, -1.0);
    T.emplace_back(3 * f + 1, ie, beta);
    T.emplace_back(3 * f + 2, ir, 1.0);
    P.h[3 * f + 2] = 1.0;
    // Filter and loop of this axis (spread over the stack deterministically).
    const double frac = F > 1 ? static_cast<double>(f) / (F - 1) : 0.0;
    const double wn = two_pi * (6.54 * std::pow(4.0, frac));        // 6.5 .. 26 Hz
    const double wc = two_pi * (30.0 * std::pow(2.0, frac));        // 30 .. 60 Hz crossover
    const double wz = wc / 2.5, wp = wc * 2.5;
    // |W_S| = alpha * d(w): disturbance-spectrum shape peaked at wn; alpha set below so that the
    // linearized (26) holds at (rho0, eta0) with 10 % margin at its tightest point.
    auto dist = [&](double w) { return 0.05 + 1.0 / (1.0 + std::pow((w - wn) / (0.15 * wn), 2)); };
    std::vector<double> wk(N);
    for (int k = 0; k < N; ++k) wk[k] = two_pi * std::pow(10.0, std::log10(1.0) + 3.0 * k / std::max(1, N - 1));
    auto loop = [&](double w) {
      const cd s(0.0, w);
      return (wc * wc) / (s * s) * (1.0 + s / wz) / (1.0 + s / wp);
    };
    auto Fn = [&](double w, double rho) { return cd(wn * wn - w * w, 2.0 * rho * wn * w); };
    auto Fd = [&](double w, double eta) { return cd(wn * wn - w * w, 2.0 * eta * wn * w); };
    double alpha = INFINITY;
    for (int k = 0; k < N; ++k) {
      const double w = wk[k];
      const cd u = loop(w) * Fn(w, rho0) + Fd(w, eta0);
      alpha = std::min(alpha, std::abs(u) / (dist(w) * std::abs(Fd(w, eta0))));
    }
    alpha *= 0.9;
    for (int k = 0; k < N; ++k) {
      const double w = wk[k];
      const cd L = loop(w);
      const double scale = 1.0 / (std::abs(wn * wn - w * w) + 2.0 * wn * w);  // ~ |F_d|, keeps rows O(1)
      const double rg = 0.5 * std::abs(L * Fn(w, rho0) / Fd(w, eta0));     // eq. (17), lambda = 0.5
      const double weights[3] = {alpha * dist(w), rm, rg};
      const double cs[3] = {1.0, sigma, 1.0};
      for (int j = 0; j < 3; ++j) {
        const int row = l + 9 * (N * f + k) + 3 * j;
        const cd u = L * Fn(w, rho0) + cs[j] * Fd(w, eta0);
        const cd ph = std::conj(u) / std::abs(u);
        // t = Re(ph (L F_n(rho) + c F_d(eta))) = t0 + t_rho rho + t_eta eta
        const double t0 = std::real(ph * (L * (wn * wn - w * w) + cs[j] * (wn * wn - w * w)));
        const double tr = std::real(ph * L * cd(0.0, 2.0 * wn * w));
        const double te = std::real(ph * cs[j] * cd(0.0, 2.0 * wn * w));
        // cone rows: (t, Re a, Im a) = A x + b in Q  ->  G = -A, h = b (scaled by 'scale' > 0)
        T.emplace_back(row, ir, -scale * tr);
        T.emplace_back(row, ie, -scale * te);
        P.h[row] = scale * t0;
        P.h[row + 1] = scale * weights[j] * (wn * wn - w * w);
        T.emplace_back(row + 2, ie, -scale * weights[j] * 2.0 * wn * w);
      }
    }
  }
  P.G.resize(m, 2 * F);
  P.G.setFromTriplets(T.begin(), T.end());
  P.G.prune(0.0);
  P.A.resize(0, 2 * F);
  P.b.resize(0);
  return P;
}

}  // namespace scantwin::bench
