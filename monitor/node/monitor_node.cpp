#include "monitor/node/monitor_node.h"

#include <unistd.h>

#include <algorithm>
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

std::vector<double> amplitude_spectrum(const ScanRecord& record, int axis, const std::vector<double>& f) {
  if (f.empty()) return {};
  const double f_hi_hz = *std::max_element(f.begin(), f.end());
  std::vector<double> amp(f.size(), 0.0);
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
    for (std::size_t k = 0; k < f.size(); ++k) {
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
  // Averaged over the regions (the maximum is where it is either way).
  if (!record.regions.empty())
    for (double& v : amp) v /= static_cast<double>(record.regions.size());
  return amp;
}

namespace {

std::vector<double> log_grid(double f_lo_hz, double f_hi_hz, int points) {
  std::vector<double> f(static_cast<std::size_t>(points));
  for (int k = 0; k < points; ++k) f[k] = f_lo_hz * std::pow(f_hi_hz / f_lo_hz, static_cast<double>(k) / (points - 1));
  return f;
}

}  // namespace

const std::vector<double>& live_frequencies_hz() {
  static const std::vector<double> f = log_grid(1.0, 100.0, 200);
  return f;
}

double dominant_frequency_hz(const ScanRecord& record, int axis, double f_lo_hz, double f_hi_hz, int points) {
  if (!(f_lo_hz > 0.0 && f_hi_hz > f_lo_hz && points >= 2))
    throw std::invalid_argument("dominant_frequency_hz: need 0 < f_lo < f_hi and >= 2 points");
  const std::vector<double> f = log_grid(f_lo_hz, f_hi_hz, points);
  const std::vector<double> amp = amplitude_spectrum(record, axis, f);
  std::size_t best = 0;
  for (std::size_t k = 1; k < amp.size(); ++k)
    if (amp[k] > amp[best]) best = k;
  return amp[best] > 0.0 ? f[best] : 0.0;
}

MonitorNode::MonitorNode(net::Bus& bus, MonitorOptions options)
    : bus_(bus), o_(std::move(options)), status_(bus, o_.process_name, false) {
  o_.validate();
  d_.process_name = o_.process_name;
  t0_ = Clock::now();
  if (!o_.out_dir.empty()) open_record();  // before the readers: a bad folder fails before any DDS traffic
  errors_ = bus_.reader(net::topics::errors);
  frf_ = bus_.reader(net::topics::frf);
  filters_in_ = bus_.reader(net::topics::filters);
  status_in_ = bus_.reader(net::topics::status);
  if (o_.publish_rms) rms_out_ = bus_.writer(net::topics::rms);
}

void MonitorNode::open_record() {
  namespace fs = std::filesystem;
  fs::create_directories(o_.out_dir);
  const fs::path path = fs::path(o_.out_dir) / "record.jsonl";
  double first_epoch_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const bool resume = o_.resume && fs::is_regular_file(path);
  if (resume) {
    RecordContents rc = read_record(o_.out_dir);
    d_ = std::move(rc.data);
    d_.process_name = o_.process_name;
    ++d_.starts;
    stream_before_ = d_.stream;
    first_epoch_s = rc.first_epoch_s;
    // Times stay relative to the first start (the time the monitor was down included).
    const double since_first =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() - first_epoch_s;
    t0_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(0.0, since_first)));
    if (rc.skipped_lines > 0)
      d_.notes.push_back("the record's last line was torn by the crash and skipped");
    std::fprintf(stderr, "%s: resuming the record %s: %zu scans, %zu filter sets, %zu events (start %d)\n",
                 o_.process_name.c_str(), path.c_str(), d_.scans.size(), d_.filters.size(), d_.events.size(), d_.starts);
  }
  record_ = RecordWriter(path.string(), !resume);
  record({{"type", "start"}, {"pid", static_cast<long>(::getpid())}, {"epoch_s", first_epoch_s}, {"resumed", resume},
          {"t_s", std::chrono::duration<double>(Clock::now() - t0_).count()}});
}

void MonitorNode::record(const json& line) {
  if (record_.is_open()) record_.append(line);
}

void MonitorNode::stop() {
  stop_.store(true);
  bus_.wake();
}

