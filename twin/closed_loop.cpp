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
    const Eigen::Index npairs = (nb + 1) / 2;
    BlockPair zero;
    for (auto& v : zero.bs) v.setZero();
    for (auto* v : {&zero.p00, &zero.p01, &zero.p10, &zero.p11, &zero.h00, &zero.h01, &zero.h10, &zero.h11, &zero.x0,
                    &zero.x1})
      v->setZero();
    pairs_.assign(static_cast<std::size_t>(npairs), zero);
    wring_.assign(static_cast<std::size_t>((l_ + 2) * npairs), Eigen::Array2d::Zero());
    Cs_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2 * npairs);
    for (Eigen::Index b = 0; b < nb; ++b) {
      const Block& blk = blocks_[static_cast<std::size_t>(b)];
      BlockPair& pr = pairs_[static_cast<std::size_t>(b / 2)];
      const Eigen::Index i = b % 2;
      for (int j = 0; j < 6; ++j) pr.bs[j][i] = ss.B(2 * b + 1, j);
      Cs_.col(b) = C_.col(2 * b);
      pr.p00[i] = blk.Phi(0, 0);
      pr.p01[i] = blk.Phi(0, 1);
      pr.p10[i] = blk.Phi(1, 0);
      pr.p11[i] = blk.Phi(1, 1);
      pr.h00[i] = blk.G0(0, 1);
      pr.h01[i] = blk.G0(1, 1);
      pr.h10[i] = blk.G1(0, 1);
      pr.h11[i] = blk.G1(1, 1);
    }
  }
  reset();
}

void StructuredPlant::reset() {
  for (auto& b : blocks_) b.x.setZero();
  vbuf_.setZero();
  head_ = 0;
  if (rank1_) {
    for (auto& p : pairs_) {
      p.x0.setZero();
      p.x1.setZero();
    }
    for (auto& w : wring_) w.setZero();
    y_.setZero();
    const int slots = l_ + 2;
    s0_ = ((1 - l_) % slots + slots) % slots;  // after the first step() head_ = 1
    s1_ = ((-l_) % slots + slots) % slots;
  }
}

Vec6 StructuredPlant::output() const {
  if (rank1_) {
    // y = sum_b Cs(:, b) x0_b, accumulated in block order (SIMD over the six outputs).
    return y_;  // computed by step() / reset()
  }
  Vec6 y = Vec6::Zero();
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    y.noalias() += C_.middleCols<2>(2 * static_cast<Eigen::Index>(b)) * blocks_[b].x;
  return y;
}

