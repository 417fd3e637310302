#include "designer/node/node_designer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "designer/core/cascade.h"
#include "designer/core/disturbance.h"
#include "designer/core/peak.h"
#include "designer/core/prediction.h"
#include "designer/core/spectra.h"

namespace scantwin::designer {

using Clock = std::chrono::steady_clock;

namespace {
// Cap of the filter-removal map (Eq29Predictor::transform), 10 = 20 dB: a broad running filter
// (rho = 1 lifts the loop gain by ~13 dB at 0.8 omega) is still undone where a new line may sit,
// while its narrow core (up to rho / eta, 50-70 dB) keeps the measured error.
constexpr double kRemovalMaxGain = 10.0;

// A new line closer than this (relative) to a running peak filter is that filter's line.
constexpr double kSameLine = 0.05;

// A set's sections per axis as the design works on them (filter_section.h), and back (issue 20).
Cascade sections_of(const net::AxisFiltersMsg& a) {
  Cascade c;
  for (const auto& p : a.filters) c.push_back(FilterSection::peak(p, p.omega_rad_s));
  if (a.compensator) c.push_back(FilterSection::lead(a.compensator->w_z_rad_s, a.compensator->w_p_rad_s));
  return c;
}
Eq29Predictor::CascadeBank bank_of(const net::FilterSetMsg& s) {
  Eq29Predictor::CascadeBank b;
  for (int l = 0; l < kNumAxes; ++l) b[static_cast<std::size_t>(l)] = sections_of(s.axes[l]);
  return b;
}
void put_sections(net::AxisFiltersMsg& a, const Cascade& c) {
  a.filters.clear();
  a.compensator.reset();
  for (const FilterSection& s : c) {
    if (s.kind == FilterSection::Kind::Peak) {
      a.filters.push_back(s.as_peak());
    } else {
      if (a.compensator) throw std::logic_error("designer node: a cascade with more than one lead/lag section");
      a.compensator = LeadLag::of(s.w_z_rad_s, s.w_p_rad_s);
    }
  }
}
bool has_compensator(const net::FilterSetMsg& s) {
  for (const auto& a : s.axes)
    if (a.compensator) return true;
  return false;
}
// "peaks 6.54, 7.5 Hz + lead 31.2 .. 52.1 Hz" (or "no filter").
std::string describe_cascade(const net::AxisFiltersMsg& a) {
  std::ostringstream s;
  s.precision(4);
  for (std::size_t i = 0; i < a.filters.size(); ++i)
    s << (i == 0 ? (a.filters.size() > 1 ? "peaks " : "peak ") : ", ") << a.filters[i].omega_rad_s / (2 * M_PI);
  if (!a.filters.empty()) s << " Hz";
  if (a.compensator)
    s << (a.filters.empty() ? "" : " + ") << to_string(a.compensator->kind) << " " << a.compensator->w_z_rad_s / (2 * M_PI)
      << " .. " << a.compensator->w_p_rad_s / (2 * M_PI) << " Hz";
  if (a.filters.empty() && !a.compensator) s << "no filter";
  return s.str();
}
}  // namespace

std::string design_request_tag(const net::DesignRequestMsg& rq) {
  return "request " + std::to_string(rq.request_id) + " from '" + rq.requester + "'";
}

namespace {
std::string request_reason(const net::DesignRequestMsg& rq) {
  return design_request_tag(rq) + (rq.reason.empty() ? "" : " (" + rq.reason + ")");
}
}  // namespace

void DesignerNodeOptions::validate() const {
  if (axes.empty()) throw std::invalid_argument("--axis: at least one axis to design");
  for (int a : axes)
    if (a < 0 || a >= kNumAxes) throw std::invalid_argument("--axis: axis index out of range");
  if (!(redesign_threshold > 0.0)) throw std::invalid_argument("--redesign-threshold must be > 0");
  if (!(redesign_peak_shift > 0.0)) throw std::invalid_argument("--redesign-peak-shift must be > 0");
  if (!(redesign_line_factor > 1.0)) throw std::invalid_argument("--redesign-line-factor must be > 1");
  if (max_designs < 0) throw std::invalid_argument("--max-designs must be >= 0");
  if (!(cascade_gone_fraction > 0.0 && cascade_gone_fraction < 1.0))
    throw std::invalid_argument("cascade_gone_fraction must be in (0, 1)");
  if (!(cascade_redesign_margin >= 0.0 && cascade_redesign_margin < 1.0))
    throw std::invalid_argument("cascade_redesign_margin must be in [0, 1)");
  design.validate();
}

void DesignerNodeOptions::take_running_settings(bool axes_from_flag) {
  const Options::Running& r = design.running;
  if (!axes_from_flag && !r.axes.empty()) axes = r.axes;
  if (r.cascade_gone_fraction) cascade_gone_fraction = *r.cascade_gone_fraction;
  if (r.cascade_redesign_margin) cascade_redesign_margin = *r.cascade_redesign_margin;
}

DesignerNode::DesignerNode(net::Bus& bus, DesignerNodeOptions options)
    : bus_(bus), o_(std::move(options)), status_(bus, o_.process_name, o_.verbose) {
  o_.validate();
  frf_reader_ = bus_.reader(net::topics::frf);
  errors_ = bus_.reader(net::topics::errors);
  filters_in_ = bus_.reader(net::topics::filters);
  requests_ = bus_.reader(net::topics::design_requests);
  status_in_ = bus_.reader(net::topics::status);
  filters_out_ = bus_.writer(net::topics::filters);
}

DesignerNode::~DesignerNode() = default;

bool DesignerNode::step(std::chrono::milliseconds wait) {
  if (stop_.load()) return false;
  bool any = false;
  net::FrequencyResponseMsg f;
  while (frf_reader_->take(f)) {
    any = true;
    try {
      plant_ = net::plant_from_message(f);
      controller_ = net::controller_from_message(f);
      frf_id_ = f.frf_id;
      have_frf_ = true;
      eq29_ = std::make_unique<Eq29Predictor>(plant_, controller_);
      detect_hz_.clear();
      for (double fk : plant_.freq_hz) {
        const bool in = o_.design.peak_band_hz ? (fk >= (*o_.design.peak_band_hz)[0] && fk <= (*o_.design.peak_band_hz)[1])
                                               : fk <= 100.0;
        if (in) detect_hz_.push_back(fk);
      }
      status(net::StatusEvent::info, "received FRF " + std::to_string(f.frf_id) + " ('" + f.source + "', " +
                                         std::to_string(f.freq_hz.size()) + " points, " +
                                         (f.measured ? "measured" : "analytic") + ")");
    } catch (const std::invalid_argument& e) {
      status(net::StatusEvent::info, std::string("ignored a malformed FRF: ") + e.what());
    }
  }
  net::FilterSetMsg fs;
  while (filters_in_->take(fs)) {  // ours, a predecessor's (continue the numbering) or another's
    any = true;
    if (fs.design_id > last_design_id_) last_design_id_ = fs.design_id;
    sets_[fs.design_id] = fs;
  }
  net::StatusMsg st;
  while (status_in_->take(st))
    if (st.event == net::StatusEvent::filter_reverted) {
      any = true;
      on_revert(st);
    } else if (st.event == net::StatusEvent::filter_rejected) {
      any = true;
      on_twin_status(st);
    }
  net::DesignRequestMsg rq;
  while (requests_->take(rq) && !stop_.load()) {
    any = true;
    on_request(rq);
  }
  net::ErrorChunkMsg c;
  while (errors_->take(c) && !stop_.load()) {
    any = true;
    if (auto scan = assembler_.add(c)) on_scan(*scan);
  }
  status_.report_rejections(*frf_reader_);
  status_.report_rejections(*filters_in_);
  status_.report_rejections(*requests_);
  status_.report_rejections(*errors_);
  status_.report_rejections(*status_in_);
  status_.heartbeat_if_due(have_frf_ ? "ready" : "waiting for the FRF", last_design_id_);
  if (!any) bus_.wait(wait);
  return !stop_.load();
}

int DesignerNode::run() {
  status(net::StatusEvent::info, "starting", 0, 0, net::ProcessState::starting);
  while (step(std::chrono::milliseconds(200))) {
  }
  status(net::StatusEvent::info, "stopping", 0, last_design_id_, net::ProcessState::stopping);
  return 0;
}

std::optional<ScanRecord> DesignerNode::unfiltered_equivalent(const net::CompletedScan& scan) {
  if (scan.design_id == 0) return scan.record;
  const auto it = sets_.find(scan.design_id);
  if (it == sets_.end()) {
    status(net::StatusEvent::info,
           "scan " + std::to_string(scan.scan_id) + " ran with filter set " + std::to_string(scan.design_id) +
               ", which this designer has not received: not used",
           scan.scan_id, scan.design_id);
    return std::nullopt;
  }
  Eq29Predictor::FilterBank active;
  for (int a = 0; a < kNumAxes; ++a) active[static_cast<std::size_t>(a)] = it->second.axes[a].filters;
  try {
    if (has_compensator(it->second))  // a cascade's lead/lag is removed too
      return eq29_->transform_cascades(scan.record, bank_of(it->second), {}, kRemovalMaxGain);
    return eq29_->transform(scan.record, active, Eq29Predictor::FilterBank{}, kRemovalMaxGain);
  } catch (const std::invalid_argument& e) {
    status(net::StatusEvent::info,
           "scan " + std::to_string(scan.scan_id) + ": cannot remove filter set " + std::to_string(scan.design_id) +
               " from its errors: " + e.what(),
           scan.scan_id, scan.design_id);
    return std::nullopt;
  }
}

DesignerNode::Reference DesignerNode::reference_of(const ScanRecord& record) const {
  const int axis = o_.axes.front();
  Reference r;
  r.rms = pooled_rms(record)[axis];
  const std::vector<Vec6> amp = average_amplitude(region_spectra_at(record, plant_.freq_hz));
  const PeakEstimate p = find_peak(plant_.freq_hz, amp, axis, o_.design.peak_band_hz);
  r.peak_hz = p.f_hz;
  r.peak_index = p.index;
  for (const auto& a : amp) r.amp.push_back(a(axis));
  return r;
}

std::vector<double> DesignerNode::axis_amplitude(const ScanRecord& record) const {
  std::vector<double> out;
  if (detect_hz_.empty()) return out;
  const std::vector<Vec6> amp = average_amplitude(region_spectra_at(record, detect_hz_));
  out.reserve(amp.size());
  for (const auto& a : amp) out.push_back(a(o_.axes.front()));
  return out;
}

void DesignerNode::on_request(const net::DesignRequestMsg& rq) {
  const std::string id = design_request_tag(rq);
  if (rq.axis < -1 || rq.axis >= kNumAxes || !std::isfinite(rq.omega_rad_s) || rq.omega_rad_s < 0.0) {
    status(net::StatusEvent::design_failed,
           id + " ignored: axis must be -1..5 and omega_rad_s >= 0 (got axis " + std::to_string(rq.axis) + ")");
    return;
  }
  if (have_frf_ && last_scan_) {
    if (auto e0 = unfiltered_equivalent(*last_scan_)) {
      design_from(*last_scan_, *e0, request_reason(rq), &rq);
      return;
    }
  }
  pending_requests_.push_back(rq);
  status(net::StatusEvent::info, id + " queued: designing from the next complete scan");
}

void DesignerNode::on_revert(const net::StatusMsg& s) {
  const auto it = sets_.find(s.design_id);
  if (it == sets_.end() || reverted_.count(s.design_id) != 0) return;
  reverted_[s.design_id] = it->second;
  // The twin went back to the set before: stop waiting for the reverted one to run; the scans with
  // the set before are judged as before (no redesign unless the disturbance changed).
  if (last_published_ && *last_published_ == s.design_id) last_published_.reset();
  expected_.erase(s.design_id);
  status(net::StatusEvent::info,
         "learned that '" + s.process + "' reverted filter set " + std::to_string(s.design_id) +
             ": it and designs with the same filters are not published again (" + s.text + ")",
         s.scan_id, s.design_id);
}

std::uint32_t DesignerNode::same_as_reverted(const net::FilterSetMsg& f) const {
  for (const auto& [id, r] : reverted_)
    if (net::same_filters(r, f)) return id;
  return 0;
}

std::uint32_t DesignerNode::next_design_id() const {
  std::uint32_t id = last_design_id_;
  do {
    id = id == std::numeric_limits<std::uint32_t>::max() ? 1 : id + 1;
  } while (sets_.count(id) != 0);
  return id;
}

void DesignerNode::on_scan(const net::CompletedScan& scan) {
  last_scan_ = scan;
  if (!have_frf_) {
    status(net::StatusEvent::info, "scan " + std::to_string(scan.scan_id) + " complete but no FRF yet", scan.scan_id);
    return;
  }
  if (!pending_requests_.empty()) {
    const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan);
    if (!e0) return;
    const std::vector<net::DesignRequestMsg> todo = std::move(pending_requests_);
    pending_requests_.clear();
    for (const auto& rq : todo) design_from(scan, *e0, request_reason(rq), &rq);
    return;
  }
  if (o_.max_designs > 0 && automatic_designs_ >= o_.max_designs) return;
  if (last_published_ && scan.design_id == *last_published_) newest_ran_ = true;
  if (scan.design_id != 0) ran_.insert(scan.design_id);
  if (last_published_ && scan.design_id != *last_published_) {
    if (!newest_ran_) return;  // the twin has not applied our newest set yet
    // The twin ran our newest set and now runs another one (not a revert: on_revert said that):
    // someone else's set replaced ours. Judged below as a set that is not ours (issue 18).
    last_published_.reset();
  }
  const int axis = o_.axes.front();
  char why[320];
  if (scan.design_id == 0) {
    Reference now;
    try {
      now = reference_of(scan.record);
    } catch (const std::invalid_argument& e) {
      status(net::StatusEvent::info, "scan " + std::to_string(scan.scan_id) + " not usable: " + e.what(), scan.scan_id);
      return;
    }
    if (!reference_) {
      std::snprintf(why, sizeof why, "first complete scan without a filter");
    } else if (std::abs(now.rms - reference_->rms) > o_.redesign_threshold * reference_->rms) {
      std::snprintf(why, sizeof why, "RMS %s changed %.4g -> %.4g count (> %.0f %%)", axis_name(axis).c_str(),
                    reference_->rms, now.rms, 100.0 * o_.redesign_threshold);
    } else if (std::abs(now.peak_hz - reference_->peak_hz) > o_.redesign_peak_shift * reference_->peak_hz &&
               reference_->peak_index < now.amp.size() &&
               now.amp[reference_->peak_index] < 0.5 * reference_->amp[reference_->peak_index]) {
      std::snprintf(why, sizeof why, "error peak %s moved %.4g -> %.4g Hz (> %.0f %%; the old one fell %.4g -> %.4g count)",
                    axis_name(axis).c_str(), reference_->peak_hz, now.peak_hz, 100.0 * o_.redesign_peak_shift,
                    reference_->amp[reference_->peak_index], now.amp[reference_->peak_index]);
    } else {
      return;
    }
    ++automatic_designs_;
    design_from(scan, scan.record, why, nullptr);
    return;
  }
  const double measured = pooled_rms(scan.record)[axis];
  const std::vector<double> amp = axis_amplitude(scan.record);
  const auto it = expected_.find(scan.design_id);
  if (it == expected_.end() && ours_.count(scan.design_id) == 0) {  // not ours: adopt or supersede it
    adopt_or_supersede(scan);
    return;
  }
  if (it == expected_.end()) {  // ours without a prediction: keep it, watch from here
    expected_[scan.design_id] = Expected{measured, amp};
    std::snprintf(why, sizeof why, "adopted the running filter set %u: expecting RMS %s %.4g count (scan %u)",
                  scan.design_id, axis_name(axis).c_str(), measured, scan.scan_id);
    status(net::StatusEvent::info, why, scan.scan_id, scan.design_id);
    return;
  }
  const Expected& ex = it->second;
  // A line: measured amplitude well above the prediction's local envelope (max over +-5 % in
  // frequency: the prediction comes from another scan, and a random spectrum fluctuates point by
  // point), among the dominant ones, and significant: a sine of that amplitude carries at least
  // 25 % of the measured RMS.
  std::size_t line = amp.size();
  double worst = 0.0, amax = 0.0;
  for (double a : amp) amax = std::max(amax, a);
  if (ex.amp.size() == amp.size())
    for (std::size_t k = 0, lo = 0, hi = 0; k < amp.size(); ++k) {
      while (detect_hz_[lo] < detect_hz_[k] / 1.05) ++lo;
      while (hi + 1 < amp.size() && detect_hz_[hi + 1] <= detect_hz_[k] * 1.05) ++hi;
      if (!(amp[k] >= 0.5 * amax) || !(amp[k] / std::sqrt(2.0) >= 0.25 * measured)) continue;
      const double envelope = *std::max_element(ex.amp.begin() + static_cast<std::ptrdiff_t>(lo),
                                                ex.amp.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
      if (!(envelope > 0.0)) continue;
      const double ratio = amp[k] / envelope;
      if (ratio > o_.redesign_line_factor && ratio > worst) {
        worst = ratio;
        line = k;
      }
    }
  if (cascade_mode()) {  // issue 20: grow (new line), shrink (a line gone) or redesign the running cascade
    const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan);
    if (!e0) return;
    std::string gone_why;
    const bool gone = !gone_filters(*e0, sets_.at(scan.design_id), amp, &ex, gone_why).empty();
    std::optional<double> line_hz;
    if (line < amp.size()) line_hz = detect_hz_[line];
    if (measured > (1.0 + o_.redesign_threshold) * ex.rms) {
      std::snprintf(why, sizeof why, "RMS %s with filter set %u is %.4g count, expected %.4g: more than %.0f %% above",
                    axis_name(axis).c_str(), scan.design_id, measured, ex.rms, 100.0 * o_.redesign_threshold);
    } else if (line_hz) {
      std::snprintf(why, sizeof why, "a new line at %.4g Hz in %s with filter set %u: amplitude %.4g count, %.1f x the "
                    "eq. 29 expected envelope", *line_hz, axis_name(axis).c_str(), scan.design_id, amp[line], worst);
    } else if (gone) {
      std::snprintf(why, sizeof why, "%s", gone_why.c_str());
    } else {
      return;
    }
    ++automatic_designs_;
    update_cascade(scan, *e0, why, line_hz);
    return;
  }
  if (measured > (1.0 + o_.redesign_threshold) * ex.rms) {
    std::snprintf(why, sizeof why, "RMS %s with filter set %u is %.4g count, expected %.4g: more than %.0f %% above",
                  axis_name(axis).c_str(), scan.design_id, measured, ex.rms, 100.0 * o_.redesign_threshold);
  } else if (line < amp.size()) {
    std::snprintf(why, sizeof why,
                  "a line at %.4g Hz in %s with filter set %u: amplitude %.4g count, %.1f x (%.1f dB) the eq. 29 "
                  "expected envelope",
                  detect_hz_[line], axis_name(axis).c_str(), scan.design_id, amp[line], worst, 20.0 * std::log10(worst));
  } else {
    return;
  }
  const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan);
  if (!e0) return;
  ++automatic_designs_;
  design_from(scan, *e0, why, nullptr);
}

