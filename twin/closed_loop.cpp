#include "twin/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "twin/scenario.h"

namespace scantwin::twin {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// ---------------- StructuredPlant ----------------

StructuredPlant::StructuredPlant(const StagePlant& plant, double Ts) {
  if (!(Ts > 0.0) || !std::isfinite(Ts)) throw std::invalid_argument("StructuredPlant: Ts must be > 0");
  const StateSpace& ss = plant.continuous();
  const Eigen::Index n = ss.states();
  if (n % 2 != 0 || ss.inputs() != kNumAxes || ss.outputs() != kNumAxes)
    throw std::logic_error("StructuredPlant: expected 2-state blocks and 6 inputs/outputs");
  const Eigen::Index nb = n / 2;
  // The continuous A must be block diagonal with 2x2 blocks (rigid-body axes, then modes).
  const double scale = ss.A.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (i / 2 != j / 2 && std::abs(ss.A(i, j)) > 1e-14 * scale)
        throw std::logic_error("StructuredPlant: plant A is not 2x2 block diagonal");
  if (ss.D.cwiseAbs().maxCoeff() != 0.0) throw std::logic_error("StructuredPlant: plant must have D = 0");

  const double tau = plant.params().delay_s;
  l_ = static_cast<int>(std::floor(tau / Ts + 1e-9));
  double tau_f = tau - l_ * Ts;
  if (tau_f < 1e-9 * Ts) tau_f = 0.0;
  const int expected_buffer = l_ + (tau_f > 0.0 ? 1 : 0);
  if (expected_buffer != plant.delay_buffer_samples(Ts))
    throw std::logic_error("StructuredPlant: delay split disagrees with StagePlant::delay_buffer_samples");

  blocks_.resize(static_cast<std::size_t>(nb));
  const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
  for (Eigen::Index b = 0; b < nb; ++b) {
    Block& blk = blocks_[static_cast<std::size_t>(b)];
    const Eigen::MatrixXd Ab = ss.A.block(2 * b, 2 * b, 2, 2);
    Eigen::MatrixXd PhiT, GamT, PhiH, GamH, PhiF, GamF;
    zoh_matrices(Ab, I2, Ts, PhiT, GamT);
    zoh_matrices(Ab, I2, Ts - tau_f, PhiH, GamH);
    blk.Phi = PhiT;
    blk.G0 = GamH;  // acts on v[k-l]
    if (tau_f > 0.0) {
      zoh_matrices(Ab, I2, tau_f, PhiF, GamF);
      blk.G1 = PhiH * GamF;  // acts on v[k-l-1]
    } else {
      blk.G1.setZero();
    }
    blk.B = ss.B.middleRows(2 * b, 2);
  }
  C_ = ss.C;
  vbuf_ = Eigen::MatrixXd::Zero(n, l_ + 2);
  xs_ = Eigen::VectorXd::Zero(n);
  rank1_ = true;
  for (Eigen::Index b = 0; b < nb; ++b)
    if (ss.B.row(2 * b).cwiseAbs().maxCoeff() != 0.0 || C_.col(2 * b + 1).cwiseAbs().maxCoeff() != 0.0) rank1_ = false;
  if (rank1_) {
    Bs_.resize(nb, 6);
    Bt_.resize(6, nb);
    Cs_.resize(6, nb);
    for (auto* a : {&p00_, &p01_, &p10_, &p11_, &g00_, &g01_, &g10_, &g11_, &x0_, &x1_, &x0n_, &x1n_}) a->resize(nb);
    for (Eigen::Index b = 0; b < nb; ++b) {
      const Block& blk = blocks_[static_cast<std::size_t>(b)];
      Bs_.row(b) = ss.B.row(2 * b + 1);
      Bt_.col(b) = ss.B.row(2 * b + 1).transpose();
      Cs_.col(b) = C_.col(2 * b);
      p00_[b] = blk.Phi(0, 0);
      p01_[b] = blk.Phi(0, 1);
      p10_[b] = blk.Phi(1, 0);
      p11_[b] = blk.Phi(1, 1);
      g00_[b] = blk.G0(0, 1);
      g01_[b] = blk.G0(1, 1);
      g10_[b] = blk.G1(0, 1);
      g11_[b] = blk.G1(1, 1);
    }
    wbuf_ = Eigen::MatrixXd::Zero(nb, l_ + 2);
  }
  reset();
}

void StructuredPlant::reset() {
  for (auto& b : blocks_) b.x.setZero();
  vbuf_.setZero();
  head_ = 0;
  if (rank1_) {
    x0_.setZero();
    x1_.setZero();
    wbuf_.setZero();
  }
}

Vec6 StructuredPlant::output() const {
  if (rank1_) {
    const Eigen::Index nb = x0_.size();
    const double* __restrict x0 = x0_.data();
    const double* __restrict C = Cs_.data();  // column major 6 x nb
    double y0 = 0, y1 = 0, y2 = 0, y3 = 0, y4 = 0, y5 = 0;
    for (Eigen::Index b = 0; b < nb; ++b) {
      const double* c = C + 6 * b;
      const double xb = x0[b];
      y0 += c[0] * xb;
      y1 += c[1] * xb;
      y2 += c[2] * xb;
      y3 += c[3] * xb;
      y4 += c[4] * xb;
      y5 += c[5] * xb;
    }
    return (Vec6() << y0, y1, y2, y3, y4, y5).finished();
  }
  Vec6 y = Vec6::Zero();
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    y.noalias() += C_.middleCols<2>(2 * static_cast<Eigen::Index>(b)) * blocks_[b].x;
  return y;
}

void StructuredPlant::step(const Vec6& u) {
  const int slots = l_ + 2;
  head_ = (head_ + 1) % slots;  // slot of v[k]
  const int s0 = ((head_ - l_) % slots + slots) % slots;      // v[k-l]
  const int s1 = ((head_ - l_ - 1) % slots + slots) % slots;  // v[k-l-1]
  if (rank1_) {
    const Eigen::Index nb = x0_.size();
    double* __restrict wn = wbuf_.col(head_).data();
    const double* __restrict w0 = wbuf_.col(s0).data();
    const double* __restrict w1 = wbuf_.col(s1).data();
    const double* __restrict B = Bt_.data();  // 6 x nb column major: block b's input row contiguous
    const double u0 = u[0], u1 = u[1], u2 = u[2], u3 = u[3], u4 = u[4], u5 = u[5];
    for (Eigen::Index b = 0; b < nb; ++b) {
      const double* r = B + 6 * b;
      wn[b] = r[0] * u0 + r[1] * u1 + r[2] * u2 + r[3] * u3 + r[4] * u4 + r[5] * u5;
    }
    double* __restrict x0 = x0_.data();
    double* __restrict x1 = x1_.data();
    const double *__restrict a00 = p00_.data(), *__restrict a01 = p01_.data(), *__restrict a10 = p10_.data(),
                 *__restrict a11 = p11_.data();
    const double *__restrict h00 = g00_.data(), *__restrict h01 = g01_.data(), *__restrict h10 = g10_.data(),
                 *__restrict h11 = g11_.data();
    for (Eigen::Index b = 0; b < nb; ++b) {
      const double x0b = x0[b], x1b = x1[b];
      x0[b] = a00[b] * x0b + a01[b] * x1b + h00[b] * w0[b] + h10[b] * w1[b];
      x1[b] = a10[b] * x0b + a11[b] * x1b + h01[b] * w0[b] + h11[b] * w1[b];
    }
    return;
  }
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    Block& blk = blocks_[b];
    const Eigen::Index r = 2 * static_cast<Eigen::Index>(b);
    vbuf_.col(head_).segment<2>(r).noalias() = blk.B * u;
    const Eigen::Vector2d v0 = vbuf_.col(s0).segment<2>(r);
    const Eigen::Vector2d v1 = vbuf_.col(s1).segment<2>(r);
    blk.x = blk.Phi * blk.x + blk.G0 * v0 + blk.G1 * v1;
  }
}

