// Benchmark of the closed-loop 6-DOF scan simulation (twin/closed_loop.h) at the control rate.
//  1. end-to-end: simulate_scan() of the default scenario (trajectory, disturbances, sensor,
//     structured plant, controller, record decimation): real-time factor = simulated s / wall s.
//  2. per step, same run: the structured loop step (ClosedLoop::step with sensor noise and
//     quantization) vs the dense floor (the same linear closed loop as ONE dense discrete state
//     space, x = A x + B w and e = Ce x + De w per step), identical exogenous input.
// Single thread. Usage: bench_twin [region_duration_s (default 12)] [repeats (default 3)] [steps (default 500000)]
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

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

int main(int argc, char** argv) {
  Scenario s = default_scenario();
  if (argc > 1) s.scan.region_duration_s = std::atof(argv[1]);
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;

  // 1. end-to-end scan
  double best_wall = 1e30, sim_s = 0.0;
  long steps = 0;
  for (int r = 0; r < repeats; ++r) {
    ScanSimOptions o;
    o.record_control = false;
    const ScanResult res = simulate_scan(s, o);
    best_wall = std::min(best_wall, res.wall_s);
    sim_s = res.simulated_s;
    steps = res.steps;
  }
  std::printf("end-to-end scan: %ld steps (%.1f s simulated at %.0f Hz) in %.4f s wall: real-time factor %.0f\n",
              steps, sim_s, s.control_rate_hz, best_wall, sim_s / best_wall);

  // 2. per-step cost, structured vs dense, same exogenous signals
  const long N = argc > 3 ? std::atol(argv[3]) : 500000;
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
    ClosedLoop::Sample out;
    const Vec6 zero = Vec6::Zero();
    auto t0 = Clock::now();
    double acc = 0;
    for (long k = 0; k < N; ++k) {
      loop.step(eext[static_cast<std::size_t>(k)], zero, fext[static_cast<std::size_t>(k)], out);
      acc += out.error_count[0];
    }
    t_struct = std::min(t_struct, seconds_since(t0));
    chk_s = acc;

    Eigen::VectorXd xw = Eigen::VectorXd::Zero(n + 12), xn(n);
    Vec6 e;
    t0 = Clock::now();
    acc = 0;
    for (long k = 0; k < N; ++k) {
      xw.tail<6>() = fext[static_cast<std::size_t>(k)];
      xw.segment<6>(n) = eext[static_cast<std::size_t>(k)];
      e.noalias() = cl.Ce * xw.head(n) + cl.De * xw.tail(12);
      xn.noalias() = AB * xw;
      xw.head(n) = xn;
      acc += e[0];
    }
    t_dense = std::min(t_dense, seconds_since(t0));
    chk_d = acc;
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
    auto pos = [](double t, double& x, double& y) {
      x = 0.1 * t;
      y = 0.15;
    };
    auto t0 = Clock::now();
    for (long k = 0; k < N; ++k) {
      plant.step(fext[static_cast<std::size_t>(k)]);
      sink += plant.output()[0];
    }
    t_plant = std::min(t_plant, seconds_since(t0));
    t0 = Clock::now();
    for (long k = 0; k < N; ++k) sink += ctrl.step(fext[static_cast<std::size_t>(k)])[0];
    t_ctrl = std::min(t_ctrl, seconds_since(t0));
    t0 = Clock::now();
    for (long k = 0; k < N; ++k) sink += sensor.measure(eext[static_cast<std::size_t>(k)])[0];
    t_sens = std::min(t_sens, seconds_since(t0));
    t0 = Clock::now();
    for (long k = 0; k < N; ++k) sink += dist.at(k, pos)[0];
    t_dist = std::min(t_dist, seconds_since(t0));
  }
  std::printf("components per step: plant (StructuredPlant step+output) %.1f ns, controller (6 SOS cascades) %.1f ns, "
              "sensor (noise+quantization) %.1f ns, disturbances (sub-rate + interpolation) %.1f ns  [%g]\n",
              1e9 * t_plant / N, 1e9 * t_ctrl / N, 1e9 * t_sens / N, 1e9 * t_dist / N, sink > 0 ? 1.0 : 0.0);
  std::printf("(checksums %.6g %.6g: mean error structured vs dense, must agree to quantization)\n", chk_s / N,
              chk_d / N);
  return 0;
}
