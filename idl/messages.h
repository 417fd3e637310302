// Plain C++ mirror of the DDS topic types of idl/scantwin_msgs.idl.
//
// Node logic (stage_sim serve, designer serve, monitor) works on these structs
// only, so it compiles and is tested without Fast DDS (see idl/bus.h; idl/topics.h names
// the topics). The Fast DDS adapter (idl/fastdds/fastdds_bus.cpp) converts them to/from the generated types.
// Units: errors in count, frequencies in Hz, omega in rad/s, time in s.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/sample_sender.h"
#include "twin/axes.h"
#include "twin/frequency_response.h"
#include "twin/lead_lag.h"
#include "twin/peak_filter.h"

namespace scantwin::net {

// Largest number of samples in one error chunk (bounded IDL sequence of 6 * 1024 doubles).
inline constexpr std::size_t kMaxChunkSamples = 1024;
// Largest number of peak filters per axis in a filter set (bounded IDL sequence).
inline constexpr std::size_t kMaxFiltersPerAxis = 16;
// Largest number of cascade stages per axis (bounded IDL sequence) and of a stage's `what`, bytes.
inline constexpr std::size_t kMaxCascadeStages = 32;
inline constexpr std::size_t kMaxStageText = 256;
// Largest scan a received error chunk may describe (what the scan assembler allocates for):
// the scenario loader's regions limit, and 2^24 samples (6 axes x 8 bytes x 2^24 = 805 MB) per region.
inline constexpr std::uint32_t kMaxRegionsInScan = 64;
inline constexpr std::uint32_t kMaxRegionSamples = 1u << 24;

struct ErrorChunkMsg {
  std::uint64_t sequence_number = 0;  // per writer: 0, 1, 2, ...
  std::uint32_t scan_id = 0;          // 1, 2, ...
  std::uint32_t region = 0;           // 1..regions_in_scan
  std::uint32_t regions_in_scan = 0;  // R
  std::uint64_t first_sample = 0;     // index of the chunk's first sample within the region
  std::uint32_t region_samples = 0;   // total samples of the region
  double sample_period_s = 0.0;       // s
  std::uint32_t design_id = 0;        // filter set active during the scan (0 = none)
  std::vector<double> samples;        // samples[6 * i + axis], count
  std::size_t num_samples() const { return samples.size() / kNumAxes; }
};

struct FrequencyResponseMsg {
  std::uint32_t frf_id = 0;
  bool measured = false;
  std::string source;
  std::vector<double> freq_hz;
  std::vector<double> plant_re, plant_im;  // 36 * k + 6 * out + in
  std::vector<double> coherence;           // same layout, or empty
  std::vector<double> controller_re, controller_im;  // 6 * k + l
};

// One stage of how an axis' cascade was reached (issue 20; IDL CascadeStage): alpha after it.
struct CascadeStageMsg {
  std::string what;           // "single filter (paper)", "peak 2 at 11.68 Hz", "compensator", ...
  std::uint32_t sections = 0;  // sections of the axis' cascade after the stage
  double alpha = 0.0;          // eq. (12) alpha_l after the stage, 1 / count
};

// One axis' cascade (issue 20): F_l = prod_i F_i (peak filters, eq. 1) x the optional lead/lag.
struct AxisFiltersMsg {
  std::vector<PeakFilter> filters;  // in series; empty = no peak filter on this axis
  std::optional<LeadLag> compensator;  // (1 + s/w_z) / (1 + s/w_p), after the peak filters
  double alpha = 0.0;                     // eq. (12) scaling, 1 / count
  std::vector<CascadeStageMsg> alpha_stages;  // alpha after each stage, in order (empty: a single filter)
  double predicted_rms_without = 0.0;     // eq. (29), count
  double predicted_rms_with = 0.0;
};

struct FilterSetMsg {
  std::uint32_t design_id = 0;
  std::string designer;
  std::uint32_t frf_id = 0;
  std::uint32_t based_on_scan = 0;
  std::array<AxisFiltersMsg, kNumAxes> axes;
  // Not on the wire: who published the set, filled in by the receiving bus from the writing
  // participant's authenticated identity (FastDdsBus; unauthenticated on an insecure bus and on
  // the in-process MemoryBus). The twin accepts a set only from a designer identity
  // (stage_sim/node/node_filter_check.h); `designer` above is only the name the sender chose.
  SampleSender sender;
};

struct RmsReportMsg {
  std::uint32_t scan_id = 0;
  std::uint32_t region = 0;  // 0 = whole scan
  std::uint32_t design_id = 0;
  std::uint64_t samples = 0;
  std::array<double, kNumAxes> rms{};  // count
};

enum class ProcessState : std::uint32_t { starting = 0, running = 1, stopping = 2, failed = 3 };
enum class StatusEvent : std::uint32_t {
  heartbeat = 0,
  info = 1,
  filter_accepted = 2,
  filter_rejected = 3,
  filter_applied = 4,
  scan_done = 5,
  design_published = 6,
  design_failed = 7,
  samples_rejected = 8,  // a reader dropped received samples it could not decode or that were out of range
  filter_reverted = 9    // the twin took an applied set back after probation (design_id: that set; text: why)
};
inline constexpr StatusEvent kLastStatusEvent = StatusEvent::filter_reverted;

inline const char* to_string(ProcessState s) {
  switch (s) {
    case ProcessState::starting: return "starting";
    case ProcessState::running: return "running";
    case ProcessState::stopping: return "stopping";
    case ProcessState::failed: return "failed";
  }
  return "?";
}
inline const char* to_string(StatusEvent e) {
  switch (e) {
    case StatusEvent::heartbeat: return "heartbeat";
    case StatusEvent::info: return "info";
    case StatusEvent::filter_accepted: return "filter_accepted";
    case StatusEvent::filter_rejected: return "filter_rejected";
    case StatusEvent::filter_applied: return "filter_applied";
    case StatusEvent::scan_done: return "scan_done";
    case StatusEvent::design_published: return "design_published";
    case StatusEvent::design_failed: return "design_failed";
    case StatusEvent::samples_rejected: return "samples_rejected";
    case StatusEvent::filter_reverted: return "filter_reverted";
  }
  return "?";
}

struct DesignRequestMsg {
  std::uint32_t request_id = 0;
  std::string requester;
  std::int32_t axis = -1;    // 0..5, or -1: the designer's configured axes
  double omega_rad_s = 0.0;  // > 0: given filter frequency, rad/s; 0: peak of the error spectrum
  std::string reason;
};

struct StatusMsg {
  std::string process;
  std::uint32_t pid = 0;
  std::uint64_t sequence_number = 0;
  ProcessState state = ProcessState::starting;
  StatusEvent event = StatusEvent::heartbeat;
  std::uint32_t scan_id = 0;
  std::uint32_t design_id = 0;
  std::string text;
};

// ---- conversions between messages and the shared FRF types ---------------------------

inline FrequencyResponseMsg to_message(const PlantFrf& plant, const ControllerFrf& controller,
                                       std::uint32_t frf_id, bool measured, std::string source) {
  if (plant.size() != controller.size() || plant.P.size() != plant.size() ||
      controller.C.size() != controller.size())
    throw std::invalid_argument("to_message: plant and controller FRF sizes differ (" +
                                std::to_string(plant.size()) + " vs " +
                                std::to_string(controller.size()) + " points)");
  const std::size_t K = plant.size();
  FrequencyResponseMsg m;
  m.frf_id = frf_id;
  m.measured = measured;
  m.source = std::move(source);
  m.freq_hz = plant.freq_hz;
  m.plant_re.resize(36 * K);
  m.plant_im.resize(36 * K);
  m.controller_re.resize(6 * K);
  m.controller_im.resize(6 * K);
  const bool coh = plant.coherence.size() == K;
  if (coh) m.coherence.resize(36 * K);
  for (std::size_t k = 0; k < K; ++k) {
    for (int o = 0; o < kNumAxes; ++o) {
      for (int i = 0; i < kNumAxes; ++i) {
        const std::size_t j = 36 * k + 6 * o + i;
        m.plant_re[j] = plant.P[k](o, i).real();
        m.plant_im[j] = plant.P[k](o, i).imag();
        if (coh) m.coherence[j] = plant.coherence[k](o, i);
      }
      m.controller_re[6 * k + o] = controller.C[k](o).real();
      m.controller_im[6 * k + o] = controller.C[k](o).imag();
    }
  }
  return m;
}

// Checks the layout and finiteness of a received FRF message; throws std::invalid_argument
// naming the problem (a malformed message from another process is that process's mistake).
inline void validate(const FrequencyResponseMsg& m) {
  const std::size_t K = m.freq_hz.size();
  if (K == 0) throw std::invalid_argument("FRF message: no frequency points");
  if (m.plant_re.size() != 36 * K || m.plant_im.size() != 36 * K)
    throw std::invalid_argument("FRF message: plant arrays must have 36 * K values");
  if (m.controller_re.size() != 6 * K || m.controller_im.size() != 6 * K)
    throw std::invalid_argument("FRF message: controller arrays must have 6 * K values");
  if (!m.coherence.empty() && m.coherence.size() != 36 * K)
    throw std::invalid_argument("FRF message: coherence must be empty or have 36 * K values");
  for (std::size_t k = 0; k < K; ++k) {
    if (!std::isfinite(m.freq_hz[k]) || m.freq_hz[k] <= 0.0 ||
        (k > 0 && !(m.freq_hz[k] > m.freq_hz[k - 1])))
      throw std::invalid_argument("FRF message: freq_hz must be finite, > 0, strictly increasing (point " +
                                  std::to_string(k) + ")");
  }
  auto finite = [](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x))
        throw std::invalid_argument(std::string("FRF message: non-finite value in ") + what);
  };
  finite(m.plant_re, "plant_re");
  finite(m.plant_im, "plant_im");
  finite(m.controller_re, "controller_re");
  finite(m.controller_im, "controller_im");
  finite(m.coherence, "coherence");
}