Eigen::VectorXd StructuredPlant::state() const {
  if (rank1_) {
    for (Eigen::Index b = 0; b < x0_.size(); ++b) {
      xs_[2 * b] = x0_[b];
      xs_[2 * b + 1] = x1_[b];
    }
    return xs_;
  }
  for (std::size_t b = 0; b < blocks_.size(); ++b) xs_.segment<2>(2 * static_cast<Eigen::Index>(b)) = blocks_[b].x;
  return xs_;
}

// ---------------- disturbances, loop ----------------

DisturbanceInterpolator::DisturbanceInterpolator(const DisturbanceParams& p, double control_rate_hz,
                                                 std::uint64_t seed)
    : gen_(p, control_rate_hz / p.update_decimation, seed), dec_(p.update_decimation), Ts_(1.0 / control_rate_hz) {}

ClosedLoop::ClosedLoop(const Scenario& s, const std::vector<PeakFilterSetting>& filters)
    : plant_(StagePlant(s.plant), s.control_period_s()),
      controller_(s.controller),
      bank_(s.control_period_s()),
      sensor_(s.disturbances.sensor, s.seed) {
  for (const auto& f : filters) {
    if (f.axis < 0 || f.axis >= kNumAxes) throw std::invalid_argument("peak filter axis out of range");
    bank_.set(f.axis, f.slot, f.params);
  }
  filters_active_ = !filters.empty();
}