void DesignerNode::design_from(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                               const net::DesignRequestMsg* request) {
  publish(scan, unfiltered, reason, request, design_set(scan, unfiltered, request));
}

DesignerNode::Candidate DesignerNode::design_set(const net::CompletedScan& scan, const ScanRecord& unfiltered,
                                                 const net::DesignRequestMsg* request, int filters) {
  Options opt = o_.design;
  if (filters > 0) opt.cascade.filters = filters;
  Candidate c;
  c.t0 = Clock::now();
  std::vector<int> axes = o_.axes;
  if (request != nullptr && request->axis >= 0) axes = {request->axis};
  net::FilterSetMsg& out = c.set;
  out.designer = o_.process_name;
  out.frf_id = frf_id_;
  out.based_on_scan = scan.scan_id;
  std::ostringstream summary;
  summary.precision(5);
  bool& ok = c.ok;
  for (int axis : axes) {
    DesignInput in;
    in.plant = plant_;
    in.controller = controller_;
    in.errors = unfiltered;
    in.axis = axis;
    if (request != nullptr && request->omega_rad_s > 0.0) in.omega_rad_s = request->omega_rad_s;
    DesignResult res;
    try {
      res = design_peak_filter(in, opt);
    } catch (const std::invalid_argument& e) {
      ok = false;
      summary << axis_name(axis) << ": input rejected: " << e.what();
      break;
    }
    if (!res.feasible()) {
      ok = false;
      summary << axis_name(axis) << ": " << to_string(res.status) << ": " << res.reason;
      break;
    }
    net::AxisFiltersMsg& a = out.axes[axis];
    if (res.cascade)
      put_sections(a, res.cascade->sections);  // issue 20: every section of the axis' cascade
    else
      a.filters.push_back(res.filter);
    a.alpha = res.alpha.value;
    if (res.rms_without && res.rms_with) {
      // eq. 29 predicts every axis for this axis' filter; with one designed axis that is the
      // prediction of the whole set.
      for (int l = 0; l < kNumAxes; ++l) {
        if (l != axis && axes.size() > 1) continue;
        out.axes[l].predicted_rms_without = (*res.rms_without)[l];
        out.axes[l].predicted_rms_with = (*res.rms_with)[l];
      }
    }
    summary << axis_name(axis) << ": omega " << res.filter.omega_rad_s << " rad/s (" << res.peak.f_hz << " Hz), rho "
            << res.filter.rho << ", eta " << res.filter.eta << ", alpha " << res.alpha.value;
    if (res.cascade) summary << ", cascade " << describe_cascade(a);
    if (res.rms_without && res.rms_with)
      summary << ", predicted RMS " << (*res.rms_without)[axis] << " -> " << (*res.rms_with)[axis] << " count";
    summary << "; ";
  }
  c.summary = summary.str();
  return c;
}

