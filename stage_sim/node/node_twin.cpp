#include "stage_sim/node/node_twin.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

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
  for (const auto& r : wait_for_roles)
    if (r.empty()) throw std::invalid_argument("--wait-reader-roles: an empty name");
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
  for (int l = 0; l < kNumAxes; ++l) {
    for (const auto& p : f.axes[l].filters) {
      s << (any ? "; " : "") << axis_name(l) << ": omega " << p.omega_rad_s << " rad/s, rho " << p.rho << ", eta "
        << p.eta;
      any = true;
    }
    if (const auto& c = f.axes[l].compensator) {
      s << (any ? "; " : "") << axis_name(l) << ": " << to_string(c->kind) << " w_z " << c->w_z_rad_s << " rad/s, w_p "
        << c->w_p_rad_s << " rad/s";
      any = true;
    }
  }
  if (!any) s << "no filters";
  return s.str();
}
}  // namespace

void TwinNode::poll_filter_sets() {
  status_.report_rejections(*filters_);
  if (!have_frf_) return;
  net::FilterSetMsg f;
  while (filters_->take(f)) {
    if (have_pending_ ? f.design_id == pending_.design_id : (f.design_id == active_id_ && active_id_ != 0)) continue;
    if (const std::uint32_t was = same_as_reverted(f)) {
      ++rejected_;
      status(net::StatusEvent::filter_rejected,
             "rejected filter set " + std::to_string(f.design_id) + " from '" + f.designer + "': " +
                 (was == f.design_id ? "it was" : "its filters equal filter set " + std::to_string(was) + ", which was") +
                 " reverted after probation",
             0, f.design_id);
      continue;
    }
    const FilterCheckResult r = check_filter_set(f, plant_, controller_, scenario_.control_period_s(), o_.safety, scenario_);
    if (!r.accepted) {
      ++rejected_;
      status(net::StatusEvent::filter_rejected, "rejected " + r.reason, 0, f.design_id);
      continue;
    }
    ++accepted_;
    status(net::StatusEvent::filter_accepted,
           "accepted filter set " + std::to_string(f.design_id) + " from " + describe_sender(f) + " (" + describe(f) +
               "); applied at the next scan; stability: " + r.figures(),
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

bool TwinNode::error_readers_ready() const {
  const std::vector<std::string> names = errors_->matched_reader_participants();
  if (static_cast<int>(names.size()) < o_.wait_for_readers) return false;
  std::vector<std::string> left = names;  // each reader stands for one role
  for (const auto& role : o_.wait_for_roles) {
    const auto it = std::find(left.begin(), left.end(), role);
    if (it == left.end()) return false;
    left.erase(it);
  }
  return true;
}

void TwinNode::wait_for_error_readers() {
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (!stopping() && !error_readers_ready() && Clock::now() < end) {
    bus_.wait(std::chrono::milliseconds(20));
    heartbeat_if_due();
  }
  if (!error_readers_ready()) {
    std::string seen;
    for (const auto& n : errors_->matched_reader_participants()) seen += (seen.empty() ? "" : ", ") + (n.empty() ? "?" : n);
    std::string roles;
    for (const auto& r : o_.wait_for_roles) roles += (roles.empty() ? "" : ", ") + r;
    status(net::StatusEvent::info, "after 60 s the error stream has readers [" + seen + "], waited for " +
                                       std::to_string(o_.wait_for_readers) + (roles.empty() ? "" : " including " + roles) +
                                       "; scanning anyway");
  }
}

void TwinNode::activate(const net::FilterSetMsg& set) {
  active_set_ = set;
  active_filters_.clear();
  for (int l = 0; l < kNumAxes; ++l)
    for (std::size_t i = 0; i < set.axes[l].filters.size(); ++i)
      active_filters_.push_back(twin::PeakFilterSetting{l, i, set.axes[l].filters[i]});
  active_compensators_.clear();
  for (int l = 0; l < kNumAxes; ++l)
    if (const auto& c = set.axes[l].compensator) active_compensators_.push_back(twin::LeadLagSetting{l, *c});
  active_id_ = set.design_id;
}

void TwinNode::apply_pending_set(std::uint32_t scan_id) {
  previous_set_ = active_set_;
  // Probation against the last scan that ran with the set before (none: nothing to compare with).
  probation_left_ = 0;
  if (!scans_.empty() && scans_.back().design_id == active_id_ && scenario_.operation.probation.scans > 0) {
    probation_left_ = scenario_.operation.probation.scans;
    probation_reference_ = scans_.back().rms_count;
  }
  activate(pending_);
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
         "applied filter set " + std::to_string(active_id_) + " from scan " + std::to_string(scan_id) + lat +
             (probation_left_ > 0 ? "; on probation for " + std::to_string(probation_left_) + " scan(s)" : ""),
         scan_id, active_id_);
  save_state();
}

std::uint32_t TwinNode::same_as_reverted(const net::FilterSetMsg& f) const {
  for (const auto& [id, r] : reverted_)
    if (id == f.design_id || net::same_filters(r, f)) return id;
  return 0;
}

void TwinNode::judge_probation(std::uint32_t scan_id, const twin::ScanResult& res) {
  if (probation_left_ <= 0 || active_id_ == 0) return;
  const auto& pr = scenario_.operation.probation;
  std::ostringstream why;
  why.precision(4);
  for (int a = 0; a < kNumAxes; ++a) {
    const double before = probation_reference_[a], now = res.rms_count[a];
    const double bound = (1.0 + pr.max_rms_rise) * before + pr.rms_floor_count;
    if (now > bound)
      why << (why.tellp() > 0 ? "; " : "") << "RMS " << axis_name(a) << " rose " << before << " -> " << now
          << " count (" << (before > 0 ? 100.0 * (now - before) / before : 0.0) << " %; allowed up to " << bound << ")";
  }
  if (pr.max_control_rms > 0.0)
    for (int a = 0; a < kNumAxes; ++a) {
      double ss = 0.0;
      Eigen::Index n = 0;
      for (const auto& u : res.control) {
        ss += u.row(a).squaredNorm();
        n += u.cols();
      }
      const double rms = n > 0 ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
      if (rms > pr.max_control_rms)
        why << (why.tellp() > 0 ? "; " : "") << "control effort " << axis_name(a) << " RMS " << rms
            << " N or N m exceeds " << pr.max_control_rms;
    }
  if (why.tellp() == 0) {
    if (--probation_left_ == 0)
      status(net::StatusEvent::info,
             "filter set " + std::to_string(active_id_) + " passed probation (scan " + std::to_string(scan_id) + ")",
             scan_id, active_id_);
    save_state();
    return;
  }
  const std::uint32_t bad = active_id_;
  reverted_[bad] = active_set_;
  probation_left_ = 0;
  activate(previous_set_);
  status(net::StatusEvent::filter_reverted,
         "reverted filter set " + std::to_string(bad) + " after scan " + std::to_string(scan_id) + ": " + why.str() +
             "; back to " + (active_id_ == 0 ? std::string("no filter") : "filter set " + std::to_string(active_id_)) +
             " from the next scan; set " + std::to_string(bad) + " and sets with its filters are not applied again",
         scan_id, bad);
  save_state();
}

twin::Scenario TwinNode::scenario_for_scan(std::uint32_t scan_id) {
  twin::Scenario sc = scenario_;
  if (!o_.repeat_disturbance) sc.seed = scenario_.seed + scan_id - 1;
  sc.scan.velocity_m_s = scenario_.operation.velocity_for_scan(static_cast<int>(scan_id), scenario_.scan.velocity_m_s);
  sc.disturbances = twin::disturbances_for_scan(scenario_.disturbances, scenario_.operation.line_schedule,
                                               static_cast<int>(scan_id));  // operation.line_schedule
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
  if (o_.wait_for_readers > 0 || !o_.wait_for_roles.empty()) wait_for_error_readers();
  const std::uint32_t first_scan = resume_state();
  for (std::uint32_t scan_id = first_scan; (o_.scans == 0 || scan_id <= static_cast<std::uint32_t>(o_.scans)) && !stopping();
       ++scan_id) {
    // Between scans: the only place a filter set takes effect.
    poll_filter_sets();
    if (have_pending_) apply_pending_set(scan_id);
    scan_started_ = scan_id;
    save_state();
    const twin::Scenario sc = scenario_for_scan(scan_id);
    twin::ScanSimOptions so;
    so.peak_filters = active_filters_;
    so.compensators = active_compensators_;
    so.record_control = probation_left_ > 0 && scenario_.operation.probation.max_control_rms > 0.0;
    so.buffers = &scan_buffers_;
    const twin::ScanResult res = twin::simulate_scan(sc, so);
    if (stopping()) break;
    const std::vector<net::ErrorChunkMsg> chunks =
        net::split_into_chunks(res.errors, scan_id, active_id_, o_.chunk_samples, next_sequence_);
    publish_chunks(res, chunks);
    if (stopping()) break;
    finish_scan(scan_id, res, chunks.size());
    scan_done_ = scan_id;
    judge_probation(scan_id, res);
    save_state();
  }
  const std::chrono::milliseconds ack(static_cast<long>(o_.ack_timeout_s * 1000.0));
  errors_->wait_for_acknowledgments(ack);
  // The FRF too: it is one large, fragmented sample; a writer deleted before every reader has it
  // takes its repair with it (under packet loss the monitor ended a run without it).
  if (frf_writer_) frf_writer_->wait_for_acknowledgments(ack);
  poll_filter_sets();
  status(net::StatusEvent::info, "stopping after " + std::to_string(scans_.size()) + " scans", 0, active_id_,
         net::ProcessState::stopping);
  return 0;
}

// ---- the state file -------------------------------------------------------------------

namespace {

nlohmann::json set_to_json(const net::FilterSetMsg& f) {
  nlohmann::json j = {{"design_id", f.design_id}, {"designer", f.designer}, {"frf_id", f.frf_id},
                      {"based_on_scan", f.based_on_scan}, {"axes", nlohmann::json::array()}};
  for (int l = 0; l < kNumAxes; ++l) {
    nlohmann::json peaks = nlohmann::json::array();
    for (const auto& p : f.axes[l].filters) peaks.push_back({p.omega_rad_s, p.rho, p.eta});
    nlohmann::json axis = {{"peaks_omega_rho_eta", peaks},
                           {"alpha", f.axes[l].alpha},
                           {"predicted_rms_without", f.axes[l].predicted_rms_without},
                           {"predicted_rms_with", f.axes[l].predicted_rms_with}};
    if (const auto& c = f.axes[l].compensator)
      axis["compensator"] = {{"kind", to_string(c->kind)}, {"w_z_rad_s", c->w_z_rad_s}, {"w_p_rad_s", c->w_p_rad_s}};
    j["axes"].push_back(axis);
  }
  return j;
}

net::FilterSetMsg set_from_json(const nlohmann::json& j) {
  net::FilterSetMsg f;
  f.design_id = j.at("design_id").get<std::uint32_t>();
  f.designer = j.at("designer").get<std::string>();
  f.frf_id = j.at("frf_id").get<std::uint32_t>();
  f.based_on_scan = j.at("based_on_scan").get<std::uint32_t>();
  const auto& axes = j.at("axes");
  if (axes.size() != static_cast<std::size_t>(kNumAxes)) throw std::invalid_argument("axes: expected 6 entries");
  for (int l = 0; l < kNumAxes; ++l) {
    const auto& a = axes.at(static_cast<std::size_t>(l));
    for (const auto& p : a.at("peaks_omega_rho_eta"))
      f.axes[l].filters.push_back(PeakFilter{p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()});
    if (a.contains("compensator")) {  // absent in state files of twins before issue 20
      const auto& c = a.at("compensator");
      const std::string kind = c.at("kind").get<std::string>();
      if (kind != "lead" && kind != "lag") throw std::invalid_argument("compensator kind '" + kind + "' is not lead or lag");
      f.axes[l].compensator = LeadLag{kind == "lead" ? LeadLagKind::lead : LeadLagKind::lag,
                                      c.at("w_z_rad_s").get<double>(), c.at("w_p_rad_s").get<double>()};
    }
    f.axes[l].alpha = a.at("alpha").get<double>();
    f.axes[l].predicted_rms_without = a.at("predicted_rms_without").get<double>();
    f.axes[l].predicted_rms_with = a.at("predicted_rms_with").get<double>();
  }
  net::validate(f);
  return f;
}

}  // namespace

void TwinNode::save_state() const {
  if (o_.state_file.empty()) return;
  nlohmann::json j = {{"format", "scantwin stage_sim state v1"},
                      {"scenario", scenario_.name},
                      {"scan_started", scan_started_},
                      {"scan_done", scan_done_},
                      {"active", set_to_json(active_set_)},
                      {"previous", set_to_json(previous_set_)},
                      {"probation_left", probation_left_},
                      {"probation_reference_rms", std::vector<double>(probation_reference_.data(), probation_reference_.data() + kNumAxes)},
                      {"reverted", nlohmann::json::array()}};
  for (const auto& [id, r] : reverted_) j["reverted"].push_back(set_to_json(r));
  // Written whole to a temporary file, synced, then renamed over the old one: a crash leaves the
  // old state or the new one, never a mix.
  const std::string tmp = o_.state_file + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << j.dump(1) << "\n";
    f.flush();
    if (!f) throw std::runtime_error(tmp + ": cannot write the twin's state");
  }
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (std::rename(tmp.c_str(), o_.state_file.c_str()) != 0)
    throw std::runtime_error(o_.state_file + ": cannot replace the twin's state: " + std::strerror(errno));
}

std::uint32_t TwinNode::resume_state() {
  if (o_.state_file.empty()) return 1;
  std::ifstream f(o_.state_file);
  if (!f) return 1;  // first start
  nlohmann::json j;
  net::FilterSetMsg active, previous;
  try {
    j = nlohmann::json::parse(f);
    if (j.at("format").get<std::string>() != "scantwin stage_sim state v1") throw std::invalid_argument("unknown format");
    if (j.at("scenario").get<std::string>() != scenario_.name)
      throw std::invalid_argument("written for scenario '" + j.at("scenario").get<std::string>() + "', not '" +
                                  scenario_.name + "'");
    active = set_from_json(j.at("active"));
    previous = set_from_json(j.at("previous"));
    for (const auto& r : j.at("reverted")) {
      const net::FilterSetMsg s = set_from_json(r);
      reverted_[s.design_id] = s;
    }
    scan_started_ = j.at("scan_started").get<std::uint32_t>();
    scan_done_ = j.at("scan_done").get<std::uint32_t>();
    probation_left_ = j.at("probation_left").get<int>();
    const auto ref = j.at("probation_reference_rms").get<std::vector<double>>();
    if (ref.size() != static_cast<std::size_t>(kNumAxes)) throw std::invalid_argument("probation_reference_rms: 6 values");
    for (int a = 0; a < kNumAxes; ++a) probation_reference_[a] = ref[static_cast<std::size_t>(a)];
  } catch (const std::exception& e) {
    throw std::invalid_argument(o_.state_file + ":0: not a usable twin state file: " + e.what());
  }
  std::string what = "no filter";
  if (active.design_id != 0) {
    // Checked again on this twin's own FRF, as any received set: a state file is input.
    const FilterCheckResult r = check_filter_set(active, plant_, controller_, scenario_.control_period_s(), o_.safety, scenario_);
    if (r.accepted) {
      activate(active);
      previous_set_ = previous;
      what = "filter set " + std::to_string(active.design_id) +
             (probation_left_ > 0 ? " (still on probation)" : "");
    } else {
      probation_left_ = 0;
      what = "no filter (the saved filter set " + std::to_string(active.design_id) + " fails this twin's check: " + r.reason + ")";
    }
  }
  // The scan that was running when the twin ended is lost; numbering goes on after it.
  const std::uint32_t next = std::max(scan_started_, scan_done_) + 1;
  std::string lost;
  if (scan_started_ > scan_done_) lost = "scan " + std::to_string(scan_started_) + " was interrupted and is lost; ";
  status(net::StatusEvent::info,
         "resumed from the state file " + o_.state_file + ": " + lost + "continuing with scan " + std::to_string(next) +
             " with " + what + ", " + std::to_string(reverted_.size()) + " reverted set(s) remembered",
         next, active_id_);
  save_state();
  return next;
}

}  // namespace scantwin::stage_sim