void StructuredPlant::step(const Vec6& u) {
  const int slots = l_ + 2;
  if (rank1_) {
    // Ring slots advance by one per step without modulo: head_ (w[k]), s0_ (w[k-l]), s1_ (w[k-l-1]).
    head_ = head_ + 1 == slots ? 0 : head_ + 1;
    const std::size_t np = pairs_.size();
    Eigen::Array2d* wn = wring_.data() + static_cast<std::size_t>(head_) * np;
    const Eigen::Array2d* w0 = wring_.data() + static_cast<std::size_t>(s0_) * np;
    const Eigen::Array2d* w1 = wring_.data() + static_cast<std::size_t>(s1_) * np;
    s0_ = s0_ + 1 == slots ? 0 : s0_ + 1;
    s1_ = s1_ + 1 == slots ? 0 : s1_ + 1;
    const double u0 = u[0], u1 = u[1], u2 = u[2], u3 = u[3], u4 = u[4], u5 = u[5];
    // w_b = sum_j Bs(b, j) u_j, summed in j order. Written before it is read: w0 may be wn (l = 0).
    for (std::size_t p = 0; p < np; ++p) {
      const BlockPair& q = pairs_[p];
      wn[p] = q.bs[0] * u0 + q.bs[1] * u1 + q.bs[2] * u2 + q.bs[3] * u3 + q.bs[4] * u4 + q.bs[5] * u5;
    }
    // State update, and y[k+1] = sum_b Cs(:, b) x0_b accumulated in block order (SIMD over the
    // six outputs; a padding block's column of Cs is zero).
    const double* C = Cs_.data();
    Vec6 y = Vec6::Zero();
    for (std::size_t p = 0; p < np; ++p, C += 12) {
      BlockPair& q = pairs_[p];
      const Eigen::Array2d x0 = q.x0, x1 = q.x1, a = w0[p], c = w1[p];
      const Eigen::Array2d x0n = q.p00 * x0 + q.p01 * x1 + q.h00 * a + q.h10 * c;
      q.x0 = x0n;
      q.x1 = q.p10 * x0 + q.p11 * x1 + q.h01 * a + q.h11 * c;
      y += Eigen::Map<const Vec6>(C) * x0n[0];
      y += Eigen::Map<const Vec6>(C + 6) * x0n[1];
    }
    y_ = y;
    return;
  }
  head_ = (head_ + 1) % slots;  // slot of v[k]
  const int s0 = ((head_ - l_) % slots + slots) % slots;      // v[k-l]
  const int s1 = ((head_ - l_ - 1) % slots + slots) % slots;  // v[k-l-1]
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
    for (Eigen::Index b = 0; b < xs_.size() / 2; ++b) {
      const BlockPair& q = pairs_[static_cast<std::size_t>(b / 2)];
      xs_[2 * b] = q.x0[b % 2];
      xs_[2 * b + 1] = q.x1[b % 2];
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

ClosedLoop::ClosedLoop(const Scenario& s, const std::vector<PeakFilterSetting>& filters,
                       const std::vector<LeadLagSetting>& compensators)
    : plant_(StagePlant(s.plant), s.control_period_s()),
      controller_(s.controller),
      bank_(s.control_period_s()),
      sensor_(s.disturbances.sensor, s.seed) {
  for (const auto& f : filters) {
    if (f.axis < 0 || f.axis >= kNumAxes) throw std::invalid_argument("peak filter axis out of range");
    bank_.set(f.axis, f.slot, f.params);
  }
  std::array<bool, kNumAxes> has_comp{};
  for (const auto& c : compensators) {
    if (c.axis < 0 || c.axis >= kNumAxes) throw std::invalid_argument("lead/lag axis out of range");
    if (has_comp[static_cast<std::size_t>(c.axis)]) throw std::invalid_argument("more than one lead/lag on axis " + axis_name(c.axis));
    has_comp[static_cast<std::size_t>(c.axis)] = true;
    bank_.set_compensator(c.axis, c.params);
  }
  filters_active_ = !filters.empty() || !compensators.empty();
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
// Centred FIR of the 6 x N record (column major: sample j at X.data() + 6 j) at column k, indices
// clamped to the record. Taps summed in order i = 0, 1, ...; the clamp is only evaluated at the
// record's ends.
Vec6 filtered_at(const Eigen::Matrix<double, 6, Eigen::Dynamic>& X, long k, const std::vector<double>& h) {
  if (h.size() == 1) return X.col(k);
  const long taps = static_cast<long>(h.size()), half = taps / 2, N = X.cols();
  const double* __restrict hp = h.data();
  double acc[6] = {0, 0, 0, 0, 0, 0};
  if (k - half >= 0 && k + half < N) {
    const double* __restrict x = X.data() + 6 * (k - half);
    for (long i = 0; i < taps; ++i, x += 6)
      for (int r = 0; r < 6; ++r) acc[r] += hp[i] * x[r];
  } else {
    for (long i = 0; i < taps; ++i) {
      long j = k + i - half;
      j = j < 0 ? 0 : (j >= N ? N - 1 : j);
      const double* x = X.data() + 6 * j;
      for (int r = 0; r < 6; ++r) acc[r] += hp[i] * x[r];
    }
  }
  return Vec6(acc);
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

  ClosedLoop loop(s, opt.peak_filters, opt.compensators);
  DisturbanceInterpolator dist(s.disturbances, s.control_rate_hz, s.seed);
  ScanBuffers local;
  ScanBuffers& buf = opt.buffers != nullptr ? *opt.buffers : local;
  Eigen::Matrix<double, 6, Eigen::Dynamic>& E = buf.error;
  Eigen::Matrix<double, 6, Eigen::Dynamic>& U = buf.control;
  E.resize(6, N);  // a no-op when the size is unchanged: every column is written below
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
  // First and last sample of each region (one pass over the labels).
  std::vector<long> first(static_cast<std::size_t>(traj.regions() + 1), -1), last(first);
  for (long k = 0; k < N; ++k) {
    const int r = label[static_cast<std::size_t>(k)];
    if (r <= 0 || r > traj.regions()) continue;
    if (first[static_cast<std::size_t>(r)] < 0) first[static_cast<std::size_t>(r)] = k;
    last[static_cast<std::size_t>(r)] = k;
  }
  for (int r = 1; r <= traj.regions(); ++r) {
    const long k0 = first[static_cast<std::size_t>(r)], k1 = last[static_cast<std::size_t>(r)];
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
DiscreteStateSpace section_ss(const PeakFilterCoefficients& k, double Ts) {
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

DenseClosedLoop dense_closed_loop(const Scenario& s, const std::vector<PeakFilterSetting>& filters,
                                  const std::vector<LeadLagSetting>& compensators) {
  s.validate();
  const double Ts = s.control_period_s();
  // Diagonal peak filter F (slot order per axis), then C.
  std::array<std::vector<std::pair<std::size_t, PeakFilter>>, kNumAxes> per_axis;
  for (const auto& f : filters) {
    if (f.axis < 0 || f.axis >= kNumAxes) throw std::invalid_argument("peak filter axis out of range");
    per_axis[static_cast<std::size_t>(f.axis)].push_back({f.slot, f.params});
  }
  std::array<DiscreteStateSpace, kNumAxes> Fa;
  for (int a = 0; a < kNumAxes; ++a) {
    auto& list = per_axis[static_cast<std::size_t>(a)];
    std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    DiscreteStateSpace f = zero_discrete_system(0, 1, 1, Ts);  // unity gain
    f.D(0, 0) = 1.0;
    for (const auto& [slot, p] : list) f = series(f, section_ss(peak_filter_coefficients(p, Ts), Ts));
    for (const auto& c : compensators) {
      if (c.axis < 0 || c.axis >= kNumAxes) throw std::invalid_argument("lead/lag axis out of range");
      if (c.axis == a) f = series(f, section_ss(lead_lag_coefficients(c.params, Ts), Ts));
    }
    Fa[static_cast<std::size_t>(a)] = f;
  }
  return dense_closed_loop_of_axis_filters(s, Fa);
}

DenseClosedLoop dense_closed_loop_of_axis_filters(const Scenario& s, const std::array<DiscreteStateSpace, kNumAxes>& Fa) {
  s.validate();
  const double Ts = s.control_period_s();
  const DiscreteStateSpace P = StagePlant(s.plant).discrete(Ts);
  DiagonalController ctrl(s.controller);
  DiscreteStateSpace Kc = ctrl.state_space();
  Eigen::Index nf = 0;
  for (const auto& f : Fa) {
    f.validate();
    if (f.inputs() != 1 || f.outputs() != 1) throw std::invalid_argument("axis filter: must be SISO");
    nf += f.states();
  }
  DiscreteStateSpace F = zero_discrete_system(nf, 6, 6, Ts);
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