double DesignerNode::predicted_rms(const ScanRecord& unfiltered, const net::FilterSetMsg& set) {
  const int a0 = o_.axes.front();
  const auto& fl = set.axes[a0].filters;
  if (!cascade_mode() && !has_compensator(set) && fl.size() == 1)  // the paper's single filter, as before
    return pooled_rms(eq29_->predict(unfiltered, a0, fl.front()))[a0];
  return pooled_rms(eq29_->predict_cascades(unfiltered, bank_of(set)))[a0];
}

void DesignerNode::publish(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                           const net::DesignRequestMsg* request, Candidate c) {
  net::FilterSetMsg& out = c.set;
  const std::vector<int> axes =
      request != nullptr && request->axis >= 0 ? std::vector<int>{request->axis} : o_.axes;
  const bool ok = c.ok;
  DesignRecord rec;
  rec.based_on_scan = scan.scan_id;
  rec.request_id = request != nullptr ? request->request_id : 0;
  rec.reason = reason;
  rec.wall_s = std::chrono::duration<double>(Clock::now() - c.t0).count();
  rec.summary = c.summary;
  // The reference is this scan's, designed or not (an infeasible disturbance is not retried
  // until it changes again; a failed redesign under a running set accepts that set as it runs).
  try {
    reference_ = reference_of(unfiltered);
  } catch (const std::invalid_argument& e) {
    // No peak in this scan's spectrum: the previous reference stays for the next scan's decision.
    status(net::StatusEvent::info,
           "scan " + std::to_string(scan.scan_id) + " kept the previous redesign reference: " + e.what(), scan.scan_id);
  }
  if (scan.design_id != 0) expected_[scan.design_id] = Expected{pooled_rms(scan.record)[o_.axes.front()],
                                                                axis_amplitude(scan.record)};
  const std::string why = "why: " + reason +
                          (scan.design_id != 0
                               ? "; errors measured with filter set " + std::to_string(scan.design_id) + ", removed by eq. 29"
                               : "");
  if (!ok) {
    designs_.push_back(rec);
    status(net::StatusEvent::design_failed,
           "design from scan " + std::to_string(scan.scan_id) + " failed: " + rec.summary + " (" + why + ")",
           scan.scan_id);
    return;
  }
  if (const std::uint32_t was = same_as_reverted(out)) {
    designs_.push_back(rec);
    status(net::StatusEvent::design_failed,
           "design from scan " + std::to_string(scan.scan_id) + " not published: its filters equal filter set " +
               std::to_string(was) + ", which the twin reverted after probation (" + why + "): " + rec.summary,
           scan.scan_id, was);
    return;
  }
  out.design_id = last_design_id_ = next_design_id();
  filters_out_->write(out);
  sets_[out.design_id] = out;
  ours_.insert(out.design_id);
  last_published_ = out.design_id;
  newest_ran_ = false;
  if (axes.front() == o_.axes.front()) {  // what the twin should show with this set (eq. 29)
    const int a0 = axes.front();
    try {
      const auto& fl = out.axes[a0].filters;
      const ScanRecord predicted = !cascade_mode() && !has_compensator(out) && fl.size() == 1
                                       ? eq29_->predict(unfiltered, a0, fl.front())
                                       : eq29_->predict_cascades(unfiltered, bank_of(out));
      expected_[out.design_id] = Expected{pooled_rms(predicted)[a0], axis_amplitude(predicted)};
    } catch (const std::invalid_argument&) {
      // adopted from its first scan instead
    }
  }
  rec.design_id = out.design_id;
  rec.published = true;
  designs_.push_back(rec);
  char head[128];
  std::snprintf(head, sizeof head, "published filter set %u from scan %u (designed in %.2f s; ", out.design_id,
                scan.scan_id, rec.wall_s);
  status(net::StatusEvent::design_published, head + why + "): " + rec.summary, scan.scan_id, out.design_id);
}