std::vector<double> decimation_filter(int factor) {
  if (factor < 1) throw std::invalid_argument("decimation_filter: factor must be >= 1");
  if (factor == 1) return {1.0};
  const int n = 22 * factor + 1;  // odd, linear phase
  const int half = n / 2;
  const double fc = 0.375 / factor;  // cut-off in cycles per control sample (0.375 record rate)
  std::vector<double> h(static_cast<std::size_t>(n));
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const int m = i - half;
    const double sinc = m == 0 ? 2.0 * fc : std::sin(2.0 * kPi * fc * m) / (kPi * m);
    const double w = 0.42 - 0.5 * std::cos(2.0 * kPi * i / (n - 1)) + 0.08 * std::cos(4.0 * kPi * i / (n - 1));
    h[static_cast<std::size_t>(i)] = sinc * w;
    sum += h[static_cast<std::size_t>(i)];
  }
  for (double& v : h) v /= sum;
  return h;
}

namespace {
// Centred FIR of row-major 6 x N data at column k (indices clamped to the record).
Vec6 filtered_at(const Eigen::Matrix<double, 6, Eigen::Dynamic>& X, long k, const std::vector<double>& h) {
  if (h.size() == 1) return X.col(k);
  const long half = static_cast<long>(h.size() / 2), N = X.cols();
  Vec6 acc = Vec6::Zero();
  for (long i = 0; i < static_cast<long>(h.size()); ++i) {
    long j = k + i - half;
    j = j < 0 ? 0 : (j >= N ? N - 1 : j);
    acc.noalias() += h[static_cast<std::size_t>(i)] * X.col(j);
  }
  return acc;
}
}  // namespace

