#include "monitor/node/monitor_node.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "twin/io/data_files.h"

namespace scantwin::monitor {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

void MonitorOptions::validate() const {
  if (scans < 0) throw std::invalid_argument("--scans must be >= 0");
  if (scans_with_filter < 0) throw std::invalid_argument("--after-filter must be >= 0");
  if (!(timeout_s >= 0.0)) throw std::invalid_argument("--timeout must be >= 0 s");
}

double dominant_frequency_hz(const ScanRecord& record, int axis, double f_lo_hz, double f_hi_hz, int points) {
  if (!(f_lo_hz > 0.0 && f_hi_hz > f_lo_hz && points >= 2))
    throw std::invalid_argument("dominant_frequency_hz: need 0 < f_lo < f_hi and >= 2 points");
  std::vector<double> amp(static_cast<std::size_t>(points), 0.0);
  std::vector<double> f(static_cast<std::size_t>(points));
  for (int k = 0; k < points; ++k) f[k] = f_lo_hz * std::pow(f_hi_hz / f_lo_hz, static_cast<double>(k) / (points - 1));
  for (const RegionRecord& r : record.regions) {
    // Block averages of D samples (D: the largest with a sample rate >= 4 f_hi): a low-pass with
    // its first null at 1 / (D T) >= 4 f_hi, so content below f_hi is kept; D times less work.
    const int D = std::max(1, static_cast<int>(std::floor(1.0 / (4.0 * f_hi_hz * r.sample_period_s))));
    const Eigen::Index n = r.error.cols() / D;
    if (n < 8) continue;
    const double T = D * r.sample_period_s;
    std::vector<double> x(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = r.error.row(axis).segment(i * D, D).mean();
    double mean = 0.0;
    for (double v : x) mean += v / static_cast<double>(n);
    std::vector<double> xw(static_cast<std::size_t>(n));
    double wsum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n - 1));
      xw[static_cast<std::size_t>(i)] = w * (x[static_cast<std::size_t>(i)] - mean);
      wsum += w;
    }
    for (int k = 0; k < points; ++k) {
      // X(f) = sum_i xw_i e^{-j 2 pi f i T}, phasor by recurrence (renormalized).
      const std::complex<double> step = std::polar(1.0, -2.0 * M_PI * f[k] * T);
      std::complex<double> ph = 1.0, acc = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        acc += xw[static_cast<std::size_t>(i)] * ph;
        ph *= step;
        if ((i & 1023) == 1023) ph /= std::abs(ph);
      }
      amp[k] += 2.0 * std::abs(acc) / wsum;  // sine amplitude, count
    }
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < amp.size(); ++k)
    if (amp[k] > amp[best]) best = k;
  return amp[best] > 0.0 ? f[best] : 0.0;
}

MonitorNode::MonitorNode(net::Bus& bus, MonitorOptions options)
    : bus_(bus), o_(std::move(options)), status_(bus, o_.process_name, false) {
  o_.validate();
  errors_ = bus_.reader(net::topics::errors);
  frf_ = bus_.reader(net::topics::frf);
  filters_in_ = bus_.reader(net::topics::filters);
  status_in_ = bus_.reader(net::topics::status);
  if (o_.publish_rms) rms_out_ = bus_.writer(net::topics::rms);
  t0_ = Clock::now();
}

void MonitorNode::stop() {
  stop_.store(true);
  bus_.wake();
}

bool MonitorNode::done() const {
  if (o_.scans <= 0 && o_.scans_with_filter <= 0) return false;
  int with = 0;
  for (const auto& s : scans_) with += s.design_id != 0 ? 1 : 0;
  return static_cast<int>(scans_.size()) >= o_.scans && with >= o_.scans_with_filter;
}

