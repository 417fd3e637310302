#include "twin/nyquist.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "twin/format.h"

namespace scantwin::twin {

void NyquistOptions::validate() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v > lo && v < hi; };
  if (!in(max_phase_step_rad, 0.0, M_PI / 2.0)) throw std::invalid_argument("max_phase_step_rad must be in (0, pi/2)");
  if (!in(max_filter_change, 0.0, 0.5)) throw std::invalid_argument("max_filter_change must be in (0, 0.5)");
  if (!in(max_loop_step_rad, 0.0, M_PI / 2.0)) throw std::invalid_argument("max_loop_step_rad must be in (0, pi/2)");
  if (!in(feature_span, 0.0, 1e6)) throw std::invalid_argument("feature_span must be > 0");
  if (max_bisections < 1 || max_bisections > 60) throw std::invalid_argument("max_bisections must be in 1..60");
  if (max_evaluations < 100) throw std::invalid_argument("max_evaluations must be >= 100");
  if (!(std::isfinite(out_of_band_factor) && out_of_band_factor >= 1.0))
    throw std::invalid_argument("out_of_band_factor must be >= 1");
  if (!in(max_closure_bound, 0.0, 1.0)) throw std::invalid_argument("max_closure_bound must be in (0, 1)");
}

std::string WindingCount::summary() const {
  std::ostringstream s;
  if (!resolved) {
    s << "unresolved: " << problem;
    return s.str();
  }
  s << "encirclement change " << encirclement_change << " (" << unstable_poles_added()
    << " closed-loop poles added outside the unit circle), largest phase step "
    << format_g(max_phase_step_rad * 180.0 / M_PI, 3) << " deg, closure bounds " << format_g(closure_low, 2) << " / "
    << format_g(closure_high, 2) << ", " << evaluations << " points";
  return s.str();
}

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// Entrywise interpolation between grid points: log-magnitude and phase linear in t (the caller's t
// is linear in log f); a zero entry falls back to linear.
template <class M>
M interpolate(const M& a, const M& b, double t) {
  M r;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const cdouble x = a(i, j), y = b(i, j);
      r(i, j) = (x == 0.0 || y == 0.0) ? (1.0 - t) * x + t * y : x * std::exp(t * std::log(y / x));
    }
  return r;
}

template <int N>
class Counter {
 public:
  using M = Eigen::Matrix<cdouble, N, N>;
  using V = Eigen::Matrix<cdouble, N, 1>;

  Counter(const std::vector<double>& f_hz, const std::vector<M>& L0, std::array<const FilterChain*, N> chains,
          double Ts, const NyquistOptions& o)
      : f_(f_hz), L0_(L0), chains_(chains), Ts_(Ts), o_(o) {}