// An FRF on the (validated) message's grid, its per-point values `points` sized, not yet set.
template <class Frf, class Points>
Frf frf_on_message_grid(const FrequencyResponseMsg& m, Points Frf::*points) {
  validate(m);
  Frf f;
  f.freq_hz = m.freq_hz;
  (f.*points).resize(m.freq_hz.size());
  return f;
}

inline PlantFrf plant_from_message(const FrequencyResponseMsg& m) {
  PlantFrf p = frf_on_message_grid(m, &PlantFrf::P);
  const std::size_t K = m.freq_hz.size();
  if (!m.coherence.empty()) p.coherence.resize(K);
  for (std::size_t k = 0; k < K; ++k)
    for (int o = 0; o < kNumAxes; ++o)
      for (int i = 0; i < kNumAxes; ++i) {
        const std::size_t j = 36 * k + 6 * o + i;
        p.P[k](o, i) = cdouble(m.plant_re[j], m.plant_im[j]);
        if (!m.coherence.empty()) p.coherence[k](o, i) = m.coherence[j];
      }
  return p;
}

inline ControllerFrf controller_from_message(const FrequencyResponseMsg& m) {
  ControllerFrf c = frf_on_message_grid(m, &ControllerFrf::C);
  const std::size_t K = m.freq_hz.size();
  for (std::size_t k = 0; k < K; ++k)
    for (int l = 0; l < kNumAxes; ++l)
      c.C[k](l) = cdouble(m.controller_re[6 * k + l], m.controller_im[6 * k + l]);
  return c;
}