// ---- cascades (issue 20) and sets that are not ours (issue 18) ------------------------------

std::pair<double, double> DesignerNode::local_amplitudes(double f_hz, const std::vector<double>& measured,
                                                        const Expected* expected) const {
  if (expected == nullptr || expected->amp.size() != detect_hz_.size() || measured.size() != detect_hz_.size())
    return {0.0, 0.0};
  double now = 0.0, then = 0.0;
  for (std::size_t k = 0; k < detect_hz_.size(); ++k)
    if (std::abs(detect_hz_[k] - f_hz) <= kSameLine * f_hz) {
      now = std::max(now, measured[k]);
      then = std::max(then, expected->amp[k]);
    }
  return {now, then};
}

std::vector<std::size_t> DesignerNode::gone_filters(const ScanRecord& unfiltered, const net::FilterSetMsg& running,
                                                    const std::vector<double>& measured_amp, const Expected* expected,
                                                    std::string& why) {
  // A running peak has lost its line when it no longer pays: without it, the eq. 29 RMS of the first
  // designed axis (from the unfiltered errors) rises by less than cascade_gone_fraction. (A spectral
  // test of the line itself cannot be made on these errors: inside a running filter's core the
  // removal is capped, Eq29Predictor::transform, and a suppressed line reads as a hole.)
  // Or, measured on the filtered errors themselves (no gain cap there): the amplitude at the filter's
  // frequency (max within +-kSameLine) fell below 1 / redesign_line_factor of what eq. 29 predicted
  // with the set running (its line's residual): the mirror of the new-line test. A broad filter
  // left without its line still takes some of the noise floor off and may pass the first test.
  const int a0 = o_.axes.front();
  std::vector<std::size_t> gone;
  const auto& fl = running.axes[a0].filters;
  if (fl.empty()) return gone;
  const double with_all = predicted_rms(unfiltered, running);
  std::ostringstream w;
  w.precision(4);
  for (std::size_t i = 0; i < fl.size(); ++i) {
    net::FilterSetMsg without = running;
    without.axes[a0].filters.erase(without.axes[a0].filters.begin() + static_cast<std::ptrdiff_t>(i));
    const double rms = pooled_rms(eq29_->predict_cascades(unfiltered, bank_of(without)))[a0];
    const double f_hz = fl[i].omega_rad_s / (2 * M_PI);
    const auto [now, then] = local_amplitudes(f_hz, measured_amp, expected);
    if (rms <= (1.0 + o_.cascade_gone_fraction) * with_all) {
      gone.push_back(i);
      w << (w.tellp() > 0 ? "; " : "") << "the line of the " << axis_name(a0) << " peak filter at " << f_hz
        << " Hz is gone (eq. 29 RMS without it " << rms << ", with it " << with_all << " count)";
    } else if (then > 0.0 && now * o_.redesign_line_factor < then) {
      gone.push_back(i);
      w << (w.tellp() > 0 ? "; " : "") << "the line of the " << axis_name(a0) << " peak filter at " << f_hz
        << " Hz is gone (measured amplitude there " << now << " count, eq. 29 expected " << then << " with the set)";
    }
  }
  why = w.str();
  return gone;
}

