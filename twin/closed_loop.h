// Closed-loop simulation of the scan stage at the control rate (paper Fig. 4):
//
//   y_meas[k] = Q( y[k] + n[k] )                       sensor noise n, quantization Q to count
//   e[k]      = r[k] - y_meas[k]                       tracking error (count)
//   u[k]      = C( F( e ) )[k] + M a_ref[k] + x_exc[k] diagonal controller, peak filters, feedforward
//   plant     : u[k] + d[k] -> y                       exact ZOH discretization incl. the delay tau
//                                                      (actuator + computation, twin/plant.h)
// d[k] are the input-force disturbances (twin/disturbances.h), interpolated linearly between their
// sub-rate samples. The disturbance forces pass through the same input delay tau as u (a pure time
// shift of a stationary disturbance: no change to its spectrum).
//
// StructuredPlant is the plant's discrete model exploiting the block structure of twin/plant.h:
// each rigid-body axis and each flexible mode is a 2-state block (2x2 Phi, 2x2 Gamma_0/Gamma_1 acting
// on the block's own 2-vector input B_b u, which is buffered for the delay), output y = C x.
// Fixed-size Eigen blocks, no heap allocation per step.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <vector>

#include "twin/controller.h"
#include "twin/disturbances.h"
#include "twin/peak_filter_section.h"
#include "twin/plant.h"
#include "twin/scan.h"
#include "twin/scan_record.h"

namespace scantwin::twin {

struct Scenario;

class StructuredPlant {
 public:
  StructuredPlant(const StagePlant& plant, double Ts_s);
  // y[k] = C x[k] (count); the plant has no feedthrough.
  Vec6 output() const;
  // Advance one sample with the input held over [k Ts, (k+1) Ts) (before the delay), N / N m.
  void step(const Vec6& u);
  void reset();
  int blocks() const { return static_cast<int>(blocks_.size()); }
  // State of the continuous part (2 per block, in the order of StagePlant::continuous()).
  Eigen::VectorXd state() const;

 private:
  struct Block {
    Eigen::Matrix2d Phi, G0, G1;  // x+ = Phi x + G0 v[k-l] + G1 v[k-l-1]
    Eigen::Matrix<double, 2, 6> B;  // v = B u (continuous input matrix rows of the block)
    Eigen::Vector2d x;
  };
  std::vector<Block> blocks_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> C_;  // 6 x 2 nb
  int l_ = 0;
  // ring buffer of the blocks' inputs v (2 nb per slot), l + 2 slots
  Eigen::MatrixXd vbuf_;
  int head_ = 0;  // slot of v[k] after step() wrote it
  mutable Eigen::VectorXd xs_;
  // Fast path (the structure of twin/plant.h: the input drives only the second state of a block,
  // the output reads only the first): scalar block inputs w = Bs u, structure-of-arrays update on
  // pairs of blocks (one SIMD packet per pair; an odd last block is paired with an all-zero one).
  // Per block: w_b = sum_j Bs(b, j) u_j; x0 <- p00 x0 + p01 x1 + h00 w[k-l] + h10 w[k-l-1];
  // x1 <- p10 x0 + p11 x1 + h01 w[k-l] + h11 w[k-l-1] (Phi, G0 e2, G1 e2 of the block).
  struct BlockPair {
    Eigen::Array2d bs[6];
    Eigen::Array2d p00, p01, p10, p11, h00, h01, h10, h11;
    Eigen::Array2d x0, x1;
  };
  bool rank1_ = false;
  Eigen::Matrix<double, 6, Eigen::Dynamic> Cs_;  // 6 x 2 pairs: column b = C's column of block b's first state
  std::vector<BlockPair> pairs_;
  std::vector<Eigen::Array2d> wring_;  // (l + 2) slots x pairs: w per slot
  int s0_ = 0, s1_ = 0;  // ring slots of w[k-l] and w[k-l-1] used by the next step()
  Vec6 y_ = Vec6::Zero();  // C x of the current state (updated with the state in step())
};

// A peak filter on one axis (paper eq. 1) in the loop; slot = position in that axis' series.
struct PeakFilterSetting {
  int axis = 0;
  std::size_t slot = 0;
  PeakFilter params;
};

// An axis' phase lead/lag (twin/lead_lag.h; issue 20's cascade), after that axis' peak filters.
struct LeadLagSetting {
  int axis = 0;
  LeadLag params;
};

// Linear interpolation of the sub-rate force disturbance to the control rate (see header text).
class DisturbanceInterpolator {
 public:
  DisturbanceInterpolator(const DisturbanceParams& p, double control_rate_hz, std::uint64_t seed);
  // Force at control sample k (time k Ts). pos(t, x, y) gives the stage position (m) at time t;
  // call with k = 0, 1, 2, ... in order.
  template <class PositionAt>
  const Vec6& at(long k, PositionAt&& pos) {
    if (k == 0 || k == next_k_) {  // k % dec_ == 0 for k = 0, 1, 2, ... in order (no division per step)
      next_k_ = k + dec_;
      double x, y;
      if (k == 0) {
        pos(0.0, x, y);
        f1_ = gen_.sample(0.0, x, y);
      }
      f0_ = f1_;
      const double t_next = static_cast<double>(k + dec_) * Ts_;
      pos(t_next, x, y);
      f1_ = gen_.sample(t_next, x, y);
      df_ = (f1_ - f0_) / static_cast<double>(dec_);
      f_ = f0_;
    } else {
      f_ += df_;
    }
    return f_;
  }
  const ForceDisturbance& generator() const { return gen_; }

