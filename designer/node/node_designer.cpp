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
// The design's "alpha per added section" (designer/core/cascade.h CascadeStage) as the wire carries it.
std::vector<net::CascadeStageMsg> stages_on_wire(const std::vector<CascadeStage>& stages) {
  std::vector<net::CascadeStageMsg> out;
  for (const CascadeStage& st : stages)
    out.push_back({st.what.substr(0, net::kMaxStageText), static_cast<std::uint32_t>(std::max(0, st.sections)), st.alpha});
  return out;
}
// A stage the running designer adds to an axis' history (a peak added on the twin, one removed): the
// axis' sections after it and its alpha. At most net::kMaxCascadeStages: the oldest after the first
// (the design's start) make room.
void add_stage(net::AxisFiltersMsg& a, const std::string& what, double alpha) {
  auto& st = a.alpha_stages;
  while (st.size() >= net::kMaxCascadeStages) st.erase(st.begin() + (st.size() > 1 ? 1 : 0));
  st.push_back({what.substr(0, net::kMaxStageText),
                static_cast<std::uint32_t>(a.filters.size() + (a.compensator ? 1 : 0)), alpha});
}
// Whether two axes carry the same cascade (same_filters on that axis alone).
bool same_axis(const net::AxisFiltersMsg& a, const net::AxisFiltersMsg& b, double rel_tol) {
  net::FilterSetMsg x, y;
  x.axes[0] = a;
  y.axes[0] = b;
  return net::same_filters(x, y, rel_tol);
}
// "x 6.51, y 7.38" of a per-axis figure on the designed axes.
std::string per_axis(const std::vector<int>& axes, const Vec6& v) {
  std::ostringstream s;
  s.precision(4);
  for (std::size_t i = 0; i < axes.size(); ++i) s << (i ? ", " : "") << axis_name(axes[i]) << " " << v[axes[i]];
  return s.str();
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
  Reference r;
  const Vec6 rms = pooled_rms(record);
  const std::vector<Vec6> amp = average_amplitude(region_spectra_at(record, plant_.freq_hz));
  for (int axis : o_.axes) {
    AxisReference& a = r[static_cast<std::size_t>(axis)];
    a.rms = rms[axis];
    const PeakEstimate p = find_peak(plant_.freq_hz, amp, axis, o_.design.peak_band_hz);
    a.peak_hz = p.f_hz;
    a.peak_index = p.index;
    for (const auto& v : amp) a.amp.push_back(v(axis));
  }
  return r;
}

Vec6 DesignerNode::pooled_rms_of(const ScanRecord& record) { return pooled_rms(record); }