bool MonitorNode::done() const {
  if (o_.scans <= 0 && o_.scans_with_filter <= 0) return false;
  int with = 0;
  for (const auto& s : d_.scans) with += s.design_id != 0 ? 1 : 0;
  if (!(static_cast<int>(d_.scans.size()) >= o_.scans && with >= o_.scans_with_filter)) return false;
  // The scans are complete, but a set was designed from an FRF that has not reached us yet: the
  // FRF is one large, fragmented, latched (TRANSIENT_LOCAL) sample, and under packet loss its repair
  // can take longer than the last scans (20 % loss: tests/system/test_lossy_network.cpp saw the run
  // end without plant.csv). The report needs it, so wait for it, bounded: a twin that never sent it
  // costs kFrfGrace and the report says what is missing, as before.
  // The same for a filter set that a scan says ran but whose sample is still being repaired.
  bool frf_expected = false;
  for (const auto& [id, set] : d_.filters) frf_expected = frf_expected || set.frf_id != 0;
  bool sets_missing = false;
  for (const auto& sc : d_.scans) sets_missing = sets_missing || (sc.design_id != 0 && !d_.filters.count(sc.design_id));
  if ((!frf_expected || d_.last_frf) && !sets_missing) return true;
  constexpr auto kFrfGrace = std::chrono::seconds(10);
  if (!scans_done_at_) scans_done_at_ = Clock::now();
  return Clock::now() - *scans_done_at_ >= kFrfGrace;
}

json MonitorNode::stream_now() const {
  return {{"chunks", assembler_.chunks()},
          {"sequence_gaps", assembler_.sequence_gaps()},
          {"dropped_scans", assembler_.dropped_scans()},
          {"completed_scans", assembler_.completed_scans()},
          {"writer_restarts", assembler_.writer_restarts()},
          {"reader_lost_samples", errors_ ? errors_->lost_samples() : 0}};
}

json MonitorNode::stream_total() const {
  json s = stream_now();
  for (auto it = stream_before_.begin(); it != stream_before_.end(); ++it)
    if (it.value().is_number_unsigned()) s[it.key()] = s.value(it.key(), 0ull) + it.value().get<unsigned long long>();
  return s;
}

json MonitorNode::own_rejected_samples() const {
  if (!(errors_ && frf_ && filters_in_ && status_in_)) return json::object();
  return {{"errors", errors_->rejected_samples()}, {"frf", frf_->rejected_samples()},
          {"filters", filters_in_->rejected_samples()}, {"status", status_in_->rejected_samples()}};
}

