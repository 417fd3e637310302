#include "designer/node_designer.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "designer/prediction.h"

namespace scantwin::designer {

using Clock = std::chrono::steady_clock;

void DesignerNodeOptions::validate() const {
  if (axes.empty()) throw std::invalid_argument("--axis: at least one axis to design");
  for (int a : axes)
    if (a < 0 || a >= kNumAxes) throw std::invalid_argument("--axis: axis index out of range");
  if (!(redesign_threshold > 0.0)) throw std::invalid_argument("--redesign-threshold must be > 0");
  if (max_designs < 0) throw std::invalid_argument("--max-designs must be >= 0");
  design.validate();
}

DesignerNode::DesignerNode(net::Bus& bus, DesignerNodeOptions options)
    : bus_(bus), o_(std::move(options)), status_(bus, o_.process_name, o_.verbose) {
  o_.validate();
  frf_reader_ = bus_.create_frf_reader();
  errors_ = bus_.create_error_reader();
  filters_in_ = bus_.create_filter_reader();
  filters_out_ = bus_.create_filter_writer();
}

void DesignerNode::stop() {
  stop_.store(true);
  bus_.wake();
}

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
      status(net::StatusEvent::info, "received FRF " + std::to_string(f.frf_id) + " ('" + f.source + "', " +
                                         std::to_string(f.freq_hz.size()) + " points, " +
                                         (f.measured ? "measured" : "analytic") + ")");
    } catch (const std::invalid_argument& e) {
      status(net::StatusEvent::info, std::string("ignored a malformed FRF: ") + e.what());
    }
  }
  net::FilterSetMsg fs;
  while (filters_in_->take(fs)) {  // our own (or a predecessor's) sets: continue the numbering
    any = true;
    if (fs.design_id > last_design_id_) last_design_id_ = fs.design_id;
  }
  net::ErrorChunkMsg c;
  while (errors_->take(c) && !stop_.load()) {
    any = true;
    if (auto scan = assembler_.add(c)) on_scan(*scan);
  }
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

void DesignerNode::on_scan(const net::CompletedScan& scan) {
  if (scan.design_id != 0) return;  // filtered data: not the design condition of errors.csv
  if (!have_frf_) {
    status(net::StatusEvent::info, "scan " + std::to_string(scan.scan_id) + " complete but no FRF yet", scan.scan_id);
    return;
  }
  if (o_.max_designs > 0 && static_cast<int>(designs_.size()) >= o_.max_designs) return;
  const Vec6 rms = pooled_rms(scan.record);
  const double r = rms[o_.axes.front()];
  if (designed_rms_ && std::abs(r - *designed_rms_) <= o_.redesign_threshold * *designed_rms_) return;

  const auto t0 = Clock::now();
  net::FilterSetMsg out;
  out.designer = o_.process_name;
  out.frf_id = frf_id_;
  out.based_on_scan = scan.scan_id;
  std::ostringstream summary;
  summary.precision(5);
  bool ok = true;
  for (int axis : o_.axes) {
    DesignInput in;
    in.plant = plant_;
    in.controller = controller_;
    in.errors = scan.record;
    in.axis = axis;
    DesignResult res;
    try {
      res = design_peak_filter(in, o_.design);
    } catch (const std::invalid_argument& e) {
      ok = false;
      summary << axis_name(axis) << ": input rejected: " << e.what();
      break;
    }
    if (!res.feasible) {
      ok = false;
      summary << axis_name(axis) << ": " << to_string(res.status) << ": " << res.reason;
      break;
    }
    net::AxisFiltersMsg& a = out.axes[axis];
    a.filters.push_back(PeakFilterParams{res.omega_rad_s, res.rho, res.eta});
    a.alpha = res.alpha;
    if (res.rms_without && res.rms_with) {
      // eq. 29 predicts every axis for this axis' filter; with one designed axis that is the
      // prediction of the whole set.
      for (int l = 0; l < kNumAxes; ++l) {
        if (l != axis && o_.axes.size() > 1) continue;
        out.axes[l].predicted_rms_without = (*res.rms_without)[l];
        out.axes[l].predicted_rms_with = (*res.rms_with)[l];
      }
    }
    summary << axis_name(axis) << ": omega " << res.omega_rad_s << " rad/s (" << res.f_peak_hz << " Hz), rho "
            << res.rho << ", eta " << res.eta << ", alpha " << res.alpha;
    if (res.rms_without && res.rms_with)
      summary << ", predicted RMS " << (*res.rms_without)[axis] << " -> " << (*res.rms_with)[axis] << " count";
    summary << "; ";
  }
  DesignRecord rec;
  rec.based_on_scan = scan.scan_id;
  rec.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!ok) {
    rec.summary = summary.str();
    designs_.push_back(rec);
    designed_rms_ = r;  // do not retry on the same disturbance
    status(net::StatusEvent::design_failed, "design from scan " + std::to_string(scan.scan_id) + " failed: " + rec.summary,
           scan.scan_id);
    return;
  }
  out.design_id = ++last_design_id_;
  filters_out_->write(out);
  rec.design_id = out.design_id;
  rec.published = true;
  rec.summary = summary.str();
  designs_.push_back(rec);
  designed_rms_ = r;
  char head[128];
  std::snprintf(head, sizeof head, "published filter set %u from scan %u (designed in %.2f s): ", out.design_id,
                scan.scan_id, rec.wall_s);
  status(net::StatusEvent::design_published, head + rec.summary, scan.scan_id, out.design_id);
}

}  // namespace scantwin::designer
