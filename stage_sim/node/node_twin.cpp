#include "stage_sim/node/node_twin.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "idl/scan_assembler.h"
#include "twin/controller.h"
#include "twin/identification.h"

namespace scantwin::stage_sim {

using Clock = std::chrono::steady_clock;

void TwinNodeOptions::validate() const {
  if (!(speed >= 0.0) || !std::isfinite(speed)) throw std::invalid_argument("--speed must be 'max' or a number > 0");
  if (scans < 0) throw std::invalid_argument("--scans must be >= 0 (0 = until stopped)");
  if (chunk_samples == 0 || chunk_samples > net::kMaxChunkSamples)
    throw std::invalid_argument("--chunk-samples must be in 1.." + std::to_string(net::kMaxChunkSamples));
  if (wait_for_readers < 0) throw std::invalid_argument("--wait-readers must be >= 0");
  if (ack_window == 0) throw std::invalid_argument("--ack-window must be > 0");
  if (!(ack_timeout_s > 0.0)) throw std::invalid_argument("--ack-timeout must be > 0 s");
  if (process_name.empty()) throw std::invalid_argument("process name must not be empty");
  safety.validate();
}

TwinNode::TwinNode(net::Bus& bus, twin::Scenario scenario, TwinNodeOptions options)
    : bus_(bus), scenario_(std::move(scenario)), o_(std::move(options)), status_(bus, o_.process_name, o_.verbose) {
  o_.validate();
  scenario_.validate();
  errors_ = bus_.writer(net::topics::errors);
  frf_writer_ = bus_.writer(net::topics::frf);
  filters_ = bus_.reader(net::topics::filters);
}

TwinNode::~TwinNode() = default;


void TwinNode::set_frf(PlantFrf plant, ControllerFrf controller, bool measured) {
  plant_ = std::move(plant);
  controller_ = std::move(controller);
  frf_measured_ = measured;
  have_frf_ = true;
}

namespace {
std::string describe(const net::FilterSetMsg& f) {
  std::ostringstream s;
  s.precision(5);
  bool any = false;
  for (int l = 0; l < kNumAxes; ++l)
    for (const auto& p : f.axes[l].filters) {
      s << (any ? "; " : "") << axis_name(l) << ": omega " << p.omega_rad_s << " rad/s, rho " << p.rho << ", eta "
        << p.eta;
      any = true;
    }
  if (!any) s << "no peak filters";
  return s.str();
}
}  // namespace

void TwinNode::poll_filter_sets() {
  status_.report_rejections(*filters_);
  if (!have_frf_) return;
  net::FilterSetMsg f;
  while (filters_->take(f)) {
    if (have_pending_ ? f.design_id == pending_.design_id : (f.design_id == active_id_ && active_id_ != 0)) continue;
    const FilterCheckResult r = check_filter_set(f, plant_, controller_, scenario_.control_period_s(), o_.safety);
    if (!r.accepted) {
      ++rejected_;
      status(net::StatusEvent::filter_rejected, "rejected " + r.reason, 0, f.design_id);
      continue;
    }
    ++accepted_;
    status(net::StatusEvent::filter_accepted,
           "accepted filter set " + std::to_string(f.design_id) + " from " + describe_sender(f) + " (" + describe(f) +
               "); applied at the next scan",
           0, f.design_id);
    pending_ = f;
    have_pending_ = true;
  }
}

void TwinNode::identify() {
  status(net::StatusEvent::info, "identification experiment running", 0, 0, net::ProcessState::starting);
  const twin::IdentificationResult id = twin::identify_plant(scenario_);
  twin::DiagonalController ctrl(scenario_.controller);
  ControllerFrf c;
  c.freq_hz = id.measured.freq_hz;
  for (double f : c.freq_hz) c.C.push_back(ctrl.discrete_frf(f));
  set_frf(id.measured, std::move(c), true);
  char buf[160];
  std::snprintf(buf, sizeof buf, "identified the FRF: %zu points, %.0f s simulated in %.2f s", plant_.size(),
                id.simulated_s, id.wall_s);
  status(net::StatusEvent::info, buf);
}

void TwinNode::wait_for_error_readers() {
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (!stopping() && errors_->matched_readers() < o_.wait_for_readers && Clock::now() < end) {
    bus_.wait(std::chrono::milliseconds(20));
    heartbeat_if_due();
  }
  if (errors_->matched_readers() < o_.wait_for_readers)
    status(net::StatusEvent::info, "only " + std::to_string(errors_->matched_readers()) + " of " +
                                       std::to_string(o_.wait_for_readers) + " error readers after 60 s; scanning anyway");
}

void TwinNode::apply_pending_set(std::uint32_t scan_id) {
  active_filters_.clear();
  for (int l = 0; l < kNumAxes; ++l)
    for (std::size_t i = 0; i < pending_.axes[l].filters.size(); ++i)
      active_filters_.push_back(twin::PeakFilterSetting{l, i, pending_.axes[l].filters[i]});
  active_id_ = pending_.design_id;
  have_pending_ = false;
  std::string lat;
  const auto it = scan_end_.find(pending_.based_on_scan);
  if (it != scan_end_.end()) {
    apply_latencies_s_.push_back(std::chrono::duration<double>(Clock::now() - it->second).count());
    char buf[96];
    std::snprintf(buf, sizeof buf, " (%.3f s after the end of scan %u)", apply_latencies_s_.back(),
                  pending_.based_on_scan);
    lat = buf;
  }
  status(net::StatusEvent::filter_applied,
         "applied filter set " + std::to_string(active_id_) + " from scan " + std::to_string(scan_id) + lat, scan_id,
         active_id_);
}

twin::Scenario TwinNode::scenario_for_scan(std::uint32_t scan_id) {
  twin::Scenario sc = scenario_;
  if (!o_.repeat_disturbance) sc.seed = scenario_.seed + scan_id - 1;
  sc.scan.velocity_m_s = scenario_.operation.velocity_for_scan(static_cast<int>(scan_id), scenario_.scan.velocity_m_s);
  if (sc.scan.velocity_m_s != velocity_m_s_) {
    if (velocity_m_s_ > 0.0) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "scan %u: scan velocity %.4g -> %.4g m/s (operation.velocity_schedule): cogging line at %.4g Hz",
                    scan_id, velocity_m_s_, sc.scan.velocity_m_s, sc.scan.velocity_m_s / sc.disturbances.cogging.pitch_m);
      status(net::StatusEvent::info, buf, scan_id, active_id_);
    }
    velocity_m_s_ = sc.scan.velocity_m_s;
  }
  return sc;
}