void DesignerNode::update_cascade(const net::CompletedScan& scan, const ScanRecord& unfiltered,
                                  const std::string& reason, std::optional<double> line_hz) {
  const auto t0 = Clock::now();
  const int a0 = o_.axes.front();
  const net::FilterSetMsg& running = sets_.at(scan.design_id);
  std::ostringstream what;
  what.precision(4);
  // 1. Shrink: the filters whose line is gone, if what remains still meets eqs. 20-22 (checked directly).
  net::FilterSetMsg grown = running;
  grown.designer = o_.process_name;
  grown.frf_id = frf_id_;
  grown.based_on_scan = scan.scan_id;
  std::string gone_why;
  const auto ex = expected_.find(scan.design_id);
  const std::vector<std::size_t> gone = gone_filters(unfiltered, running, axis_amplitude(scan.record),
                                                     ex == expected_.end() ? nullptr : &ex->second, gone_why);
  const DisturbanceSpectrum dist = estimate_disturbance(plant_, controller_, unfiltered);
  const double w_grid = line_hz ? 2 * M_PI * *line_hz
                                 : (running.axes[a0].filters.empty() ? 2 * M_PI * plant_.freq_hz[plant_.size() / 2]
                                                                     : running.axes[a0].filters.front().omega_rad_s);
  const DesignGrid grid = make_design_grid(plant_, controller_, dist, a0, w_grid, o_.design);
  if (!gone.empty()) {
    net::FilterSetMsg shrunk = grown;
    for (auto i = gone.rbegin(); i != gone.rend(); ++i)
      shrunk.axes[a0].filters.erase(shrunk.axes[a0].filters.begin() + static_cast<std::ptrdiff_t>(*i));
    const ConstraintCheck chk = check_cascade(grid, sections_of(shrunk.axes[a0]), 0.0);
    if (chk.holds()) {
      for (std::size_t i : gone) what << "removed the peak at " << running.axes[a0].filters[i].omega_rad_s / (2 * M_PI) << " Hz; ";
      grown = shrunk;
      // The peaks that remain may have been narrowed to make room for the one removed (grow_in_loop):
      // an earlier set of ours with peaks on the same lines, which the twin ran and did not revert,
      // gets them back as they were (checked again on this grid).
      if (const std::optional<std::uint32_t> before = earlier_set_with_peaks_of(shrunk, scan.design_id)) {
        net::FilterSetMsg back = shrunk;
        back.axes[a0] = sets_.at(*before).axes[a0];
        if (!net::same_filters(back, shrunk, 1e-12) && check_cascade(grid, sections_of(back.axes[a0]), 0.0).holds()) {
          grown = back;
          what << "the remaining peaks as in filter set " << *before << " before the growth; ";
        }
      }
    } else {
      what << "kept the filters whose line is gone: without them " << chk.violation_summary() << "; ";
    }
  }
  // 2. Grow: a new line gets a peak designed with the running sections in the loop, jointly with
  // them from where they run (designer/core/cascade.h grow_cascade: on a loop that sits on the
  // circle, a filter added with the others fixed finds no room), checked directly on eqs. 19-22.
  const int peaks_kept = static_cast<int>(grown.axes[a0].filters.size());
  std::optional<InLoopGrowth> grown_loop;  // the added peak was designed on the running loop (expected below)
  bool near_running = false;
  if (line_hz)
    for (const auto& p : grown.axes[a0].filters)
      if (std::abs(p.omega_rad_s / (2 * M_PI) - *line_hz) <= kSameLine * *line_hz) near_running = true;
  if (line_hz && !near_running) {
    const CascadeSummary g2 = grow_cascade(grid, sections_of(grown.axes[a0]), o_.design, *line_hz);
    if (g2.sections.size() > sections_of(grown.axes[a0]).size()) {
      const auto before = grown.axes[a0].filters;
      put_sections(grown.axes[a0], g2.sections);
      what << "added a peak at " << g2.sections.back().omega_rad_s / (2 * M_PI)
           << " Hz, designed with the running filters in the loop (alpha " << g2.alpha_single << " -> " << g2.alpha
           << "); ";
    } else if (auto in_loop = grow_in_loop(scan, running, grown, grid, *line_hz)) {
      put_sections(grown.axes[a0], in_loop->sections);
      grown_loop = std::move(in_loop);
      what << grown_loop->note << " (the peak added by block CCP with the running ones fixed: ";
      for (const auto& n : g2.notes) what << n << "; ";
      what << "); ";
    } else {
      what << "no peak added at " << *line_hz << " Hz with the running filters in the loop (";
      for (const auto& n : g2.notes) what << n << "; ";
      what << last_in_loop_failure_ << "); ";
    }
  }
  const double rms_running = predicted_rms(unfiltered, running);
  const double rms_grown = predicted_rms(unfiltered, grown);
  grown.axes[a0].alpha = alpha_limit_of(grid, cascade_loop(grid, sections_of(grown.axes[a0])));
  {
    const Vec6 without = pooled_rms(unfiltered), with = pooled_rms(eq29_->predict_cascades(unfiltered, bank_of(grown)));
    for (int l = 0; l < kNumAxes; ++l) {
      grown.axes[l].predicted_rms_without = without[l];
      grown.axes[l].predicted_rms_with = with[l];
    }
  }
  // 3. The whole cascade designed again from the unfiltered errors: it wins only by the margin.
  // With a new line, the whole redesign has room for one peak more than what runs (at most
  // kMaxCascadeFilters; the design.yaml `filters` is the initial design's K): the running lines plus
  // the new one, all designed jointly, when the peak added with the others fixed found no room.
  const int k_config = o_.design.cascade.filters;  // 0: auto (up to kMaxCascadeFilters)
  const int k_full = k_config == 0 ? 0
                                   : std::min(kMaxCascadeFilters,
                                              std::max(k_config, peaks_kept + (line_hz && !near_running ? 1 : 0)));
  Candidate full = design_set(scan, unfiltered, nullptr, k_full);
  const double rms_full = full.ok ? predicted_rms(unfiltered, full.set) : INFINITY;
  what << "eq. 29 RMS " << axis_name(a0) << ": running " << rms_running << ", grown/shrunk " << rms_grown
       << ", designed again " << (full.ok ? std::to_string(rms_full) : "(failed: " + full.summary + ")") << " count";
  // A whole redesign may not move a filter off a line that is still there: e_0 undervalues the lines
  // the running filters suppress (the gain cap of the removal), so its "better" would trade them away.
  std::string moved;
  if (full.ok)
    for (const auto& p : grown.axes[a0].filters) {
      bool kept = false;
      for (const auto& q : full.set.axes[a0].filters)
        kept = kept || std::abs(q.omega_rad_s - p.omega_rad_s) <= kSameLine * p.omega_rad_s;
      if (!kept) {
        std::ostringstream m;
        m.precision(4);
        m << (moved.empty() ? "" : ", ") << p.omega_rad_s / (2 * M_PI) << " Hz";
        moved += m.str();
      }
    }
  if (!moved.empty()) what << "; the whole redesign (" << describe_cascade(full.set.axes[a0])
                           << ") is not taken: it has no peak at the running " << moved << " (lines still there)";
  const std::string why = reason + "; " + what.str();
  if (full.ok && moved.empty() && rms_full < (1.0 - o_.cascade_redesign_margin) * rms_grown) {
    full.summary = "whole cascade designed again (" + std::to_string(static_cast<int>(100 * o_.cascade_redesign_margin)) +
                   " % better than the grown one): " + full.summary;
    full.t0 = t0;
    publish(scan, unfiltered, why, nullptr, std::move(full));
    return;
  }
  if (net::same_filters(grown, running, 1e-12)) {
    expected_[scan.design_id] = Expected{pooled_rms(scan.record)[a0], axis_amplitude(scan.record)};
    status(net::StatusEvent::info, "kept filter set " + std::to_string(scan.design_id) + " (" + why + ")", scan.scan_id,
           scan.design_id);
    return;
  }
  Candidate c;
  c.t0 = t0;
  c.set = grown;
  c.summary = axis_name(a0) + ": cascade " + describe_cascade(grown.axes[a0]) + " (from set " +
              std::to_string(scan.design_id) + ": " + describe_cascade(running.axes[a0]) + ")";
  const net::FilterSetMsg published = c.set;
  publish(scan, unfiltered, why, nullptr, std::move(c));
  if (grown_loop && last_published_ && same_filters(sets_.at(*last_published_), published, 0.0)) {
    // What the twin should show: eq. 29 on the running loop from the measured errors (the prediction
    // from e_0 undervalues the lines the running filters suppress, and would read them as new lines).
    const ControllerFrf in_loop = loop_controller(grown_loop->base);
    Eq29Predictor p(plant_, in_loop);
    const ScanRecord predicted = p.predict(grown_loop->errors, a0, published.axes[a0].filters.back());
    expected_[*last_published_] = Expected{pooled_rms(predicted)[a0], axis_amplitude(predicted)};
  }
}

