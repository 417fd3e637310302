// Test helpers: the twin's fast loop paths run side by side with their dense references
// (the plant's exact discrete state space, the dense closed loop), recording the largest
// deviation and the largest reference value so a test can bound the relative error.
#pragma once

#include <algorithm>
#include <random>

#include "twin/closed_loop.h"

namespace scantwin::test {

struct MaxDeviation {
  double max_err = 0.0;  // max |fast - reference| over all steps and outputs
  double max_ref = 0.0;  // max |reference|
};

// StructuredPlant vs x+ = A x + B u, y = C x, driven by N(0, 10) inputs from `seed`;
// after_step(k) runs after step k (a test may copy or reset the plant there).
template <class AfterStep>
MaxDeviation compare_with_discrete(twin::StructuredPlant& sp, const twin::DiscreteStateSpace& d, unsigned seed,
                                   int steps, AfterStep after_step) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.states());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 10.0);
  MaxDeviation m;
  for (int k = 0; k < steps; ++k) {
    Vec6 u;
    for (int i = 0; i < 6; ++i) u[i] = n(rng);
    const Eigen::VectorXd y_ref = d.C * x;
    const Vec6 y = sp.output();
    m.max_err = std::max(m.max_err, (y - y_ref).cwiseAbs().maxCoeff());
    m.max_ref = std::max(m.max_ref, y_ref.cwiseAbs().maxCoeff());
    x = d.A * x + d.B * u;
    sp.step(u);
    after_step(k);
  }
  return m;
}

// ClosedLoop vs the dense closed loop on the tracking error; inputs(k, r, f) sets step k's
// reference r and input force f (both zero on entry).
template <class Inputs>
MaxDeviation compare_with_dense(twin::ClosedLoop& loop, const twin::DenseClosedLoop& cl, int steps, Inputs inputs) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(cl.A.rows());
  twin::ClosedLoop::Sample out;
  MaxDeviation m;
  for (int k = 0; k < steps; ++k) {
    Vec6 r = Vec6::Zero(), f = Vec6::Zero();
    inputs(k, r, f);
    Eigen::Matrix<double, 12, 1> w;
    w << r, f;
    const Eigen::VectorXd e_ref = cl.Ce * x + cl.De * w;
    loop.step(r, Vec6::Zero(), f, out);
    m.max_err = std::max(m.max_err, (out.error_count - e_ref).cwiseAbs().maxCoeff());
    m.max_ref = std::max(m.max_ref, e_ref.cwiseAbs().maxCoeff());
    x = cl.A * x + cl.B * w;
  }
  return m;
}

}  // namespace scantwin::test