  WindingCount run() {
    o_.validate();
    if (!(std::isfinite(Ts_) && Ts_ > 0.0)) throw std::invalid_argument("winding count: Ts must be > 0 s");
    const std::size_t K = f_.size();
    if (K < 2 || L0_.size() != K) throw std::invalid_argument("winding count: need >= 2 grid points and one loop matrix each");
    for (std::size_t k = 0; k < K; ++k) {
      if (!(std::isfinite(f_[k]) && f_[k] > 0.0) || (k > 0 && !(f_[k] > f_[k - 1])))
        throw std::invalid_argument("winding count: the grid must be finite, > 0 and strictly increasing");
      if (!L0_[k].allFinite()) throw std::invalid_argument("winding count: non-finite loop response at " + hz(f_[k]));
    }
    if (!(f_.back() < 0.5 / Ts_)) throw std::invalid_argument("winding count: the grid reaches the Nyquist frequency");
    for (const FilterChain* c : chains_) {
      if (c == nullptr || c->empty()) continue;
      ++nf_;
      for (const auto& ft : filter_chain_features(*c, Ts_)) {
        if (!(ft.width_rad_s > 0.0)) return fail("a filter section has a pole on or outside the unit circle", ft.w_rad_s);
        features_.push_back(ft);
      }
    }
    if (nf_ == 0) {
      r_.resolved = true;
      return r_;
    }
    if (!loop_resolved()) return r_;
    // Below the grid: det F from DC, then Q at w_0.
    const double w0 = kTwoPi * f_.front(), wK = kTwoPi * f_.back();
    double q = 0.0;
    double phase = 0.0;
    if (!sweep_filters(w0 * 1e-6, w0, /*below=*/true, phase, q)) return r_;
    const Pt g0 = at_grid(0);
    const double mu = o_.out_of_band_factor / sigma_min(L0_[0]);
    if (!(mu < 1.0)) return fail("the loop gain at the first FRF point is too low to close the contour below it", w0);
    r_.closure_low = std::pow(1.0 + mu / (1.0 - mu) * q, nf_) - 1.0;
    if (!(r_.closure_low < o_.max_closure_bound))
      return fail("the FRF grid does not reach far enough below the filters (|R/det F - 1| bound " +
                      format_g(r_.closure_low, 3) + ")", w0);
    phase += std::arg(g0.r / g0.F.prod());
    // The grid, refined where needed.
    Pt a = g0;
    for (std::size_t k = 0; k + 1 < K; ++k) {
      const Pt b = at_grid(k + 1);
      const double la = std::log(f_[k]), lb = std::log(f_[k + 1]);
      auto eval = [&](double w) {
        const double t = (std::log(w / kTwoPi) - la) / (lb - la);
        return point(w, interpolate(L0_[k], L0_[k + 1], t));
      };
      if (!refine(a, b, eval, phase, 0)) return r_;
      a = b;
    }
    // Above the grid: up to Nyquist.
    double p = 0.0, unused = 0.0;
    if (!sweep_filters(wK, (M_PI / Ts_) * (1.0 - 1e-9), /*below=*/false, unused, p)) return r_;
    const double l = o_.out_of_band_factor * sigma_max(L0_.back());
    if (!(l < 1.0)) return fail("the loop gain at the last FRF point is too high to close the contour above it", wK);
    r_.closure_high = std::pow(1.0 + l / (1.0 - l) * p, nf_) - 1.0;
    if (!(r_.closure_high < o_.max_closure_bound))
      return fail("the FRF grid does not reach far enough above the filters (|R - 1| bound " +
                      format_g(r_.closure_high, 3) + ")", wK);
    phase -= std::arg(a.r);  // back to R(-1) > 0 without a turn
    r_.turns = phase / kTwoPi;
    // R(1) = R(-1) > 0 were both reached along the pinned ends: a whole number of turns by
    // construction; anything else is a broken count, never a verdict.
    if (!(std::abs(r_.turns - std::round(r_.turns)) < 1e-6))
      return fail("internal: the contour did not close (" + format_g(r_.turns, 6) + " turns)", wK);
    r_.encirclement_change = 2 * static_cast<int>(std::lround(r_.turns));
    r_.resolved = true;
    return r_;
  }

 private:
  struct Pt {
    double w = 0.0;
    cdouble r;  // R (on the grid) or det F (beyond it)
    V F;
  };

  static std::string hz(double f) { return format_g(f, 5) + " Hz"; }
  WindingCount fail(const std::string& why, double w) {
    r_.resolved = false;
    r_.problem = why + " at " + hz(w / kTwoPi);
    r_.problem_f_hz = w / kTwoPi;
    return r_;
  }
  bool failed(const std::string& why, double w) {
    fail(why, w);
    return false;
  }
  static double sigma_min(const M& m) {
    const Eigen::JacobiSVD<M> s(m);
    return s.singularValues()(N - 1);
  }
  static double sigma_max(const M& m) {
    const Eigen::JacobiSVD<M> s(m);
    return s.singularValues()(0);
  }

  V filters_at(double w) const {
    V F;
    for (int l = 0; l < N; ++l)
      F(l) = (chains_[l] == nullptr || chains_[l]->empty()) ? cdouble(1.0) : filter_chain_frf(*chains_[l], w, Ts_);
    return F;
  }
  Pt point(double w, const M& L) {
    ++r_.evaluations;
    Pt p;
    p.w = w;
    p.F = filters_at(w);
    const M I = M::Identity();
    p.r = (I + L * p.F.asDiagonal()).determinant() / (I + L).determinant();
    return p;
  }
  Pt at_grid(std::size_t k) { return point(kTwoPi * f_[k], L0_[k]); }
  Pt filter_point(double w) {
    ++r_.evaluations;
    Pt p;
    p.w = w;
    p.F = filters_at(w);
    p.r = p.F.prod();
    return p;
  }

  // The FRF itself must resolve the loop without filters (its interpolation is trusted).
  bool loop_resolved() {
    const M I = M::Identity();
    cdouble prev = 0.0;
    for (std::size_t k = 0; k < f_.size(); ++k) {
      const cdouble d = (I + L0_[k]).determinant();
      if (!(std::abs(d) > 0.0) || !std::isfinite(std::abs(d)))
        return failed("I + P C is singular (the loop without filters has a pole on the unit circle)", kTwoPi * f_[k]);
      if (k > 0) {
        double step = std::abs(std::arg(d / prev));
        for (int l = 0; l < N; ++l)
          if (L0_[k](l, l) != 0.0 && L0_[k - 1](l, l) != 0.0)
            step = std::max(step, std::abs(std::arg(L0_[k](l, l) / L0_[k - 1](l, l))));
        if (step > o_.max_loop_step_rad)
          return failed("the FRF does not resolve the loop without filters (phase step " +
                            format_g(step * 180.0 / M_PI, 3) + " deg between neighbouring points)",
                        kTwoPi * f_[k - 1]);
      }
      prev = d;
    }
    return true;
  }