// ---- checks of received samples ---------------------------------------------------------
// One per type, of what the nodes rely on before they look at a sample (sizes they allocate
// for, indices they use); the Fast DDS reader calls them on every sample and drops (and
// counts) the ones that throw. Each throws std::invalid_argument naming the problem. Values a
// node judges itself with its own reason (a filter set's omega, rho, eta: the twin's check) are
// left to that node.

inline void validate(const ErrorChunkMsg& m) {
  auto bad = [](const std::string& why) { throw std::invalid_argument("error chunk: " + why); };
  if (m.samples.size() % kNumAxes != 0 || m.samples.size() > kNumAxes * kMaxChunkSamples)
    bad(std::to_string(m.samples.size()) + " values is not a multiple of 6 or exceeds 6 x " +
        std::to_string(kMaxChunkSamples));
  if (m.regions_in_scan < 1 || m.regions_in_scan > kMaxRegionsInScan)
    bad("regions_in_scan " + std::to_string(m.regions_in_scan) + " out of range 1.." +
        std::to_string(kMaxRegionsInScan));
  if (m.region < 1 || m.region > m.regions_in_scan)
    bad("region " + std::to_string(m.region) + " out of range 1.." + std::to_string(m.regions_in_scan));
  if (m.region_samples < 1 || m.region_samples > kMaxRegionSamples)
    bad("region_samples " + std::to_string(m.region_samples) + " out of range 1.." +
        std::to_string(kMaxRegionSamples));
  if (m.first_sample > m.region_samples || m.num_samples() > m.region_samples - m.first_sample)
    bad("samples " + std::to_string(m.first_sample) + " + " + std::to_string(m.num_samples()) +
        " run past the region's " + std::to_string(m.region_samples));
  if (!(std::isfinite(m.sample_period_s) && m.sample_period_s > 0.0))
    bad("sample_period_s must be finite and > 0");
  for (double x : m.samples)
    if (!std::isfinite(x)) bad("non-finite sample value");
}