void TwinNode::publish_chunks(const twin::ScanResult& res, const std::vector<net::ErrorChunkMsg>& chunks) {
  const Clock::time_point t0 = Clock::now();
  for (std::size_t i = 0; i < chunks.size() && !stopping(); ++i) {
    const net::ErrorChunkMsg& c = chunks[i];
    if (o_.speed > 0.0) {  // paced: a chunk goes out when its last sample is due in simulated time
      const RegionRecord& r = res.errors.regions[c.region - 1];
      const double t_end = r.t_s[c.first_sample + c.num_samples() - 1];
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_end / o_.speed));
      while (!stopping() && Clock::now() < due) {
        bus_.wait(std::chrono::duration_cast<std::chrono::milliseconds>(due - Clock::now()) +
                  std::chrono::milliseconds(1));
        poll_filter_sets();
        heartbeat_if_due();
      }
    }
    errors_->write(c);
    if (c.sequence_number % o_.ack_window == o_.ack_window - 1) {
      const auto ms = std::chrono::milliseconds(static_cast<long>(o_.ack_timeout_s * 1000.0));
      if (!errors_->wait_for_acknowledgments(ms) && !warned_ack_) {
        warned_ack_ = true;
        status(net::StatusEvent::info, "a reader did not acknowledge error chunks within the timeout; not waiting "
                                       "for it (it may lose chunks)");
      }
      poll_filter_sets();
      heartbeat_if_due();
    }
  }
}

void TwinNode::finish_scan(std::uint32_t scan_id, const twin::ScanResult& res, std::size_t chunks) {
  scan_end_[scan_id] = Clock::now();
  TwinScanSummary sum;
  sum.scan_id = scan_id;
  sum.design_id = active_id_;
  sum.rms_count = res.rms_count;
  sum.simulated_s = res.simulated_s;
  sum.wall_s = res.wall_s;
  sum.chunks = chunks;
  scans_.push_back(sum);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "scan %u done (design %u, %zu chunks, %.1f s simulated in %.2f s): RMS x %.3f y %.3f tz %.3f z %.3f "
                "tx %.3f ty %.3f count",
                scan_id, active_id_, chunks, res.simulated_s, res.wall_s, res.rms_count[0], res.rms_count[1],
                res.rms_count[2], res.rms_count[3], res.rms_count[4], res.rms_count[5]);
  status(net::StatusEvent::scan_done, buf, scan_id, active_id_);
}

int TwinNode::run() {
  {
    char margins[160];
    std::snprintf(margins, sizeof margins, "; a filter set is applied only if it keeps g_m %.3g dB and Phi_m %.3g deg",
                  o_.safety.margins.gm_db, o_.safety.margins.pm_deg);
    status(net::StatusEvent::info, "starting: scenario '" + scenario_.name + "'" + margins, 0, 0,
           net::ProcessState::starting);
  }
  if (!have_frf_) identify();
  if (stopping()) return 0;
  frf_writer_->write(net::to_message(plant_, controller_, 1, frf_measured_, scenario_.name));
  status(net::StatusEvent::info, "published FRF 1");
  if (o_.wait_for_readers > 0) wait_for_error_readers();
  for (std::uint32_t scan_id = 1; (o_.scans == 0 || scan_id <= static_cast<std::uint32_t>(o_.scans)) && !stopping();
       ++scan_id) {
    // Between scans: the only place a filter set takes effect.
    poll_filter_sets();
    if (have_pending_) apply_pending_set(scan_id);
    const twin::Scenario sc = scenario_for_scan(scan_id);
    twin::ScanSimOptions so;
    so.peak_filters = active_filters_;
    so.record_control = false;
    const twin::ScanResult res = twin::simulate_scan(sc, so);
    if (stopping()) break;
    const std::vector<net::ErrorChunkMsg> chunks =
        net::split_into_chunks(res.errors, scan_id, active_id_, o_.chunk_samples, next_sequence_);
    publish_chunks(res, chunks);
    if (stopping()) break;
    finish_scan(scan_id, res, chunks.size());
  }
  errors_->wait_for_acknowledgments(std::chrono::milliseconds(static_cast<long>(o_.ack_timeout_s * 1000.0)));
  poll_filter_sets();
  status(net::StatusEvent::info, "stopping after " + std::to_string(scans_.size()) + " scans", 0, active_id_,
         net::ProcessState::stopping);
  return 0;
}

}  // namespace scantwin::stage_sim
