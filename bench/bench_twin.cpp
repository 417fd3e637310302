// Benchmark of the closed-loop 6-DOF scan simulation (twin/closed_loop.h) at the control rate.
//  1. end-to-end: simulate_scan() of the default scenario (trajectory, disturbances, sensor,
//     structured plant, controller, record decimation): real-time factor = simulated s / wall s,
//     without and with the control record (u per region, as stage_sim writes it), with the
//     full-rate records allocated per scan and reused (twin::ScanBuffers, as stage_sim does).
//  2. per step, same run, interleaved: the structured loop step (ClosedLoop::step with sensor noise
//     and quantization) vs the dense floor (the same linear closed loop as ONE dense discrete state
//     space, x = A x + B w and e = Ce x + De w per step), identical exogenous input.
//  3. components of the structured step, each timed alone.
// Single thread. Every timed loop is its own non-inlined function, so `valgrind --tool=callgrind`
// reports load-independent instruction counts per part (inclusive cost of run_* / steps):
//   valgrind --tool=callgrind --callgrind-out-file=cg.out bench_twin 2 1 100000
//   callgrind_annotate --inclusive=yes cg.out | grep run_
// Usage: bench_twin [region_duration_s (default 12)] [repeats (default 3)] [steps (default 500000)]
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "twin/closed_loop.h"
#include "twin/scenario.h"

using namespace scantwin;
using namespace scantwin::twin;
using Clock = std::chrono::steady_clock;

#if defined(__GNUC__)
#define BENCH_NOINLINE __attribute__((noinline))
#else
#define BENCH_NOINLINE
#endif

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <bool RecordControl>
BENCH_NOINLINE ScanResult run_scan(const Scenario& s, ScanBuffers* buffers) {
  ScanSimOptions o;
  o.record_control = RecordControl;
  o.buffers = buffers;
  return simulate_scan(s, o);
}

BENCH_NOINLINE double run_structured(ClosedLoop& loop, const std::vector<Vec6>& eext, const std::vector<Vec6>& fext) {
  ClosedLoop::Sample out;
  const Vec6 zero = Vec6::Zero();
  double acc = 0;
  for (std::size_t k = 0; k < eext.size(); ++k) {
    loop.step(eext[k], zero, fext[k], out);
    acc += out.error_count[0];
  }
  return acc;
}

// x[k+1] = A x + B w, e = Ce x + De w as ONE (n x (n + 12)) mat-vec on [x; w] plus the error output.
BENCH_NOINLINE double run_dense(const DenseClosedLoop& cl, const Eigen::MatrixXd& AB, const std::vector<Vec6>& eext,
                                const std::vector<Vec6>& fext) {
  const Eigen::Index n = cl.A.rows();
  Eigen::VectorXd xw = Eigen::VectorXd::Zero(n + 12), xn(n);
  Vec6 e;
  double acc = 0;
  for (std::size_t k = 0; k < eext.size(); ++k) {
    xw.tail<6>() = fext[k];
    xw.segment<6>(n) = eext[k];
    e.noalias() = cl.Ce * xw.head(n) + cl.De * xw.tail(12);
    xn.noalias() = AB * xw;
    xw.head(n) = xn;
    acc += e[0];
  }
  return acc;
}

BENCH_NOINLINE double run_plant(StructuredPlant& plant, const std::vector<Vec6>& u) {
  double sink = 0;
  for (const Vec6& v : u) {
    sink += plant.output().sum();
    plant.step(v);
  }
  return sink;
}

BENCH_NOINLINE double run_controller(DiagonalController& ctrl, const std::vector<Vec6>& e) {
  double sink = 0;
  for (const Vec6& v : e) sink += ctrl.step(v).sum();
  return sink;
}

BENCH_NOINLINE double run_sensor(SensorModel& sensor, const std::vector<Vec6>& y) {
  double sink = 0;
  for (const Vec6& v : y) sink += sensor.measure(v).sum();  // all six axes used (no dead code)
  return sink;
}

BENCH_NOINLINE double run_disturbance(DisturbanceInterpolator& dist, long N) {
  auto pos = [](double t, double& x, double& y) {
    x = 0.1 * t;
    y = 0.15;
  };
  double sink = 0;
  for (long k = 0; k < N; ++k) sink += dist.at(k, pos).sum();
  return sink;
}

}  // namespace