namespace {

RmsRow rms_of(const RegionRecord& r) {
  RmsRow row;
  row.region = static_cast<std::uint32_t>(r.region);
  row.samples = static_cast<std::uint64_t>(r.error.cols());
  for (int a = 0; a < kNumAxes; ++a)
    row.rms[a] = row.samples ? std::sqrt(r.error.row(a).squaredNorm() / static_cast<double>(row.samples)) : 0.0;
  return row;
}

// Pools RMS rows (sample-weighted mean of squares).
RmsRow pool(const std::vector<const RmsRow*>& rows) {
  RmsRow out;
  std::array<double, kNumAxes> ss{};
  for (const RmsRow* r : rows) {
    out.samples += r->samples;
    for (int a = 0; a < kNumAxes; ++a) ss[a] += r->rms[a] * r->rms[a] * static_cast<double>(r->samples);
  }
  for (int a = 0; a < kNumAxes; ++a) out.rms[a] = out.samples ? std::sqrt(ss[a] / static_cast<double>(out.samples)) : 0.0;
  return out;
}

json axes_json(const std::array<double, kNumAxes>& v) {
  json j = json::object();
  for (int a = 0; a < kNumAxes; ++a) j[axis_name(a)] = v[a];
  return j;
}

std::string csv_text(std::string s) {
  for (char& c : s)
    if (c == '"') c = '\'';
  return "\"" + s + "\"";
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  const std::filesystem::path tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
    f << text;
    if (!f) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, p);
}

}  // namespace

void MonitorNode::on_scan(const net::CompletedScan& scan) {
  ScanStats st;
  st.scan_id = scan.scan_id;
  st.design_id = scan.design_id;
  std::vector<const RmsRow*> rows;
  for (const auto& r : scan.record.regions) st.regions.push_back(rms_of(r));
  for (const auto& r : st.regions) rows.push_back(&r);
  st.whole = pool(rows);
  st.whole.region = 0;
  if (scan.design_id == 0) st.dominant_x_hz = dominant_frequency_hz(scan.record, 0);
  st.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  scans_.push_back(st);
  if (scan.design_id == 0 && !after_scan_) before_scan_ = scan;
  if (scan.design_id != 0 && !after_scan_) after_scan_ = scan;
  if (rms_out_) {
    auto publish = [&](const RmsRow& r) {
      net::RmsReportMsg m;
      m.scan_id = st.scan_id;
      m.region = r.region;
      m.design_id = st.design_id;
      m.samples = r.samples;
      m.rms = r.rms;
      rms_out_->write(m);
    };
    for (const auto& r : st.regions) publish(r);
    publish(st.whole);
  }
  if (o_.live_table) {
    if (!header_printed_) {
      std::printf("%5s %6s %8s %10s %10s %10s %10s %10s %10s   (RMS, count)\n", "scan", "design", "samples", "x", "y",
                  "tz", "z", "tx", "ty");
      header_printed_ = true;
    }
    std::printf("%5u %6u %8llu", st.scan_id, st.design_id, static_cast<unsigned long long>(st.whole.samples));
    for (int a = 0; a < kNumAxes; ++a) std::printf(" %10.3f", st.whole.rms[a]);
    if (st.dominant_x_hz > 0.0) std::printf("   x peak %.2f Hz", st.dominant_x_hz);
    std::printf("\n");
    std::fflush(stdout);
  }
}

bool MonitorNode::step(std::chrono::milliseconds wait) {
  if (stop_.load() || done()) return false;
  bool any = false;
  net::FrequencyResponseMsg f;
  while (frf_->take(f)) {
    any = true;
    frfs_.emplace_back(f.frf_id, f.source);
    last_frf_ = f;
  }
  net::FilterSetMsg fs;
  while (filters_in_->take(fs)) {
    any = true;
    filters_[fs.design_id] = fs;
  }
  net::StatusMsg s;
  while (status_in_->take(s)) {
    any = true;
    if (s.event == net::StatusEvent::heartbeat) continue;
    EventRow e;
    e.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    e.status = s;
    events_.push_back(e);
    if (o_.live_table && (s.event == net::StatusEvent::filter_rejected || s.event == net::StatusEvent::filter_applied ||
                          s.event == net::StatusEvent::design_published || s.event == net::StatusEvent::design_failed)) {
      std::printf("  [%s] %s\n", s.process.c_str(), s.text.c_str());
      std::fflush(stdout);
    }
  }
  // At most one completed scan per pass, so statuses and filter sets are handled between
  // scans and done() is checked after each one, even when the twin runs ahead of us.
  net::ErrorChunkMsg c;
  while (errors_->take(c)) {
    any = true;
    if (auto scan = assembler_.add(c)) {
      on_scan(*scan);
      break;
    }
  }
  status_.heartbeat_if_due(std::to_string(scans_.size()) + " scans");
  if (o_.timeout_s > 0.0 && std::chrono::duration<double>(Clock::now() - t0_).count() > o_.timeout_s) {
    timed_out_ = true;
    return false;
  }
  if (!any) bus_.wait(wait);
  return !stop_.load() && !done();
}

