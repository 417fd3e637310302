#include "twin/stability.h"

#include <cmath>

#include "twin/closed_loop.h"
#include "twin/lti.h"
#include "twin/scenario.h"

namespace scantwin::twin {

ModelStability closed_loop_stability(const Scenario& model, const std::array<FilterChain, kNumAxes>& filters) {
  const double Ts = model.control_period_s();
  std::array<DiscreteStateSpace, kNumAxes> Fa;
  for (int l = 0; l < kNumAxes; ++l) Fa[l] = filter_chain_state_space(filters[l], Ts);
  const DenseClosedLoop cl = dense_closed_loop_of_axis_filters(model, Fa);
  ModelStability m;
  m.states = static_cast<int>(cl.A.rows());
  const Eigen::VectorXcd ev = eigenvalues_balanced(cl.A);  // twin/lti.h: balanced, exact similarity
  cdouble slowest = 0.0;
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (std::abs(ev(i)) > m.spectral_radius) {
      m.spectral_radius = std::abs(ev(i));
      slowest = ev(i);
    }
  m.slowest_f_hz = std::abs(std::arg(slowest)) / (2.0 * M_PI * Ts);
  m.slowest_decay_per_s = -std::log(m.spectral_radius) / Ts;
  return m;
}

}  // namespace scantwin::twin