std::optional<DesignerNode::InLoopGrowth> DesignerNode::grow_in_loop(const net::CompletedScan& scan,
                                                                     const net::FilterSetMsg& running,
                                                                     const net::FilterSetMsg& kept, const DesignGrid& grid,
                                                                     double line_hz) {
  // A running cascade that maximized alpha sits on its binding constraint (e.g. the circle near the
  // crossover): with it as it runs, any added peak violates it. So the running peaks of the axis are
  // narrowed by a factor s (rho and eta times s: the same frequency and the same depth rho / eta on
  // the line, less phase lag away from it; eq. 22 still holds), the largest s of the list that makes
  // room, and the new peak is designed on that loop (C F_kept(s)) from the measured errors mapped to
  // it by eq. 29 (a small map: the same filters, narrower). Every candidate is checked directly on
  // eqs. 20-22 of the whole cascade.
  const int a0 = o_.axes.front();
  last_in_loop_failure_.clear();
  for (double s : {0.7, 0.5, 0.35, 0.25}) {  // s = 1 (as they run) is grow_cascade's attempt
    InLoopGrowth g;
    g.base = kept;
    for (auto& p : g.base.axes[a0].filters) {
      p.rho *= s;
      p.eta *= s;
    }
    std::ostringstream why;
    why.precision(4);
    if (!check_cascade(grid, sections_of(g.base.axes[a0]), 0.0).holds()) continue;
    try {
      g.errors = eq29_->transform_cascades(scan.record, bank_of(running), bank_of(g.base), kRemovalMaxGain);
    } catch (const std::invalid_argument& e) {
      last_in_loop_failure_ = std::string("the running loop's errors: ") + e.what();
      return std::nullopt;
    }
    DesignInput in;
    in.plant = plant_;
    in.controller = loop_controller(g.base);
    in.errors = g.errors;  // the design condition of that loop
    in.axis = a0;
    in.omega_rad_s = 2 * M_PI * line_hz;
    Options opt = o_.design;  // one peak (the paper's design) on the running loop
    opt.cascade = CascadeOptions{};
    DesignResult r;
    try {
      r = design_peak_filter(in, opt);
    } catch (const std::invalid_argument& e) {
      last_in_loop_failure_ = std::string("a peak on the running loop: input rejected: ") + e.what();
      return std::nullopt;
    }
    if (!r.feasible()) {
      why << "a peak at " << line_hz << " Hz on the running loop (its peaks narrowed to " << s
          << "): " << to_string(r.status);
      last_in_loop_failure_ = why.str();
      continue;
    }
    g.sections = sections_of(g.base.axes[a0]);
    g.sections.insert(g.sections.begin() + static_cast<std::ptrdiff_t>(g.base.axes[a0].filters.size()),
                      FilterSection::peak(r.filter, r.filter.omega_rad_s));
    const ConstraintCheck chk = check_cascade(grid, g.sections, 0.0);
    if (!chk.holds()) {
      why << "a peak at " << r.filter.omega_rad_s / (2 * M_PI) << " Hz on the running loop (narrowed to " << s
          << ") fails the whole cascade's check: " << chk.violation_summary();
      last_in_loop_failure_ = why.str();
      continue;
    }
    why << "added a peak at " << r.filter.omega_rad_s / (2 * M_PI) << " Hz (rho " << r.filter.rho << ", eta "
        << r.filter.eta << "), designed on the loop with the running filters in it from the measured errors";
    why << ", the running peaks narrowed to " << s << " x (rho, eta): same frequencies and depths";
    g.note = why.str();
    return g;
  }
  return std::nullopt;
}