int MonitorNode::run() {
  status(net::StatusEvent::info, "starting", net::ProcessState::starting);
  while (step(std::chrono::milliseconds(200))) {
  }
  // Whatever arrived in the meantime (e.g. the last status lines).
  const bool was_done = done();
  if (!was_done && !timed_out_) {
    // stopped by a signal: take what is queued
    net::StatusMsg s;
    while (status_in_->take(s))
      if (s.event != net::StatusEvent::heartbeat) events_.push_back(EventRow{std::chrono::duration<double>(Clock::now() - t0_).count(), s});
  }
  if (!o_.out_dir.empty()) write_report(o_.out_dir);
  status(net::StatusEvent::info, timed_out_ ? "timed out" : "stopping", net::ProcessState::stopping);
  if (timed_out_) {
    std::fprintf(stderr, "%s: timed out after %.0f s with %zu scans\n", o_.process_name.c_str(), o_.timeout_s,
                 scans_.size());
    return 3;
  }
  return 0;
}

std::vector<Change> MonitorNode::changes() const {
  std::vector<Change> out;
  std::size_t i = 0;
  while (i < scans_.size()) {
    std::size_t j = i;
    while (j < scans_.size() && scans_[j].design_id == scans_[i].design_id) ++j;
    if (j >= scans_.size()) break;
    std::size_t k = j;
    while (k < scans_.size() && scans_[k].design_id == scans_[j].design_id) ++k;
    std::vector<const RmsRow*> before, after;
    for (std::size_t s = i; s < j; ++s) before.push_back(&scans_[s].whole);
    for (std::size_t s = j; s < k; ++s) after.push_back(&scans_[s].whole);
    Change c;
    c.from_design = scans_[i].design_id;
    c.to_design = scans_[j].design_id;
    c.scans_before = static_cast<int>(j - i);
    c.scans_after = static_cast<int>(k - j);
    c.before = pool(before).rms;
    c.after = pool(after).rms;
    out.push_back(c);
    i = j;
  }
  return out;
}

json MonitorNode::report() const {
  json j;
  j["format"] = "scantwin monitor report v1";
  j["units"] = "RMS in count (1 count = 1 nm or 1 nrad), frequencies in Hz, omega in rad/s";
  j["frf"] = json::array();
  for (const auto& f : frfs_) j["frf"].push_back({{"frf_id", f.first}, {"source", f.second}});
  j["scans"] = json::array();
  for (const auto& s : scans_) {
    json js = {{"scan_id", s.scan_id}, {"design_id", s.design_id}, {"samples", s.whole.samples},
               {"rms", axes_json(s.whole.rms)}, {"completed_after_s", s.wall_s}};
    if (s.design_id == 0) js["dominant_x_hz"] = s.dominant_x_hz;
    js["regions"] = json::array();
    for (const auto& r : s.regions)
      js["regions"].push_back({{"region", r.region}, {"samples", r.samples}, {"rms", axes_json(r.rms)}});
    j["scans"].push_back(js);
  }
  j["filters"] = json::array();
  for (const auto& [id, f] : filters_) {
    json jf = {{"design_id", id}, {"designer", f.designer}, {"frf_id", f.frf_id}, {"based_on_scan", f.based_on_scan}};
    json ax = json::object();
    for (int a = 0; a < kNumAxes; ++a) {
      const auto& af = f.axes[a];
      json list = json::array();
      for (const auto& p : af.filters) list.push_back({{"omega_rad_s", p.omega_rad_s}, {"rho", p.rho}, {"eta", p.eta}});
      ax[axis_name(a)] = {{"filters", list},
                          {"alpha", af.alpha},
                          {"predicted_rms", {{"without", af.predicted_rms_without}, {"with", af.predicted_rms_with}}}};
    }
    jf["axes"] = ax;
    j["filters"].push_back(jf);
  }
  j["changes"] = json::array();
  for (const auto& c : changes()) {
    json jc = {{"from_design", c.from_design}, {"to_design", c.to_design}, {"scans_before", c.scans_before},
               {"scans_after", c.scans_after}, {"rms_before", axes_json(c.before)}, {"rms_after", axes_json(c.after)}};
    std::array<double, kNumAxes> pct{};
    for (int a = 0; a < kNumAxes; ++a) pct[a] = c.before[a] > 0.0 ? 100.0 * (c.after[a] - c.before[a]) / c.before[a] : 0.0;
    jc["change_pct"] = axes_json(pct);
    j["changes"].push_back(jc);
  }
  j["events"] = json::array();
  j["rejected"] = json::array();
  for (const auto& e : events_) {
    json je = {{"t_s", e.wall_s},
               {"process", e.status.process},
               {"pid", e.status.pid},
               {"state", net::to_string(e.status.state)},
               {"event", net::to_string(e.status.event)},
               {"scan_id", e.status.scan_id},
               {"design_id", e.status.design_id},
               {"text", e.status.text}};
    j["events"].push_back(je);
    if (e.status.event == net::StatusEvent::filter_rejected) j["rejected"].push_back(je);
  }
  j["stream"] = {{"chunks", assembler_.chunks()},
                 {"sequence_gaps", assembler_.sequence_gaps()},
                 {"dropped_scans", assembler_.dropped_scans()},
                 {"completed_scans", assembler_.completed_scans()},
                 {"writer_restarts", assembler_.writer_restarts()},
                 {"reader_lost_samples", errors_->lost_samples()}};
  // Samples the monitor's own readers dropped (undecodable, out of range, of another run).
  j["rejected_samples"] = {{"errors", errors_->rejected_samples()}, {"frf", frf_->rejected_samples()},
                           {"filters", filters_in_->rejected_samples()}, {"status", status_in_->rejected_samples()}};
  j["timed_out"] = timed_out_;
  return j;
}