DesignerNode::Amplitudes DesignerNode::amplitudes(const ScanRecord& record) const {
  Amplitudes out;
  if (detect_hz_.empty()) return out;
  const std::vector<Vec6> amp = average_amplitude(region_spectra_at(record, detect_hz_));
  for (int axis : o_.axes) {
    auto& o = out[static_cast<std::size_t>(axis)];
    o.reserve(amp.size());
    for (const auto& a : amp) o.push_back(a(axis));
  }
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
  char buf[320];
  if (scan.design_id == 0) {
    Reference now;
    try {
      now = reference_of(scan.record);
    } catch (const std::invalid_argument& e) {
      status(net::StatusEvent::info, "scan " + std::to_string(scan.scan_id) + " not usable: " + e.what(), scan.scan_id);
      return;
    }
    std::string why;
    if (!reference_) why = "first complete scan without a filter";
    for (std::size_t i = 0; i < o_.axes.size() && why.empty(); ++i) {  // every designed axis is watched
      const int axis = o_.axes[i];
      const AxisReference &was = (*reference_)[static_cast<std::size_t>(axis)], &is = now[static_cast<std::size_t>(axis)];
      if (std::abs(is.rms - was.rms) > o_.redesign_threshold * was.rms) {
        std::snprintf(buf, sizeof buf, "RMS %s changed %.4g -> %.4g count (> %.0f %%)", axis_name(axis).c_str(), was.rms,
                      is.rms, 100.0 * o_.redesign_threshold);
        why = buf;
      } else if (std::abs(is.peak_hz - was.peak_hz) > o_.redesign_peak_shift * was.peak_hz &&
                 was.peak_index < is.amp.size() && was.peak_index < was.amp.size() &&
                 is.amp[was.peak_index] < 0.5 * was.amp[was.peak_index]) {
        std::snprintf(buf, sizeof buf, "error peak %s moved %.4g -> %.4g Hz (> %.0f %%; the old one fell %.4g -> %.4g count)",
                      axis_name(axis).c_str(), was.peak_hz, is.peak_hz, 100.0 * o_.redesign_peak_shift,
                      was.amp[was.peak_index], is.amp[was.peak_index]);
        why = buf;
      }
    }
    if (why.empty()) return;
    ++automatic_designs_;
    design_from(scan, scan.record, why, nullptr);
    return;
  }
  const Vec6 measured = pooled_rms(scan.record);
  const Amplitudes amp = amplitudes(scan.record);
  const auto it = expected_.find(scan.design_id);
  if (it == expected_.end() && ours_.count(scan.design_id) == 0) {  // not ours: adopt or supersede it
    adopt_or_supersede(scan);
    return;
  }
  if (it == expected_.end()) {  // ours without a prediction: keep it, watch from here
    expected_[scan.design_id] = Expected{measured, amp};
    std::snprintf(buf, sizeof buf, "adopted the running filter set %u: expecting RMS %s count (scan %u)", scan.design_id,
                  per_axis(o_.axes, measured).c_str(), scan.scan_id);
    status(net::StatusEvent::info, buf, scan.scan_id, scan.design_id);
    return;
  }
  const Expected& ex = it->second;
  // Every designed axis is judged: its measured RMS against the set's eq. 29 expectation, and a new
  // line on it (new_line).
  std::string above;
  for (int axis : o_.axes)
    if (above.empty() && measured[axis] > (1.0 + o_.redesign_threshold) * ex.rms[axis]) {
      std::snprintf(buf, sizeof buf, "RMS %s with filter set %u is %.4g count, expected %.4g: more than %.0f %% above",
                    axis_name(axis).c_str(), scan.design_id, measured[axis], ex.rms[axis], 100.0 * o_.redesign_threshold);
      above = buf;
    }
  std::map<int, Line> lines;
  for (int axis : o_.axes)
    if (auto l = new_line(amp[static_cast<std::size_t>(axis)], measured[axis], ex.amp[static_cast<std::size_t>(axis)]))
      lines[axis] = *l;
  if (cascade_mode()) {  // issue 20: grow (new line), shrink (a line gone) or redesign the running cascades
    const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan);
    if (!e0) return;
    std::string gone_why;
    for (int axis : o_.axes) {
      std::string w;
      if (!gone_filters(*e0, sets_.at(scan.design_id), axis, amp[static_cast<std::size_t>(axis)],
                        &ex.amp[static_cast<std::size_t>(axis)], w)
               .empty())
        gone_why += (gone_why.empty() ? "" : "; ") + w;
    }
    std::map<int, double> line_hz;
    std::string line_why;
    for (const auto& [axis, l] : lines) {
      line_hz[axis] = l.hz;
      std::snprintf(buf, sizeof buf, "a new line at %.4g Hz in %s with filter set %u: amplitude %.4g count, %.1f x the "
                    "eq. 29 expected envelope", l.hz, axis_name(axis).c_str(), scan.design_id, l.amp, l.ratio);
      line_why += (line_why.empty() ? "" : "; ") + std::string(buf);
    }
    const std::string why = !above.empty() ? above : !line_why.empty() ? line_why : gone_why;
    if (why.empty()) return;
    ++automatic_designs_;
    update_cascade(scan, *e0, why, line_hz);
    return;
  }
  std::string why = above;
  if (why.empty() && !lines.empty()) {
    const auto& [axis, l] = *lines.begin();
    std::snprintf(buf, sizeof buf,
                  "a line at %.4g Hz in %s with filter set %u: amplitude %.4g count, %.1f x (%.1f dB) the eq. 29 "
                  "expected envelope",
                  l.hz, axis_name(axis).c_str(), scan.design_id, l.amp, l.ratio, 20.0 * std::log10(l.ratio));
    why = buf;
  }
  if (why.empty()) return;
  const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan);
  if (!e0) return;
  ++automatic_designs_;
  design_from(scan, *e0, why, nullptr);
}