std::optional<std::uint32_t> DesignerNode::earlier_set_with_peaks_of(const net::FilterSetMsg& set,
                                                                      std::uint32_t running_id) const {
  const int a0 = o_.axes.front();
  const auto& want = set.axes[a0].filters;
  std::optional<std::uint32_t> best;
  for (const std::uint32_t id : ours_) {
    if (id == running_id || reverted_.count(id) != 0 || ran_.count(id) == 0) continue;
    const auto& a = sets_.at(id).axes[a0];
    if (a.filters.size() != want.size() || a.compensator.has_value() != set.axes[a0].compensator.has_value()) continue;
    bool same = true;
    for (std::size_t i = 0; i < want.size() && same; ++i)
      same = std::abs(a.filters[i].omega_rad_s - want[i].omega_rad_s) <= kSameLine * want[i].omega_rad_s;
    if (same && (!best || id > *best)) best = id;
  }
  return best;
}

ControllerFrf DesignerNode::loop_controller(const net::FilterSetMsg& running) const {
  ControllerFrf c = controller_;
  for (std::size_t k = 0; k < c.size(); ++k)
    for (int l = 0; l < kNumAxes; ++l)
      c.C[k](l) *= cascade_frf(sections_of(running.axes[l]), 2 * M_PI * c.freq_hz[k]);
  return c;
}