void MonitorNode::write_report(const std::string& dir) const {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path d(dir);
  write_text(d / "report.json", report().dump(2) + "\n");

  std::ostringstream s;
  s.precision(10);
  s << "# RMS tracking error per scan (region 0) and per region, count\n";
  s << "scan_id,design_id,region,samples,x,y,tz,z,tx,ty\n";
  for (const auto& sc : scans_) {
    auto row = [&](const RmsRow& r) {
      s << sc.scan_id << ',' << sc.design_id << ',' << r.region << ',' << r.samples;
      for (double v : r.rms) s << ',' << v;
      s << '\n';
    };
    row(sc.whole);
    for (const auto& r : sc.regions) row(r);
  }
  write_text(d / "rms_scans.csv", s.str());

  std::ostringstream b;
  b.precision(10);
  b << "# RMS before/after each filter change (pooled over the scans of each design), count; predicted: eq. 29 of the new design\n";
  b << "from_design,to_design,axis,before,after,change_pct,predicted_without,predicted_with\n";
  for (const auto& c : changes()) {
    const auto it = filters_.find(c.to_design);
    for (int a = 0; a < kNumAxes; ++a) {
      b << c.from_design << ',' << c.to_design << ',' << axis_name(a) << ',' << c.before[a] << ',' << c.after[a] << ','
        << (c.before[a] > 0.0 ? 100.0 * (c.after[a] - c.before[a]) / c.before[a] : 0.0) << ',';
      if (it != filters_.end()) b << it->second.axes[a].predicted_rms_without << ',' << it->second.axes[a].predicted_rms_with;
      else b << ',';
      b << '\n';
    }
  }
  write_text(d / "rms_before_after.csv", b.str());

  std::ostringstream f;
  f.precision(10);
  f << "design_id,designer,based_on_scan,axis,index,omega_rad_s,rho,eta,alpha,predicted_without,predicted_with\n";
  for (const auto& [id, fs] : filters_)
    for (int a = 0; a < kNumAxes; ++a)
      for (std::size_t i = 0; i < fs.axes[a].filters.size(); ++i) {
        const auto& p = fs.axes[a].filters[i];
        f << id << ',' << csv_text(fs.designer) << ',' << fs.based_on_scan << ',' << axis_name(a) << ',' << i << ','
          << p.omega_rad_s << ',' << p.rho << ',' << p.eta << ',' << fs.axes[a].alpha << ','
          << fs.axes[a].predicted_rms_without << ',' << fs.axes[a].predicted_rms_with << '\n';
      }
  write_text(d / "filters.csv", f.str());

  std::ostringstream e, r;
  e.precision(6);
  e << "t_s,process,event,scan_id,design_id,text\n";
  r << "t_s,process,design_id,reason\n";
  for (const auto& ev : events_) {
    e << ev.wall_s << ',' << csv_text(ev.status.process) << ',' << net::to_string(ev.status.event) << ','
      << ev.status.scan_id << ',' << ev.status.design_id << ',' << csv_text(ev.status.text) << '\n';
    if (ev.status.event == net::StatusEvent::filter_rejected)
      r << ev.wall_s << ',' << csv_text(ev.status.process) << ',' << ev.status.design_id << ',' << csv_text(ev.status.text)
        << '\n';
  }
  write_text(d / "events.csv", e.str());
  write_text(d / "rejected.csv", r.str());
  write_design_data(dir);
}