std::optional<DesignerNode::Line> DesignerNode::new_line(const std::vector<double>& amp, double measured,
                                                         const std::vector<double>& expected) const {
  // A line: measured amplitude well above the prediction's local envelope (max over +-5 % in
  // frequency: the prediction comes from another scan, and a random spectrum fluctuates point by
  // point), among the dominant ones, and significant: a sine of that amplitude carries at least
  // 25 % of the measured RMS.
  if (expected.size() != amp.size() || amp.size() != detect_hz_.size()) return std::nullopt;
  std::size_t line = amp.size();
  double worst = 0.0, amax = 0.0;
  for (double a : amp) amax = std::max(amax, a);
  for (std::size_t k = 0, lo = 0, hi = 0; k < amp.size(); ++k) {
    while (detect_hz_[lo] < detect_hz_[k] / 1.05) ++lo;
    while (hi + 1 < amp.size() && detect_hz_[hi + 1] <= detect_hz_[k] * 1.05) ++hi;
    if (!(amp[k] >= 0.5 * amax) || !(amp[k] / std::sqrt(2.0) >= 0.25 * measured)) continue;
    const double envelope = *std::max_element(expected.begin() + static_cast<std::ptrdiff_t>(lo),
                                              expected.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
    if (!(envelope > 0.0)) continue;
    const double ratio = amp[k] / envelope;
    if (ratio > o_.redesign_line_factor && ratio > worst) {
      worst = ratio;
      line = k;
    }
  }
  if (line == amp.size()) return std::nullopt;
  return Line{line, detect_hz_[line], amp[line], worst};
}

void DesignerNode::design_from(const net::CompletedScan& scan, const ScanRecord& unfiltered, const std::string& reason,
                               const net::DesignRequestMsg* request) {
  publish(scan, unfiltered, reason, request, design_set(scan, unfiltered, request));
}

DesignerNode::Candidate DesignerNode::design_set(const net::CompletedScan& scan, const ScanRecord& unfiltered,
                                                 const net::DesignRequestMsg* request,
                                                 const std::array<int, kNumAxes>& filters) {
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
    Options opt = o_.design;
    if (filters[static_cast<std::size_t>(axis)] > 0) opt.cascade.filters = filters[static_cast<std::size_t>(axis)];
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
    if (res.cascade) {
      put_sections(a, res.cascade->sections);  // issue 20: every section of the axis' cascade
      a.alpha_stages = stages_on_wire(res.cascade->stages);
    } else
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

ScanRecord DesignerNode::predicted_errors(const ScanRecord& unfiltered, const net::FilterSetMsg& set) {
  int filtered = -1, axes_with_filters = 0;
  for (int l = 0; l < kNumAxes; ++l)
    if (!set.axes[l].filters.empty()) {
      filtered = l;
      ++axes_with_filters;
    }
  if (!cascade_mode() && !has_compensator(set) && axes_with_filters == 1 && set.axes[filtered].filters.size() == 1)
    return eq29_->predict(unfiltered, filtered, set.axes[filtered].filters.front());  // the paper's single filter
  return eq29_->predict_cascades(unfiltered, bank_of(set));
}

Vec6 DesignerNode::predicted_rms(const ScanRecord& unfiltered, const net::FilterSetMsg& set) {
  return pooled_rms(predicted_errors(unfiltered, set));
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
  if (scan.design_id != 0) expected_[scan.design_id] = expected_of(scan.record);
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
  if (std::find(o_.axes.begin(), o_.axes.end(), axes.front()) != o_.axes.end()) {
    // What the twin should show with this set on every designed axis (eq. 29).
    try {
      expected_[out.design_id] = expected_of(predicted_errors(unfiltered, out));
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
                                                        const std::vector<double>* expected) const {
  if (expected == nullptr || expected->size() != detect_hz_.size() || measured.size() != detect_hz_.size())
    return {0.0, 0.0};
  double now = 0.0, then = 0.0;
  for (std::size_t k = 0; k < detect_hz_.size(); ++k)
    if (std::abs(detect_hz_[k] - f_hz) <= kSameLine * f_hz) {
      now = std::max(now, measured[k]);
      then = std::max(then, (*expected)[k]);
    }
  return {now, then};
}

std::vector<std::size_t> DesignerNode::gone_filters(const ScanRecord& unfiltered, const net::FilterSetMsg& running,
                                                    int axis, const std::vector<double>& measured_amp,
                                                    const std::vector<double>* expected_amp, std::string& why) {
  // A running peak has lost its line when it no longer pays: without it, the eq. 29 RMS of its axis
  // (from the unfiltered errors) rises by less than cascade_gone_fraction. (A spectral test of the
  // line itself cannot be made on these errors: inside a running filter's core the removal is
  // capped, Eq29Predictor::transform, and a suppressed line reads as a hole.)
  // Or, measured on the filtered errors themselves (no gain cap there): the amplitude at the filter's
  // frequency (max within +-kSameLine) fell below 1 / redesign_line_factor of what eq. 29 predicted
  // with the set running (its line's residual): the mirror of the new-line test. A broad filter
  // left without its line still takes some of the noise floor off and may pass the first test.
  std::vector<std::size_t> gone;
  const auto& fl = running.axes[axis].filters;
  if (fl.empty()) return gone;
  const double with_all = predicted_rms(unfiltered, running)[axis];
  std::ostringstream w;
  w.precision(4);
  for (std::size_t i = 0; i < fl.size(); ++i) {
    net::FilterSetMsg without = running;
    without.axes[axis].filters.erase(without.axes[axis].filters.begin() + static_cast<std::ptrdiff_t>(i));
    const double rms = pooled_rms(eq29_->predict_cascades(unfiltered, bank_of(without)))[axis];
    const double f_hz = fl[i].omega_rad_s / (2 * M_PI);
    const auto [now, then] = local_amplitudes(f_hz, measured_amp, expected_amp);
    if (rms <= (1.0 + o_.cascade_gone_fraction) * with_all) {
      gone.push_back(i);
      w << (w.tellp() > 0 ? "; " : "") << "the line of the " << axis_name(axis) << " peak filter at " << f_hz
        << " Hz is gone (eq. 29 RMS without it " << rms << ", with it " << with_all << " count)";
    } else if (then > 0.0 && now * o_.redesign_line_factor < then) {
      gone.push_back(i);
      w << (w.tellp() > 0 ? "; " : "") << "the line of the " << axis_name(axis) << " peak filter at " << f_hz
        << " Hz is gone (measured amplitude there " << now << " count, eq. 29 expected " << then << " with the set)";
    }
  }
  why = w.str();
  return gone;
}

void DesignerNode::update_cascade(const net::CompletedScan& scan, const ScanRecord& unfiltered,
                                  const std::string& reason, const std::map<int, double>& lines) {
  const auto t0 = Clock::now();
  const net::FilterSetMsg& running = sets_.at(scan.design_id);
  std::ostringstream what;
  what.precision(4);
  net::FilterSetMsg grown = running;
  grown.designer = o_.process_name;
  grown.frf_id = frf_id_;
  grown.based_on_scan = scan.scan_id;
  const auto ex = expected_.find(scan.design_id);
  const Amplitudes measured_amp = amplitudes(scan.record);
  const DisturbanceSpectrum dist = estimate_disturbance(plant_, controller_, unfiltered);
  std::map<int, InLoopGrowth> grown_loops;  // axes whose added peak was designed on the running loop (expected below)
  std::array<int, kNumAxes> k_full{};       // per axis: peaks of the whole redesign (0: design.yaml's)
  const int k_config = o_.design.cascade.filters;  // 0: auto (up to kMaxCascadeFilters)
  // Every designed axis on its own (its grid, its lines), one after the other on the same set: an
  // axis grown on the running loop sees the axes before it as they will run.
  for (const int a : o_.axes) {
    const auto la = lines.find(a);
    std::optional<double> line_hz;
    if (la != lines.end()) line_hz = la->second;
    std::string gone_why;
    const std::vector<std::size_t> gone =
        gone_filters(unfiltered, running, a, measured_amp[static_cast<std::size_t>(a)],
                     ex == expected_.end() ? nullptr : &ex->second.amp[static_cast<std::size_t>(a)], gone_why);
    const double w_grid = line_hz ? 2 * M_PI * *line_hz
                                  : (running.axes[a].filters.empty() ? 2 * M_PI * plant_.freq_hz[plant_.size() / 2]
                                                                     : running.axes[a].filters.front().omega_rad_s);
    const DesignGrid grid = make_design_grid(plant_, controller_, dist, a, w_grid, o_.design);
    // 1. Shrink: the filters whose line is gone, if what remains still meets eqs. 20-22 (checked directly).
    if (!gone.empty()) {
      net::FilterSetMsg shrunk = grown;
      for (auto i = gone.rbegin(); i != gone.rend(); ++i)
        shrunk.axes[a].filters.erase(shrunk.axes[a].filters.begin() + static_cast<std::ptrdiff_t>(*i));
      const ConstraintCheck chk = check_cascade(grid, sections_of(shrunk.axes[a]), 0.0);
      if (chk.holds()) {
        const double alpha_shrunk = alpha_limit_of(grid, cascade_loop(grid, sections_of(shrunk.axes[a])));
        for (std::size_t i : gone) {
          std::ostringstream f;
          f.precision(4);
          f << running.axes[a].filters[i].omega_rad_s / (2 * M_PI);
          what << "removed the peak at " << f.str() << " Hz on " << axis_name(a) << "; ";
          add_stage(shrunk.axes[a], "peak at " + f.str() + " Hz removed (its line is gone; scan " +
                                        std::to_string(scan.scan_id) + ")", alpha_shrunk);
        }
        grown = shrunk;
        // The peaks that remain may have been narrowed to make room for the one removed (grow_in_loop):
        // an earlier set of ours with peaks on the same lines, which the twin ran and did not revert,
        // gets them back as they were (checked again on this grid).
        if (const std::optional<std::uint32_t> before = earlier_set_with_peaks_of(shrunk, scan.design_id, a)) {
          net::FilterSetMsg back = shrunk;
          back.axes[a] = sets_.at(*before).axes[a];
          if (!same_axis(back.axes[a], shrunk.axes[a], 1e-12) && check_cascade(grid, sections_of(back.axes[a]), 0.0).holds()) {
            grown = back;
            what << "the remaining peaks as in filter set " << *before << " before the growth (" << axis_name(a) << "); ";
          }
        }
      } else {
        what << "kept the " << axis_name(a) << " filters whose line is gone: without them " << chk.violation_summary()
             << "; ";
      }
    }
    // 2. Grow: a new line gets a peak designed with the running sections in the loop, jointly with
    // them from where they run (designer/core/cascade.h grow_cascade: on a loop that sits on the
    // circle, a filter added with the others fixed finds no room), checked directly on eqs. 19-22.
    const int peaks_kept = static_cast<int>(grown.axes[a].filters.size());
    bool near_running = false;
    if (line_hz)
      for (const auto& p : grown.axes[a].filters)
        if (std::abs(p.omega_rad_s / (2 * M_PI) - *line_hz) <= kSameLine * *line_hz) near_running = true;
    std::string added;  // the stage of a peak added (for alpha_stages)
    if (line_hz && !near_running) {
      const CascadeSummary g2 = grow_cascade(grid, sections_of(grown.axes[a]), o_.design, *line_hz);
      std::ostringstream f;
      f.precision(4);
      if (g2.sections.size() > sections_of(grown.axes[a]).size()) {
        put_sections(grown.axes[a], g2.sections);
        f << "peak at " << g2.sections.back().omega_rad_s / (2 * M_PI) << " Hz added for a new line (scan " << scan.scan_id
          << "), the running filters in the loop";
        added = f.str();
        what << "added a peak at " << g2.sections.back().omega_rad_s / (2 * M_PI) << " Hz on " << axis_name(a)
             << ", designed with the running filters in the loop (alpha " << g2.alpha_single << " -> " << g2.alpha
             << "); ";
      } else if (auto in_loop = grow_in_loop(scan, running, grown, grid, a, *line_hz)) {
        put_sections(grown.axes[a], in_loop->sections);
        f << "peak at " << grown.axes[a].filters.back().omega_rad_s / (2 * M_PI) << " Hz added for a new line (scan "
          << scan.scan_id << ") on the running loop, the running peaks narrowed";
        added = f.str();
        what << in_loop->note << " (the peak added by block CCP with the running ones fixed: ";
        for (const auto& n : g2.notes) what << n << "; ";
        what << "); ";
        grown_loops.emplace(a, std::move(*in_loop));
      } else {
        what << "no peak added at " << *line_hz << " Hz on " << axis_name(a) << " with the running filters in the loop (";
        for (const auto& n : g2.notes) what << n << "; ";
        what << last_in_loop_failure_ << "); ";
      }
    }
    grown.axes[a].alpha = alpha_limit_of(grid, cascade_loop(grid, sections_of(grown.axes[a])));
    if (!added.empty()) add_stage(grown.axes[a], added, grown.axes[a].alpha);
    // 3 (below). With a new line, the whole redesign has room for one peak more than what runs on the
    // axis (at most kMaxCascadeFilters; the design.yaml `filters` is the initial design's K): the running
    // lines plus the new one, all designed jointly, when the peak added with the others fixed found no room.
    k_full[static_cast<std::size_t>(a)] =
        k_config == 0 ? 0
                      : std::min(kMaxCascadeFilters, std::max(k_config, peaks_kept + (line_hz && !near_running ? 1 : 0)));
  }
  const Vec6 without = pooled_rms(unfiltered);
  const Vec6 rms_running = predicted_rms(unfiltered, running);
  Vec6 rms_grown = predicted_rms(unfiltered, grown);
  // 3. The whole cascade designed again from the unfiltered errors: it wins an axis only by the margin.
  Candidate full = design_set(scan, unfiltered, nullptr, k_full);
  const Vec6 rms_full = full.ok ? predicted_rms(unfiltered, full.set) : Vec6::Constant(INFINITY);
  std::vector<int> take;  // axes whose whole redesign replaces the grown/shrunk cascade
  for (const int a : o_.axes) {
    what << (a == o_.axes.front() ? "" : "; ") << "eq. 29 RMS " << axis_name(a) << ": running " << rms_running[a]
         << ", grown/shrunk " << rms_grown[a] << ", designed again "
         << (full.ok ? std::to_string(rms_full[a]) : "(failed: " + full.summary + ")") << " count";
    if (!full.ok) continue;
    // A whole redesign may not move a filter off a line that is still there: e_0 undervalues the lines
    // the running filters suppress (the gain cap of the removal), so its "better" would trade them away.
    std::string moved;
    for (const auto& p : grown.axes[a].filters) {
      bool kept = false;
      for (const auto& q : full.set.axes[a].filters)
        kept = kept || std::abs(q.omega_rad_s - p.omega_rad_s) <= kSameLine * p.omega_rad_s;
      if (!kept) {
        std::ostringstream m;
        m.precision(4);
        m << (moved.empty() ? "" : ", ") << p.omega_rad_s / (2 * M_PI) << " Hz";
        moved += m.str();
      }
    }
    if (!moved.empty())
      what << "; the whole redesign (" << describe_cascade(full.set.axes[a]) << ") is not taken: it has no peak at the running "
           << moved << " (lines still there)";
    else if (rms_full[a] < (1.0 - o_.cascade_redesign_margin) * rms_grown[a])
      take.push_back(a);
  }
  const std::string better =
      " (" + std::to_string(static_cast<int>(100 * o_.cascade_redesign_margin)) + " % better than the grown one)";
  if (full.ok && take.size() == o_.axes.size()) {  // every designed axis: the whole redesign as designed
    const std::string why = reason + "; " + what.str();
    full.summary = "whole cascade designed again" + better + ": " + full.summary;
    full.t0 = t0;
    publish(scan, unfiltered, why, nullptr, std::move(full));
    return;
  }
  std::string replaced;  // some axes take their whole redesign, the others stay grown/shrunk
  for (const int a : take) {
    grown.axes[a] = full.set.axes[a];
    grown_loops.erase(a);
    replaced += axis_name(a) + ": whole cascade designed again" + better + "; ";
  }
  if (!take.empty()) rms_grown = predicted_rms(unfiltered, grown);
  for (int l = 0; l < kNumAxes; ++l) {
    grown.axes[l].predicted_rms_without = without[l];
    grown.axes[l].predicted_rms_with = rms_grown[l];
  }
  const std::string why = reason + "; " + what.str();
  if (net::same_filters(grown, running, 1e-12)) {
    expected_[scan.design_id] = expected_of(scan.record);
    status(net::StatusEvent::info, "kept filter set " + std::to_string(scan.design_id) + " (" + why + ")", scan.scan_id,
           scan.design_id);
    return;
  }
  Candidate c;
  c.t0 = t0;
  c.set = grown;
  c.summary = replaced;
  for (const int a : o_.axes)
    if (!same_axis(grown.axes[a], running.axes[a], 1e-12))
      c.summary += axis_name(a) + ": cascade " + describe_cascade(grown.axes[a]) + " (from set " +
                   std::to_string(scan.design_id) + ": " + describe_cascade(running.axes[a]) + "); ";
  if (c.summary.size() >= 2) c.summary.resize(c.summary.size() - 2);
  const net::FilterSetMsg published = c.set;
  publish(scan, unfiltered, why, nullptr, std::move(c));
  if (!grown_loops.empty() && last_published_ && same_filters(sets_.at(*last_published_), published, 0.0)) {
    // What the twin should show on an axis grown on the running loop: eq. 29 on that loop from the
    // measured errors (the prediction from e_0 undervalues the lines the running filters suppress, and
    // would read them as new lines). The other axes keep publish()'s expectation.
    Expected& e = expected_[*last_published_];
    for (const auto& [a, g] : grown_loops) {
      Eq29Predictor p(plant_, loop_controller(g.base));
      const ScanRecord predicted = p.predict(g.errors, a, published.axes[a].filters.back());
      e.rms[a] = pooled_rms(predicted)[a];
      e.amp[static_cast<std::size_t>(a)] = amplitudes(predicted)[static_cast<std::size_t>(a)];
    }
  }
}

std::optional<DesignerNode::InLoopGrowth> DesignerNode::grow_in_loop(const net::CompletedScan& scan,
                                                                     const net::FilterSetMsg& running,
                                                                     const net::FilterSetMsg& kept, const DesignGrid& grid,
                                                                     int axis, double line_hz) {
  // A running cascade that maximized alpha sits on its binding constraint (e.g. the circle near the
  // crossover): with it as it runs, any added peak violates it. So the running peaks of the axis are
  // narrowed by a factor s (rho and eta times s: the same frequency and the same depth rho / eta on
  // the line, less phase lag away from it; eq. 22 still holds), and the new peak is designed on that
  // loop (C F_kept(s)) from the measured errors mapped to it by eq. 29 (a small map: the same
  // filters, narrower). Every candidate is checked directly on eqs. 20-22 of the whole cascade.
  //
  // s follows from the data: the grown cascade's eq. 29 RMS of the axis (on the running loop, from
  // the measured errors) over s in [s_min, 1) (s = 1, as they run, is grow_cascade's attempt). It is
  // high at both ends: near 1 there is little room for the new peak, near s_min the running peaks
  // are so narrow that their own lines lose suppression. The narrowest allowed: near omega a peak's
  // gain is (delta^2 + rho^2) / (delta^2 + eta^2) in delta = (w - omega) / omega, half its peak gain
  // in dB at delta = sqrt(rho eta): its relative half width, s sqrt(rho eta) once narrowed. The
  // running lines were found on the FRF points, so a line may sit up to half an FRF interval (df / f,
  // relative) off its peak's omega: s_min keeps every narrowed half width at least that (narrower,
  // the line may fall outside its own filter's band). A golden-section search for the lowest RMS (an
  // s that makes no room counts as infinite), stopped when the bracket's widest half widths differ by
  // less than one FRF interval (the data cannot tell them apart); of the points tried, the largest s
  // (the running filters changed least) whose RMS the lowest does not beat by cascade_redesign_margin
  // (the margin by which the designer prefers one cascade to another) is taken.
  last_in_loop_failure_.clear();
  const auto& peaks = kept.axes[axis].filters;
  if (peaks.empty()) {
    last_in_loop_failure_ = "no running peak on " + axis_name(axis) + " to narrow";
    return std::nullopt;
  }
  double s_min = 0.0, width_max = 0.0, step_min = INFINITY;
  for (const auto& p : peaks) {
    const double f = p.omega_rad_s / (2 * M_PI);
    const auto& fk = plant_.freq_hz;
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(fk.begin(), fk.end(), f) - fk.begin());
    const std::size_t hi = std::clamp<std::size_t>(k, 1, fk.size() - 1);
    const double df = (fk[hi] - fk[hi - 1]) / f;  // the FRF interval at the peak, relative
    const double w = std::sqrt(p.rho * p.eta);
    s_min = std::max(s_min, 0.5 * df / w);
    width_max = std::max(width_max, w);
    step_min = std::min(step_min, df);
  }
  std::ostringstream range;
  range.precision(3);
  range << "s in [" << s_min << ", 1) to within " << step_min / width_max;
  if (!(s_min < 1.0)) {
    last_in_loop_failure_ = "the running " + axis_name(axis) +
                            " peaks cannot be narrowed: their half widths are already within half an FRF interval";
    return std::nullopt;
  }
  bool hard_failure = false;
  double rms = 0.0;  // of the last feasible attempt: eq. 29 RMS of the axis with the grown cascade
  auto attempt = [&](double s) -> std::optional<InLoopGrowth> {
    InLoopGrowth g;
    g.base = kept;
    for (auto& p : g.base.axes[axis].filters) {
      p.rho *= s;
      p.eta *= s;
    }
    std::ostringstream why;
    why.precision(4);
    if (!check_cascade(grid, sections_of(g.base.axes[axis]), 0.0).holds()) {
      why << "the running peaks narrowed to " << s << " x (rho, eta) fail eqs. 20-22";
      last_in_loop_failure_ = why.str();
      return std::nullopt;
    }
    try {
      g.errors = eq29_->transform_cascades(scan.record, bank_of(running), bank_of(g.base), kRemovalMaxGain);
    } catch (const std::invalid_argument& e) {
      last_in_loop_failure_ = std::string("the running loop's errors: ") + e.what();
      hard_failure = true;
      return std::nullopt;
    }
    DesignInput in;
    in.plant = plant_;
    in.controller = loop_controller(g.base);
    in.errors = g.errors;  // the design condition of that loop
    in.axis = axis;
    in.omega_rad_s = 2 * M_PI * line_hz;
    Options opt = o_.design;  // one peak (the paper's design) on the running loop
    opt.cascade = CascadeOptions{};
    DesignResult r;
    try {
      r = design_peak_filter(in, opt);
    } catch (const std::invalid_argument& e) {
      last_in_loop_failure_ = std::string("a peak on the running loop: input rejected: ") + e.what();
      hard_failure = true;
      return std::nullopt;
    }
    if (!r.feasible()) {
      why << "a peak at " << line_hz << " Hz on the running loop (its peaks narrowed to " << s
          << "): " << to_string(r.status);
      last_in_loop_failure_ = why.str();
      return std::nullopt;
    }
    g.sections = sections_of(g.base.axes[axis]);
    g.sections.insert(g.sections.begin() + static_cast<std::ptrdiff_t>(g.base.axes[axis].filters.size()),
                      FilterSection::peak(r.filter, r.filter.omega_rad_s));
    const ConstraintCheck chk = check_cascade(grid, g.sections, 0.0);
    if (!chk.holds()) {
      why << "a peak at " << r.filter.omega_rad_s / (2 * M_PI) << " Hz on the running loop (narrowed to " << s
          << ") fails the whole cascade's check: " << chk.violation_summary();
      last_in_loop_failure_ = why.str();
      return std::nullopt;
    }
    Eq29Predictor on_loop(plant_, in.controller);
    rms = pooled_rms(on_loop.predict(g.errors, axis, r.filter))[axis];
    why << "added a peak at " << r.filter.omega_rad_s / (2 * M_PI) << " Hz (rho " << r.filter.rho << ", eta "
        << r.filter.eta << "), designed on the loop with the running filters in it from the measured errors";
    why << ", the running peaks narrowed to " << s << " x (rho, eta): same frequencies and depths";
    g.note = why.str();
    return g;
  };
  struct Tried {
    double s, rms;
    InLoopGrowth g;
  };
  std::vector<Tried> tried;  // the feasible points
  auto f = [&](double s) -> double {
    auto g = attempt(s);
    if (!g) return INFINITY;
    tried.push_back({s, rms, std::move(*g)});
    return rms;
  };
  if (!std::isfinite(f(s_min))) {  // the most room the data allow: none there, none at all
    if (!hard_failure) last_in_loop_failure_ += " (the narrowest, " + range.str() + ")";
    return std::nullopt;
  }
  const std::string failure_at_min = last_in_loop_failure_;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = s_min, b = 1.0, c = b - phi * (b - a), d = a + phi * (b - a);
  double fc = f(c), fd = f(d);
  while ((b - a) * width_max > step_min && !hard_failure) {
    if (fc <= fd) {  // the lowest lies in [a, d]
      b = d;
      d = c;
      fd = fc;
      c = b - phi * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + phi * (b - a);
      fd = f(d);
    }
  }
  if (hard_failure) return std::nullopt;
  double lowest = INFINITY;
  for (const Tried& t : tried) lowest = std::min(lowest, t.rms);
  const Tried* best = nullptr;
  for (const Tried& t : tried)
    if ((1.0 - o_.cascade_redesign_margin) * t.rms <= lowest && (best == nullptr || t.s > best->s)) best = &t;
  std::ostringstream n;
  n.precision(4);
  n << " (s from " << range.str() << ", " << tried.size() << " points with room: eq. 29 RMS " << axis_name(axis) << " "
    << best->rms << " count, the lowest " << lowest << ", the narrowest " << tried.front().rms << ")";
  InLoopGrowth out = best->g;
  out.note += n.str();
  last_in_loop_failure_ = failure_at_min;
  return out;
}

std::optional<std::uint32_t> DesignerNode::earlier_set_with_peaks_of(const net::FilterSetMsg& set,
                                                                      std::uint32_t running_id, int axis) const {
  const auto& want = set.axes[axis].filters;
  std::optional<std::uint32_t> best;
  for (const std::uint32_t id : ours_) {
    if (id == running_id || reverted_.count(id) != 0 || ran_.count(id) == 0) continue;
    const auto& a = sets_.at(id).axes[axis];
    if (a.filters.size() != want.size() || a.compensator.has_value() != set.axes[axis].compensator.has_value()) continue;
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
  const Vec6 measured = pooled_rms(scan.record);
  const auto found = sets_.find(scan.design_id);
  char buf[400];
  if (found == sets_.end()) {  // its filters are unknown here: nothing to compare with, kept as it runs
    expected_[scan.design_id] = expected_of(scan.record);
    std::snprintf(buf, sizeof buf,
                  "adopted the running filter set %u (not received here: its filters unknown): expecting RMS %s "
                  "count (scan %u)",
                  scan.design_id, per_axis(o_.axes, measured).c_str(), scan.scan_id);
    status(net::StatusEvent::info, buf, scan.scan_id, scan.design_id);
    return;
  }
  const net::FilterSetMsg& running = found->second;
  std::string on;
  for (const int a : o_.axes) on += (on.empty() ? "" : ", ") + describe_cascade(running.axes[a]) + " on " + axis_name(a);
  const std::string who = "the running filter set " + std::to_string(scan.design_id) + " from '" + running.designer +
                          "' (not ours; " + on + ")";
  const std::string pct = std::to_string(static_cast<int>(100 * o_.redesign_threshold));
  std::string verdict;
  if (const std::optional<ScanRecord> e0 = unfiltered_equivalent(scan)) {
    Candidate c = design_set(scan, *e0, nullptr);
    if (c.ok) {
      const Vec6 ours = predicted_rms(*e0, c.set);
      // Superseded when our design is lower by the threshold on some designed axis and not above the
      // measured RMS on any.
      bool lower = false, higher = false;
      for (const int a : o_.axes) {
        lower = lower || ours[a] < (1.0 - o_.redesign_threshold) * measured[a];
        higher = higher || ours[a] > measured[a];
      }
      std::snprintf(buf, sizeof buf, "measured RMS %s count with it, our design predicts %s (eq. 29)",
                    per_axis(o_.axes, measured).c_str(), per_axis(o_.axes, ours).c_str());
      if (lower && !higher) {
        ++automatic_designs_;
        publish(scan, *e0, "superseded " + who + ": " + buf + ", more than " + pct + " % lower", nullptr, std::move(c));
        return;
      }
      verdict = std::string(": ") + buf + ", not " + pct + " % lower" + (higher ? " on every axis" : "");
    } else {
      verdict = ": our design from this scan failed (" + c.summary + ")";
    }
  } else {
    verdict = ": its filters cannot be removed from the errors";
  }
  expected_[scan.design_id] = expected_of(scan.record);
  std::snprintf(buf, sizeof buf, "; expecting RMS %s count (scan %u)", per_axis(o_.axes, measured).c_str(), scan.scan_id);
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