MonitorData MonitorNode::with_stream() const {
  MonitorData d = d_;
  d.stream = stream_total();
  // Samples the monitor's own readers dropped (undecodable, out of range, of another run), this life.
  d.rejected_samples = own_rejected_samples();
  return d;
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
  d_.scans.push_back(st);
  if (live_) update_spectra(scan);
  if (scan.design_id == 0 && !d_.after_scan) {
    d_.before_scan = scan;
    design_data_dirty_ = true;
    recent_unfiltered_.push_back(scan);
    if (recent_unfiltered_.size() > 8) recent_unfiltered_.erase(recent_unfiltered_.begin());
  }
  if (scan.design_id != 0 && !d_.after_scan) {
    d_.after_scan = scan;
    design_data_dirty_ = true;
  }
  // The scan's files first, then its record line: a record that has the scan has its files too.
  write_design_data_if_due();
  json line = scan_json(st);
  line["type"] = "scan";
  line["stream"] = stream_now();
  record(line);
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
    d_.frfs.emplace_back(f.frf_id, f.source);
    d_.last_frf = f;
    design_data_dirty_ = true;
    record({{"type", "frf"}, {"frf_id", f.frf_id}, {"source", f.source}});
  }
  net::FilterSetMsg fs;
  while (filters_in_->take(fs)) {
    any = true;
    const auto known = d_.filters.find(fs.design_id);
    const bool same = known != d_.filters.end() && filter_json(known->second) == filter_json(fs);
    d_.filters[fs.design_id] = fs;
    if (!same) {  // a resumed monitor gets the latched set again
      json line = filter_json(fs);
      line["type"] = "filter";
      record(line);
    }
  }
  net::StatusMsg s;
  while (status_in_->take(s)) {
    any = true;
    ProcessSeen& seen = processes_[s.process];
    seen.last = s;
    seen.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (s.event == net::StatusEvent::heartbeat) continue;
    seen.last_event_text = s.text;
    EventRow e;
    e.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    e.status = s;
    d_.events.push_back(e);
    json line = event_json(e);
    line["type"] = "event";
    record(line);
    if (o_.live_table && (s.event == net::StatusEvent::filter_rejected || s.event == net::StatusEvent::filter_applied ||
                          s.event == net::StatusEvent::filter_reverted ||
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
  write_design_data_if_due();
  publish_live(any);
  status_.heartbeat_if_due(std::to_string(d_.scans.size()) + " scans");
  if (o_.timeout_s > 0.0 && std::chrono::duration<double>(Clock::now() - t0_).count() > o_.timeout_s) {
    d_.timed_out = true;
    return false;
  }
  if (!any) bus_.wait(wait);
  return !stop_.load() && !done();
}

int MonitorNode::run() {
  status(net::StatusEvent::info, d_.starts > 1 ? "restarted: continuing the record" : "starting",
         net::ProcessState::starting);
  while (step(std::chrono::milliseconds(200))) {
  }
  // Whatever arrived in the meantime (e.g. the last status lines).
  const bool was_done = done();
  if (!was_done && !d_.timed_out) {
    // stopped by a signal: take what is queued
    net::StatusMsg s;
    while (status_in_->take(s))
      if (s.event != net::StatusEvent::heartbeat) {
        d_.events.push_back(EventRow{std::chrono::duration<double>(Clock::now() - t0_).count(), s});
        json line = event_json(d_.events.back());
        line["type"] = "event";
        record(line);
      }
  }
  if (!o_.out_dir.empty()) write_report(o_.out_dir);
  publish_live(true, true);  // after the report: the page's last numbers are report.json's
  status(net::StatusEvent::info, d_.timed_out ? "timed out" : "stopping", net::ProcessState::stopping);
  // The last scan's RMS reports were written just now; a RELIABLE writer deleted before its readers
  // acknowledged them takes their retransmissions with it (at 20 % packet loss 3 of the last scan's
  // 5 reports never arrived: tests/system/test_lossy_network.cpp). Bounded: a dead reader costs 5 s.
  if (rms_out_ && !rms_out_->wait_for_acknowledgments(std::chrono::seconds(5)))
    std::fprintf(stderr, "%s: not every RMS report reader acknowledged the last reports within 5 s\n",
                 o_.process_name.c_str());
  if (d_.timed_out) {
    std::fprintf(stderr, "%s: timed out after %.0f s with %zu scans\n", o_.process_name.c_str(), o_.timeout_s,
                 d_.scans.size());
    return 3;
  }
  return 0;
}

void MonitorNode::write_design_data_if_due() {
  update_designed_scan();
  if (design_data_dirty_ && !o_.out_dir.empty()) {
    // The offline-design files as they stand, so that a crash keeps them too.
    design_data_dirty_ = false;
    write_design_data(o_.out_dir);
  }
}

void MonitorNode::update_designed_scan() {
  if (d_.filters.empty()) return;
  const auto set = d_.after_scan ? d_.filters.find(d_.after_scan->design_id) : d_.filters.begin();
  if (set == d_.filters.end()) return;
  const std::uint32_t want = set->second.based_on_scan;
  if (d_.designed_scan && d_.designed_scan->scan_id == want) return;
  for (const auto& s : recent_unfiltered_)
    if (s.scan_id == want) {
      d_.designed_scan = s;
      design_data_dirty_ = true;
    }
  if (d_.after_scan) recent_unfiltered_.clear();  // the first change is settled
}

int MonitorNode::designed_axis() const {
  // The latest set (highest design id) names the axis the designer designs; x before any set.
  for (auto it = d_.filters.rbegin(); it != d_.filters.rend(); ++it)
    for (int a = 0; a < kNumAxes; ++a)
      if (!it->second.axes[a].filters.empty()) return a;
  return 0;
}

void MonitorNode::update_spectra(const net::CompletedScan& scan) {
  Spectrum sp;
  sp.scan_id = scan.scan_id;
  sp.design_id = scan.design_id;
  sp.axis = designed_axis();
  sp.amplitude = amplitude_spectrum(scan.record, sp.axis, live_frequencies_hz());
  if (scan.design_id == 0) spectrum_unfiltered_ = sp;
  spectrum_last_ = std::move(sp);
}

void MonitorNode::publish_live(bool changed, bool final) {
  if (!live_) return;
  const auto now = Clock::now();
  if (!changed && now - live_published_at_ < std::chrono::seconds(1)) return;
  live_published_at_ = now;
  live_->publish(live_state(final).dump(), final);
}

json MonitorNode::live_state(bool final) const {
  json j;
  j["format"] = "scantwin live v1";
  j["units"] = "RMS and amplitude in count (1 count = 1 nm on x, y, z; 1 nrad on tz, tx, ty), frequency in Hz, t in s";
  j["axes"] = json::array();
  for (int a = 0; a < kNumAxes; ++a) j["axes"].push_back(axis_name(a));
  j["axis_labels"] = {"x", "y", "\u03b8z", "z", "\u03b8x", "\u03b8y"};
  j["axis_units"] = {"nm", "nm", "nrad", "nm", "nrad", "nrad"};
  j["process"] = o_.process_name;
  j["t_s"] = std::chrono::duration<double>(Clock::now() - t0_).count();
  j["final"] = final;
  j["timed_out"] = d_.timed_out;
  j["target"] = {{"scans", o_.scans}, {"scans_with_filter", o_.scans_with_filter}};
  // The last 400 scans (a long run's page stays small); scans_total says how many there were.
  constexpr std::size_t kLiveScans = 400;
  j["scans_total"] = d_.scans.size();
  j["scans"] = json::array();
  const std::size_t first = d_.scans.size() > kLiveScans ? d_.scans.size() - kLiveScans : 0;
  for (std::size_t i = first; i < d_.scans.size(); ++i) j["scans"].push_back(scan_json(d_.scans[i]));
  j["changes"] = changes_json(d_.scans);
  j["filters"] = json::array();
  for (const auto& [id, f] : d_.filters) j["filters"].push_back(filter_json(f));
  // The filter sets' story: what the designer published or failed, what the twin did with it.
  j["events"] = json::array();
  for (const auto& e : d_.events) {
    const auto ev = e.status.event;
    if (ev == net::StatusEvent::filter_accepted || ev == net::StatusEvent::filter_rejected ||
        ev == net::StatusEvent::filter_applied || ev == net::StatusEvent::filter_reverted ||
        ev == net::StatusEvent::design_published || ev == net::StatusEvent::design_failed)
      j["events"].push_back(event_json(e));
  }
  json sp = json::object();
  sp["f_hz"] = live_frequencies_hz();
  auto spectrum = [](const Spectrum& s) {
    return json{{"scan_id", s.scan_id}, {"design_id", s.design_id}, {"axis", axis_name(s.axis)}, {"amplitude", s.amplitude}};
  };
  sp["axis"] = axis_name(designed_axis());
  sp["last"] = spectrum_last_ ? spectrum(*spectrum_last_) : json(nullptr);
  sp["unfiltered"] = spectrum_unfiltered_ ? spectrum(*spectrum_unfiltered_) : json(nullptr);
  j["spectrum"] = sp;
  // Liveliness: the last status sample of each process (heartbeats every second while alive) and
  // what DDS says of the status writers' liveliness leases (1 s, idl/scantwin_dds_profiles.xml).
  const double now_s = j["t_s"].get<double>();
  j["processes"] = json::array();
  for (const auto& [name, p] : processes_)
    j["processes"].push_back({{"process", name}, {"pid", p.last.pid}, {"state", net::to_string(p.last.state)},
                              {"last_sample_age_s", now_s - p.wall_s}, {"last_text", p.last.text},
                              {"last_event_text", p.last_event_text}});
  j["status_writers"] = {{"matched", status_in_->matched_writers()}, {"alive", status_in_->alive_writers()}};
  j["stream"] = stream_total();
  // Received samples each process dropped, per topic (as report.json's; the monitor's own readers
  // this life): what a hostile or broken peer cost, on the page while the run goes.
  j["rejected_samples_by_process"] = rejected_samples_by_process(own_rejected_samples(), d_.events);
  return j;
}

json MonitorNode::report() const { return report_json(with_stream()); }

void MonitorNode::write_report(const std::string& dir) const { write_report_files(with_stream(), dir); }

std::vector<std::string> MonitorNode::write_design_data(const std::string& dir) const {
  return monitor::write_design_data(d_, dir);
}

}  // namespace scantwin::monitor