int main(int argc, char** argv) {
  Scenario s = default_scenario();
  if (argc > 1) s.scan.region_duration_s = std::atof(argv[1]);
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const long N = argc > 3 ? std::atol(argv[3]) : 500000;

  // 1. end-to-end scan: full-rate records allocated per scan, and reused scan after scan (ScanBuffers,
  // as stage_sim does); the two interleaved, best of `repeats` each.
  for (const bool rec : {false, true}) {
    double best_fresh = 1e30, best_reused = 1e30, sim_s = 0.0;
    long steps = 0;
    ScanBuffers kept;
    for (int r = 0; r < repeats; ++r) {
      for (ScanBuffers* b : {static_cast<ScanBuffers*>(nullptr), &kept}) {
        const ScanResult res = rec ? run_scan<true>(s, b) : run_scan<false>(s, b);
        double& best = b == nullptr ? best_fresh : best_reused;
        best = std::min(best, res.wall_s);
        sim_s = res.simulated_s;
        steps = res.steps;
      }
    }
    for (const bool reused : {false, true}) {
      const double w = reused ? best_reused : best_fresh;
      std::printf("end-to-end scan%s, records %s: %ld steps (%.1f s simulated at %.0f Hz) in %.4f s wall "
                  "(%.1f ns/step): real-time factor %.0f\n",
                  rec ? " + control record" : "", reused ? "reused (stage_sim)" : "fresh per scan", steps, sim_s,
                  s.control_rate_hz, w, 1e9 * w / steps, sim_s / w);
    }
  }

  // 2. per-step cost, structured vs dense, same exogenous signals
  std::vector<Vec6> eext(static_cast<std::size_t>(N)), fext(static_cast<std::size_t>(N));
  {
    DisturbanceInterpolator dist(s.disturbances, s.control_rate_hz, s.seed);
    auto pos = [&](double t, double& x, double& y) {
      x = 0.1 * t;
      y = 0.15;
    };
    for (long k = 0; k < N; ++k) {
      fext[static_cast<std::size_t>(k)] = dist.at(k, pos);
      eext[static_cast<std::size_t>(k)] = Vec6::Zero();
      eext[static_cast<std::size_t>(k)][0] = 1e8 * static_cast<double>(k) / s.control_rate_hz;  // ramp 0.1 m/s
    }
  }
  double t_struct = 1e30, t_dense = 1e30, chk_s = 0, chk_d = 0;
  const DenseClosedLoop cl = dense_closed_loop(s);
  const Eigen::Index n = cl.A.rows();
  Eigen::MatrixXd AB(n, n + 12);
  AB << cl.A, cl.B;
  for (int r = 0; r < repeats; ++r) {
    ClosedLoop loop(s);
    auto t0 = Clock::now();
    chk_s = run_structured(loop, eext, fext);
    t_struct = std::min(t_struct, seconds_since(t0));
    t0 = Clock::now();
    chk_d = run_dense(cl, AB, eext, fext);
    t_dense = std::min(t_dense, seconds_since(t0));
  }
  const double ns_s = 1e9 * t_struct / N, ns_d = 1e9 * t_dense / N;
  std::printf("per step: structured loop %.1f ns (real-time factor %.0f at %.0f Hz), dense floor (%ld states, one "
              "(%ld x %ld) mat-vec) %.1f ns; dense / structured = %.2f\n",
              ns_s, 1e9 / (ns_s * s.control_rate_hz), s.control_rate_hz, static_cast<long>(n), static_cast<long>(n),
              static_cast<long>(n + 12), ns_d, ns_d / ns_s);
  // 3. components of the structured step (best of `repeats`), ns per call
  double t_plant = 1e30, t_ctrl = 1e30, t_sens = 1e30, t_dist = 1e30;
  double sink = 0;
  for (int r = 0; r < repeats; ++r) {
    StructuredPlant plant(StagePlant(s.plant), s.control_period_s());
    DiagonalController ctrl(s.controller);
    SensorModel sensor(s.disturbances.sensor, s.seed);
    DisturbanceInterpolator dist(s.disturbances, s.control_rate_hz, s.seed);
    auto t0 = Clock::now();
    sink += run_plant(plant, fext);
    t_plant = std::min(t_plant, seconds_since(t0));
    t0 = Clock::now();
    sink += run_controller(ctrl, fext);
    t_ctrl = std::min(t_ctrl, seconds_since(t0));
    t0 = Clock::now();
    sink += run_sensor(sensor, eext);
    t_sens = std::min(t_sens, seconds_since(t0));
    t0 = Clock::now();
    sink += run_disturbance(dist, N);
    t_dist = std::min(t_dist, seconds_since(t0));
  }
  std::printf("components per step: plant (StructuredPlant output+step) %.1f ns, controller (6 SOS cascades) %.1f ns, "
              "sensor (noise+quantization) %.1f ns, disturbances (sub-rate + interpolation) %.1f ns  [%g]\n",
              1e9 * t_plant / N, 1e9 * t_ctrl / N, 1e9 * t_sens / N, 1e9 * t_dist / N, sink > 0 ? 1.0 : 0.0);
  std::printf("(checksums %.17g %.17g: mean error structured vs dense, must agree to quantization)\n", chk_s / N,
              chk_d / N);
  return 0;
}