std::vector<std::string> MonitorNode::write_design_data(const std::string& dir) const {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path d(dir);
  std::vector<std::string> written;
  const io::Metadata meta = {{"source", "received by the monitor over DDS"}};
  if (last_frf_) {
    try {
      io::Metadata m = meta;
      m.emplace_back("frf_id", std::to_string(last_frf_->frf_id));
      m.emplace_back("frf_source", last_frf_->source);
      m.emplace_back("measured", last_frf_->measured ? "true" : "false");
      io::write_plant_csv((d / "plant.csv").string(), net::plant_from_message(*last_frf_), m);
      io::write_controller_csv((d / "controller.csv").string(), net::controller_from_message(*last_frf_), m);
      written.insert(written.end(), {"plant.csv", "controller.csv"});
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s: the FRF %u was not written: %s\n", o_.process_name.c_str(), last_frf_->frf_id, e.what());
    }
  }
  auto scan_meta = [&](const net::CompletedScan& s) {
    io::Metadata m = meta;
    m.emplace_back("scan_id", std::to_string(s.scan_id));
    m.emplace_back("design_id", std::to_string(s.design_id));
    return m;
  };
  if (before_scan_) {
    io::write_errors_csv((d / "errors_before.csv").string(), before_scan_->record, scan_meta(*before_scan_));
    written.push_back("errors_before.csv");
  }
  if (after_scan_) {
    io::write_errors_csv((d / "errors_after.csv").string(), after_scan_->record, scan_meta(*after_scan_));
    written.push_back("errors_after.csv");
  }
  io::FilterResultFile out;
  const auto applied = after_scan_ ? filters_.find(after_scan_->design_id) : filters_.end();
  if (applied != filters_.end()) {
    const net::FilterSetMsg& fs = applied->second;
    int axis = -1;
    for (int a = 0; a < kNumAxes && axis < 0; ++a)
      if (!fs.axes[a].filters.empty()) axis = a;
    if (axis < 0) return written;  // a set without filters ("remove all"): nothing designed to show
    const auto& p = fs.axes[axis].filters.front();
    out.axis = axis_name(axis);
    out.filter = p;
    out.alpha = fs.axes[axis].alpha;
    out.feasible = true;
    for (int a = 0; a < kNumAxes; ++a)
      if (fs.axes[a].predicted_rms_with > 0.0)
        out.predicted_rms[axis_name(a)] = {fs.axes[a].predicted_rms_without, fs.axes[a].predicted_rms_with};
    out.extra["status"] = "Feasible";
    out.extra["design_id"] = fs.design_id;
    out.extra["designer"] = fs.designer;
    out.extra["based_on_scan"] = fs.based_on_scan;
    out.extra["filters_on_axis"] = fs.axes[axis].filters.size();
  } else {
    // No applied filter: the loop stayed as it was. Say why (the report shows the loop without filter).
    out.feasible = false;
    std::string failed, rejected;
    int n_rejected = 0;
    for (const auto& ev : events_) {
      if (ev.status.event == net::StatusEvent::design_failed) failed = ev.status.text;
      if (ev.status.event == net::StatusEvent::filter_rejected) {
        ++n_rejected;
        rejected = ev.status.text;
      }
    }
    if (!failed.empty()) {
      out.extra["status"] = "Infeasible";
      out.extra["reason"] = failed;
    } else if (n_rejected > 0) {
      out.extra["status"] = "Rejected";
      out.extra["reason"] = "the twin rejected " + std::to_string(n_rejected) + " filter set(s), the last: " + rejected;
    } else if (!filters_.empty()) {
      out.extra["status"] = "NotApplied";
      out.extra["reason"] = "filter set " + std::to_string(filters_.rbegin()->first) +
                            " was published but no scan with it completed before the run ended";
    } else {
      out.extra["status"] = "NoDesign";
      out.extra["reason"] = "no filter set was published during the run";
    }
  }
  io::write_filter_json((d / "filter.json").string(), out);
  written.push_back("filter.json");
  return written;
}

}  // namespace scantwin::monitor