ScanResult simulate_scan(const Scenario& s, const ScanSimOptions& opt) {
  s.validate();
  const auto t_wall0 = std::chrono::steady_clock::now();
  const ScanTrajectory traj = make_scan_trajectory(s.scan);
  const double Ts = s.control_period_s();
  const long N = static_cast<long>(std::floor(traj.duration_s() / Ts)) + 1;
  const double cpm = s.plant.sensor_count_per_m;
  const double x0 = traj.at(0.0).position_m[0], y0 = traj.at(0.0).position_m[1];
  const Vec6 mass = s.plant.rigid_body_mass();

  ClosedLoop loop(s, opt.peak_filters);
  DisturbanceInterpolator dist(s.disturbances, s.control_rate_hz, s.seed);
  Eigen::Matrix<double, 6, Eigen::Dynamic> E(6, N), U;
  if (opt.record_control) U.resize(6, N);
  std::vector<signed char> label(static_cast<std::size_t>(N));

  std::size_t cur = 0, cur_ahead = 0;
  auto position_at = [&](double t, double& x, double& y) {
    const TrajectoryPoint p = traj.at(t, cur_ahead);
    x = p.position_m[0];
    y = p.position_m[1];
  };
  ClosedLoop::Sample out;
  Vec6 ref = Vec6::Zero(), ff = Vec6::Zero();
  long next_progress = N / 10;
  for (long k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const TrajectoryPoint p = traj.at(t, cur);
    // The plant is linear with rigid-body free motion: simulate the displacement from the start
    // position (an equilibrium at rest); the disturbances see the absolute position.
    ref[0] = (p.position_m[0] - x0) * cpm;
    ref[1] = (p.position_m[1] - y0) * cpm;
    if (opt.feedforward) {
      ff[0] = mass[0] * p.acceleration_m_s2[0];
      ff[1] = mass[1] * p.acceleration_m_s2[1];
    }
    const Vec6& d = dist.at(k, position_at);
    loop.step(ref, ff, d, out);
    E.col(k) = out.error_count;
    if (opt.record_control) U.col(k) = out.u;
    label[static_cast<std::size_t>(k)] = static_cast<signed char>(p.region);
    if (opt.progress && k == next_progress) {
      std::fprintf(stderr, "stage_sim: scan %3ld %% (%.1f of %.1f s simulated)\n", 100 * (k + 1) / N, t,
                   traj.duration_s());
      next_progress += N / 10;
    }
  }

  ScanResult res;
  res.steps = N;
  res.simulated_s = static_cast<double>(N) * Ts;
  const int D = s.record_decimation();
  const std::vector<double> h = decimation_filter(D);
  double sumsq[6] = {0, 0, 0, 0, 0, 0};
  long pooled = 0;
  for (int r = 1; r <= traj.regions(); ++r) {
    long k0 = -1, k1 = -1;
    for (long k = 0; k < N; ++k)
      if (label[static_cast<std::size_t>(k)] == r) {
        if (k0 < 0) k0 = k;
        k1 = k;
      }
    if (k0 < 0) throw std::logic_error("simulate_scan: region " + std::to_string(r) + " has no samples");
    for (long k = k0; k <= k1; ++k)
      if (label[static_cast<std::size_t>(k)] != r)
        throw std::logic_error("simulate_scan: region samples not contiguous");
    const long n = (k1 - k0) / D + 1;
    RegionRecord rr;
    rr.region = r;
    rr.sample_period_s = D * Ts;
    rr.t_s.resize(static_cast<std::size_t>(n));
    rr.error.resize(6, n);
    Eigen::Matrix<double, 6, Eigen::Dynamic> uc;
    if (opt.record_control) uc.resize(6, n);
    for (long i = 0; i < n; ++i) {
      const long k = k0 + i * D;
      rr.t_s[static_cast<std::size_t>(i)] = static_cast<double>(k) * Ts;
      rr.error.col(i) = filtered_at(E, k, h);
      if (opt.record_control) uc.col(i) = filtered_at(U, k, h);
      for (int a = 0; a < 6; ++a) sumsq[a] += rr.error(a, i) * rr.error(a, i);
    }
    pooled += n;
    res.errors.regions.push_back(std::move(rr));
    if (opt.record_control) res.control.push_back(std::move(uc));
  }
  for (int a = 0; a < 6; ++a) res.rms_count[a] = std::sqrt(sumsq[a] / static_cast<double>(pooled));
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  return res;
}

// ---------------- dense closed loop (benchmark floor, cross-check) ----------------

namespace {
// Series connection: `second` after `first` (y = second(first(u))).
DiscreteStateSpace series(const DiscreteStateSpace& a, const DiscreteStateSpace& b) {
  DiscreteStateSpace s;
  const Eigen::Index na = a.states(), nbs = b.states();
  s.Ts_s = a.Ts_s;
  s.A = Eigen::MatrixXd::Zero(na + nbs, na + nbs);
  s.A.topLeftCorner(na, na) = a.A;
  s.A.bottomLeftCorner(nbs, na) = b.B * a.C;
  s.A.bottomRightCorner(nbs, nbs) = b.A;
  s.B.resize(na + nbs, a.inputs());
  s.B.topRows(na) = a.B;
  s.B.bottomRows(nbs) = b.B * a.D;
  s.C.resize(b.outputs(), na + nbs);
  s.C.leftCols(na) = b.D * a.C;
  s.C.rightCols(nbs) = b.C;
  s.D = b.D * a.D;
  return s;
}
DiscreteStateSpace peak_section_ss(const PeakFilterParams& p, double Ts) {
  const PeakFilterCoefficients k = peak_filter_coefficients(p, Ts);
  DiscreteStateSpace s;
  s.Ts_s = Ts;
  s.A.resize(2, 2);
  s.A << 1.0 + k.sigma_minus_1, -k.omega_d, k.omega_d, 1.0 + k.sigma_minus_1;
  s.B = (Eigen::MatrixXd(2, 1) << 1.0, 0.0).finished();
  s.C = (Eigen::MatrixXd(1, 2) << k.c1, k.c2).finished();
  s.D = Eigen::MatrixXd::Constant(1, 1, 1.0 + k.g);
  return s;
}
}  // namespace