void DesignerNode::adopt_or_supersede(const net::CompletedScan& scan) {
  const int a0 = o_.axes.front();
  const double measured = pooled_rms(scan.record)[a0];
  const auto found = sets_.find(scan.design_id);
  if (found == sets_.end()) {  // its filters are unknown here: nothing to compare with, kept as it runs
    expected_[scan.design_id] = Expected{measured, axis_amplitude(scan.record)};
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "adopted the running filter set %u (not received here: its filters unknown): expecting RMS %s %.4g "
                  "count (scan %u)",
                  scan.design_id, axis_name(a0).c_str(), measured, scan.scan_id);
    status(net::StatusEvent::info, buf, scan.scan_id, scan.design_id);
    return;
  }
  const net::FilterSetMsg& running = found->second;
  const std::string who = "the running filter set " + std::to_string(scan.design_id) + " from '" + running.designer +
                          "' (not ours; " + describe_cascade(running.axes[a0]) + " on " + axis_name(a0) + ")";
  std::string verdict;
  if (const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan)) {
    Candidate c = design_set(scan, *e0, nullptr);
    if (c.ok) {
      const double ours = predicted_rms(*e0, c.set);
      char buf[200];
      std::snprintf(buf, sizeof buf, "measured RMS %s %.4g count with it, our design predicts %.4g (eq. 29)",
                    axis_name(a0).c_str(), measured, ours);
      if (ours < (1.0 - o_.redesign_threshold) * measured) {
        ++automatic_designs_;
        publish(scan, *e0,
                "superseded " + who + ": " + buf + ", more than " +
                    std::to_string(static_cast<int>(100 * o_.redesign_threshold)) + " % lower",
                nullptr, std::move(c));
        return;
      }
      verdict = std::string(": ") + buf + ", not " + std::to_string(static_cast<int>(100 * o_.redesign_threshold)) +
                " % lower";
    } else {
      verdict = ": our design from this scan failed (" + c.summary + ")";
    }
  } else {
    verdict = ": its filters cannot be removed from the errors";
  }
  expected_[scan.design_id] = Expected{measured, axis_amplitude(scan.record)};
  char buf[160];
  std::snprintf(buf, sizeof buf, "; expecting RMS %s %.4g count (scan %u)", axis_name(a0).c_str(), measured, scan.scan_id);
  status(net::StatusEvent::info, "adopted " + who + verdict + buf, scan.scan_id, scan.design_id);
}

void DesignerNode::on_twin_status(const net::StatusMsg& s) {
  // The twin rejected our newest set: it will never run; stop waiting for it.
  if (s.event == net::StatusEvent::filter_rejected && last_published_ && s.design_id == *last_published_) {
    last_published_.reset();
    expected_.erase(s.design_id);
    status(net::StatusEvent::info,
           "'" + s.process + "' rejected our filter set " + std::to_string(s.design_id) + ": judging the set it runs (" +
               s.text + ")",
           s.scan_id, s.design_id);
  }
}
}  // namespace scantwin::designer