inline void validate(const FilterSetMsg& m) {
  for (int l = 0; l < kNumAxes; ++l) {
    if (m.axes[l].filters.size() > kMaxFiltersPerAxis)
      throw std::invalid_argument("filter set: " + std::to_string(m.axes[l].filters.size()) +
                                  " peak filters on axis " + axis_name(l) + " (at most " +
                                  std::to_string(kMaxFiltersPerAxis) + ")");
    const auto& st = m.axes[l].alpha_stages;
    if (st.size() > kMaxCascadeStages)
      throw std::invalid_argument("filter set: " + std::to_string(st.size()) + " cascade stages on axis " + axis_name(l) +
                                  " (at most " + std::to_string(kMaxCascadeStages) + ")");
    for (std::size_t k = 0; k < st.size(); ++k) {
      if (st[k].what.size() > kMaxStageText)
        throw std::invalid_argument("filter set: cascade stage " + std::to_string(k) + " on axis " + axis_name(l) +
                                    ": 'what' longer than " + std::to_string(kMaxStageText) + " bytes");
      if (!(std::isfinite(st[k].alpha) && st[k].alpha >= 0.0))
        throw std::invalid_argument("filter set: cascade stage " + std::to_string(k) + " on axis " + axis_name(l) +
                                    ": alpha must be finite and >= 0");
    }
    if (const auto& c = m.axes[l].compensator;
        c && static_cast<std::uint32_t>(c->kind) > static_cast<std::uint32_t>(LeadLagKind::lag))
      throw std::invalid_argument("filter set: unknown compensator kind " +
                                  std::to_string(static_cast<std::uint32_t>(c->kind)) + " on axis " + axis_name(l));
  }
}

// Whether two filter sets carry the same cascades (per axis the peak filters in order, omega, rho, eta
// within rel_tol relative, and the same lead/lag, w_z and w_p within rel_tol): how the twin and the
// designer recognize a set reverted after probation.
inline bool same_filters(const FilterSetMsg& a, const FilterSetMsg& b, double rel_tol = 1e-3) {
  auto close = [&](double x, double y) { return std::abs(x - y) <= rel_tol * std::max(std::abs(x), std::abs(y)); };
  for (int l = 0; l < kNumAxes; ++l) {
    if (a.axes[l].filters.size() != b.axes[l].filters.size()) return false;
    for (std::size_t i = 0; i < a.axes[l].filters.size(); ++i) {
      const PeakFilter &p = a.axes[l].filters[i], &q = b.axes[l].filters[i];
      if (!close(p.omega_rad_s, q.omega_rad_s) || !close(p.rho, q.rho) || !close(p.eta, q.eta)) return false;
    }
    const auto &c = a.axes[l].compensator, &d = b.axes[l].compensator;
    if (c.has_value() != d.has_value()) return false;
    if (c && (!close(c->w_z_rad_s, d->w_z_rad_s) || !close(c->w_p_rad_s, d->w_p_rad_s))) return false;
  }
  return true;
}

// No node indexes or allocates by an RMS report's fields (a NaN RMS of an empty region is data).
inline void validate(const RmsReportMsg&) {}

inline void validate(const StatusMsg& m) {
  if (static_cast<std::uint32_t>(m.state) > static_cast<std::uint32_t>(ProcessState::failed))
    throw std::invalid_argument("status: unknown process state " + std::to_string(static_cast<std::uint32_t>(m.state)));
  if (static_cast<std::uint32_t>(m.event) > static_cast<std::uint32_t>(kLastStatusEvent))
    throw std::invalid_argument("status: unknown event " + std::to_string(static_cast<std::uint32_t>(m.event)));
}

inline void validate(const DesignRequestMsg& m) {
  if (m.axis < -1 || m.axis >= kNumAxes)
    throw std::invalid_argument("design request: axis " + std::to_string(m.axis) + " out of range -1..5");
  if (!(std::isfinite(m.omega_rad_s) && m.omega_rad_s >= 0.0))
    throw std::invalid_argument("design request: omega_rad_s must be finite and >= 0");
}

}  // namespace scantwin::net