DenseClosedLoop dense_closed_loop(const Scenario& s, const std::vector<PeakFilterSetting>& filters) {
  s.validate();
  const double Ts = s.control_period_s();
  const DiscreteStateSpace P = StagePlant(s.plant).discrete(Ts);
  DiagonalController ctrl(s.controller);
  DiscreteStateSpace Kc = ctrl.state_space();
  // Diagonal peak filter F (slot order per axis), then C.
  std::array<std::vector<std::pair<std::size_t, PeakFilterParams>>, kNumAxes> per_axis;
  for (const auto& f : filters) {
    if (f.axis < 0 || f.axis >= kNumAxes) throw std::invalid_argument("peak filter axis out of range");
    per_axis[static_cast<std::size_t>(f.axis)].push_back({f.slot, f.params});
  }
  Eigen::Index nf = 0;
  std::array<DiscreteStateSpace, kNumAxes> Fa;
  for (int a = 0; a < kNumAxes; ++a) {
    auto& list = per_axis[static_cast<std::size_t>(a)];
    std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    DiscreteStateSpace f;
    f.Ts_s = Ts;
    f.A.resize(0, 0);
    f.B.resize(0, 1);
    f.C.resize(1, 0);
    f.D = Eigen::MatrixXd::Constant(1, 1, 1.0);
    for (const auto& [slot, p] : list) f = series(f, peak_section_ss(p, Ts));
    nf += f.states();
    Fa[static_cast<std::size_t>(a)] = f;
  }
  DiscreteStateSpace F;
  F.Ts_s = Ts;
  F.A = Eigen::MatrixXd::Zero(nf, nf);
  F.B = Eigen::MatrixXd::Zero(nf, 6);
  F.C = Eigen::MatrixXd::Zero(6, nf);
  F.D = Eigen::MatrixXd::Zero(6, 6);
  for (Eigen::Index a = 0, o = 0; a < kNumAxes; ++a) {
    const auto& f = Fa[static_cast<std::size_t>(a)];
    const Eigen::Index m = f.states();
    F.A.block(o, o, m, m) = f.A;
    F.B.block(o, a, m, 1) = f.B;
    F.C.block(a, o, 1, m) = f.C;
    F.D(a, a) = f.D(0, 0);
    o += m;
  }
  const DiscreteStateSpace K = series(F, Kc);
  const Eigen::Index np = P.states(), nk = K.states(), n = np + nk;
  DenseClosedLoop cl;
  cl.A = Eigen::MatrixXd::Zero(n, n);
  cl.A.topLeftCorner(np, np) = P.A - P.B * K.D * P.C;
  cl.A.topRightCorner(np, nk) = P.B * K.C;
  cl.A.bottomLeftCorner(nk, np) = -K.B * P.C;
  cl.A.bottomRightCorner(nk, nk) = K.A;
  cl.B = Eigen::MatrixXd::Zero(n, 12);
  cl.B.block(0, 0, np, 6) = P.B * K.D;
  cl.B.block(0, 6, np, 6) = P.B;
  cl.B.block(np, 0, nk, 6) = K.B;
  cl.Ce = Eigen::MatrixXd::Zero(6, n);
  cl.Ce.leftCols(np) = -P.C;
  cl.De = Eigen::MatrixXd::Zero(6, 12);
  cl.De.leftCols(6).setIdentity();
  return cl;
}

}  // namespace scantwin::twin