 private:
  ForceDisturbance gen_;
  int dec_;
  double Ts_;
  long next_k_ = 0;  // next sub-rate sample index k
  Vec6 f0_ = Vec6::Zero(), f1_ = Vec6::Zero(), df_ = Vec6::Zero(), f_ = Vec6::Zero();
};

// The loop of one stage: plant, controller, peak filters, sensor. The disturbances are passed in.
class ClosedLoop {
 public:
  ClosedLoop(const Scenario& s, const std::vector<PeakFilterSetting>& filters = {},
             const std::vector<LeadLagSetting>& compensators = {});
  struct Sample {
    Vec6 error_count;  // e[k]
    Vec6 u;            // u[k] (command into the plant, before d), N / N m
    Vec6 y_meas;       // measured output, count
  };
  // One control sample. ref_count: reference (count); force_extra: feedforward + excitation (N);
  // disturbance: d[k] (N).
  void step(const Vec6& ref_count, const Vec6& force_extra, const Vec6& disturbance, Sample& out) {
    out.y_meas = sensor_.measure(plant_.output());
    out.error_count = ref_count - out.y_meas;
    out.u = controller_.step(filters_active_ ? bank_.step(out.error_count) : out.error_count) + force_extra;
    plant_.step(out.u + disturbance);
  }
  StructuredPlant& plant() { return plant_; }
  DiagonalController& controller() { return controller_; }
  PeakFilterBank& peak_filters() { return bank_; }

 private:
  StructuredPlant plant_;
  DiagonalController controller_;
  PeakFilterBank bank_;
  bool filters_active_ = false;
  SensorModel sensor_;
};

// The full-rate records (6 x N each, 27.5 MB at 10 kHz for the default scan) that simulate_scan
// filters down to the record rate. A caller that simulates scan after scan keeps one and passes it:
// allocated afresh per scan, the two records are returned to the OS at the end of each one (glibc
// trims the heap) and re-faulted page by page in the next, which cost this VM more than the
// closed loop itself (~17,000 page faults per scan with the control record, bench/RESULTS.md).
struct ScanBuffers {
  Eigen::Matrix<double, 6, Eigen::Dynamic> error, control;
};

struct ScanSimOptions {
  std::vector<PeakFilterSetting> peak_filters;  // empty: no peak filter (the paper's "without")
  std::vector<LeadLagSetting> compensators;     // at most one per axis, after its peak filters
  bool feedforward = true;                      // M a_ref on x and y
  bool record_control = true;                   // also keep u per region
  bool progress = false;                        // a progress line on stderr every ~10 % (long runs)
  ScanBuffers* buffers = nullptr;               // reused across calls when given (results identical)
};

struct ScanResult {
  ScanRecord errors;  // count, at the record rate, one RegionRecord per region 1..R
  std::vector<Eigen::Matrix<double, kNumAxes, Eigen::Dynamic>> control;  // u per region (N, N m), same samples
  Vec6 rms_count = Vec6::Zero();  // RMS over all region samples (pooled, mean not removed)
  long steps = 0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
};

// Simulates the scan of `scenario` (trajectory from scenario.scan) and records the error per region.
// Record-rate decimation (control_rate / record_rate = D > 1): linear-phase FIR low-pass
// (Blackman-windowed sinc, cut-off 0.375 record rate, 22 D + 1 taps: flat to 0.25 record rate
// (500 Hz at 2 kHz, the top of the FRF grid), stop band < -73 dB from 0.5 record rate), applied
// offline to the full-rate record, centred (zero phase, no delay), then sampled every D-th control
// sample inside each region. Content between 0.5 and 0.75 record rate (attenuated) may alias into
// 0.25..0.5 record rate, above the band of interest.
ScanResult simulate_scan(const Scenario& scenario, const ScanSimOptions& options = {});

// The decimation filter above (taps, DC gain 1).
std::vector<double> decimation_filter(int factor);

// The closed loop as ONE dense discrete state space (plant incl. delay buffer, peak filters,
// controller): x[k+1] = A x[k] + B w[k], e[k] = Ce x[k] + De w[k], with w = [e_ext (6), f_ext (6)],
// e_ext = r - n (count), f_ext = u_ff + d (N). Linear: no quantization. Used as the benchmark floor
// and as an independent check of the structured loop.
struct DenseClosedLoop {
  Eigen::MatrixXd A, B, Ce, De;
};
DenseClosedLoop dense_closed_loop(const Scenario& scenario, const std::vector<PeakFilterSetting>& filters = {},
                                  const std::vector<LeadLagSetting>& compensators = {});
// The same with each axis' filter chain given as its own SISO discrete state space (any section
// kind; twin/filter_chain.h filter_chain_state_space). Throws std::invalid_argument if one is not SISO.
DenseClosedLoop dense_closed_loop_of_axis_filters(const Scenario& scenario,
                                                  const std::array<DiscreteStateSpace, kNumAxes>& axis_filters);

}  // namespace scantwin::twin