  bool feature_forces_split(double wa, double wb) const {
    for (const auto& ft : features_)
      if (wb - wa > 0.5 * ft.width_rad_s && wb > ft.w_rad_s - o_.feature_span * ft.width_rad_s &&
          wa < ft.w_rad_s + o_.feature_span * ft.width_rad_s)
        return true;
    return false;
  }

  template <class Eval>
  bool refine(const Pt& a, const Pt& b, Eval& eval, double& phase, int depth) {
    if (!(std::abs(b.r) > 0.0) || !std::isfinite(std::abs(b.r)))
      return failed("det(I + P C F) = 0 or not finite (a closed-loop pole on the unit circle)", b.w);
    const double step = std::arg(b.r / a.r);
    bool split = std::abs(step) > o_.max_phase_step_rad;
    for (int l = 0; l < N && !split; ++l) split = std::abs(b.F(l) / a.F(l) - 1.0) > o_.max_filter_change;
    if (!split) split = feature_forces_split(a.w, b.w);
    if (!split) {
      phase += step;
      r_.max_phase_step_rad = std::max(r_.max_phase_step_rad, std::abs(step));
      return true;
    }
    if (depth >= o_.max_bisections || r_.evaluations >= o_.max_evaluations)
      return failed("the count is not resolved (phase step " + format_g(std::abs(step) * 180.0 / M_PI, 3) +
                        " deg after " + std::to_string(depth) + " halvings, " + std::to_string(r_.evaluations) +
                        " points)",
                    a.w);
    const Pt m = eval(std::sqrt(a.w * b.w));
    return refine(a, m, eval, phase, depth + 1) && refine(m, b, eval, phase, depth + 1);
  }

  // F alone over [wa, wb] (beyond the grid): the unwrapped phase of det F (from arg det F(wa)) and
  // sup_l |1 - 1/F_l| (below) or sup_l |F_l - 1| (above), with a margin for what lies between samples.
  bool sweep_filters(double wa, double wb, bool below, double& phase, double& sup) {
    auto eval = [&](double w) {
      Pt p = filter_point(w);
      track(p, below);
      return p;
    };
    Pt a = eval(wa);
    if (below) {
      if (!(std::abs(a.r - 1.0) < 0.01)) return failed("a filter does not approach 1 towards DC", wa);
      phase = std::arg(a.r);
    }
    constexpr int kStart = 64;
    for (int i = 1; i <= kStart; ++i) {
      const Pt b = eval(i == kStart ? wb : wa * std::pow(wb / wa, static_cast<double>(i) / kStart));
      if (!refine(a, b, eval, phase, 0)) return false;
      a = b;
    }
    sup = sup_ + 2.0 * o_.max_filter_change * sup_gain_;
    sup_ = sup_gain_ = 0.0;
    return true;
  }
  void track(const Pt& p, bool below) {
    for (int l = 0; l < N; ++l) {
      const cdouble F = p.F(l);
      const double dev = below ? std::abs(1.0 - 1.0 / F) : std::abs(F - 1.0);
      sup_ = std::max(sup_, dev);
      sup_gain_ = std::max(sup_gain_, below ? 1.0 / std::abs(F) : std::abs(F));
    }
  }

  const std::vector<double>& f_;
  const std::vector<M>& L0_;
  std::array<const FilterChain*, N> chains_;
  double Ts_;
  NyquistOptions o_;
  int nf_ = 0;
  std::vector<FilterFeature> features_;
  double sup_ = 0.0, sup_gain_ = 0.0;
  WindingCount r_;
};

}  // namespace

WindingCount mimo_winding_change(const std::vector<double>& f_hz, const std::vector<Mat6c>& L0,
                                 const std::array<FilterChain, kNumAxes>& filters, double Ts_s,
                                 const NyquistOptions& options) {
  std::array<const FilterChain*, kNumAxes> chains;
  for (int l = 0; l < kNumAxes; ++l) chains[l] = &filters[l];
  return Counter<kNumAxes>(f_hz, L0, chains, Ts_s, options).run();
}

WindingCount siso_winding_change(const std::vector<double>& f_hz, const std::vector<cdouble>& L0,
                                 const FilterChain& filter, double Ts_s, const NyquistOptions& options) {
  std::vector<Eigen::Matrix<cdouble, 1, 1>> L(L0.size());
  for (std::size_t k = 0; k < L0.size(); ++k) L[k](0, 0) = L0[k];
  return Counter<1>(f_hz, L, {&filter}, Ts_s, options).run();
}

}  // namespace scantwin::twin
