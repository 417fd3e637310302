#include "monitor/node/monitor_record.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "twin/io/data_files.h"

namespace scantwin::monitor {

using nlohmann::json;

namespace {

// Pools RMS rows (sample-weighted mean of squares).
RmsRow pool_rows(const std::vector<const RmsRow*>& rows) {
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

RmsRow pool(const std::vector<const RmsRow*>& rows) { return pool_rows(rows); }

std::vector<Change> changes_of(const std::vector<ScanStats>& scans_) {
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

std::vector<std::uint32_t> lost_scans(const std::vector<ScanStats>& scans) {
  std::vector<std::uint32_t> ids;
  for (const auto& s : scans) ids.push_back(s.scan_id);
  std::sort(ids.begin(), ids.end());
  std::vector<std::uint32_t> lost;
  for (std::size_t i = 1; i < ids.size(); ++i)
    for (std::uint32_t k = ids[i - 1] + 1; k < ids[i]; ++k) lost.push_back(k);
  return lost;
}

json scan_json(const ScanStats& s) {
  json js = {{"scan_id", s.scan_id}, {"design_id", s.design_id}, {"samples", s.whole.samples},
             {"rms", axes_json(s.whole.rms)}, {"completed_after_s", s.wall_s}};
  if (s.design_id == 0) js["dominant_x_hz"] = s.dominant_x_hz;
  js["regions"] = json::array();
  for (const auto& r : s.regions)
    js["regions"].push_back({{"region", r.region}, {"samples", r.samples}, {"rms", axes_json(r.rms)}});
  return js;
}

json cascade_json(const net::AxisFiltersMsg& af) {
  json list = json::array();
  for (const auto& p : af.filters)
    list.push_back({{"kind", "peak"}, {"omega_rad_s", p.omega_rad_s}, {"rho", p.rho}, {"eta", p.eta}});
  // filter.json names the lead/lag section "lead" whichever way its phase turns (w_z > w_p: a lag).
  if (af.compensator)
    list.push_back({{"kind", "lead"}, {"w_z_rad_s", af.compensator->w_z_rad_s}, {"w_p_rad_s", af.compensator->w_p_rad_s}});
  return list;
}

// alpha after each stage of an axis' cascade (issue 20; the wire's AxisFilters.alpha_stages), as
// filter.json's cascade_design.<axis>.stages has them.
json stages_json(const net::AxisFiltersMsg& af) {
  json st = json::array();
  for (const auto& s : af.alpha_stages) st.push_back({{"what", s.what}, {"alpha", s.alpha}, {"sections", s.sections}});
  return st;
}

json filter_json(const net::FilterSetMsg& f) {
  json jf = {{"design_id", f.design_id}, {"designer", f.designer}, {"frf_id", f.frf_id}, {"based_on_scan", f.based_on_scan}};
  json ax = json::object();
  for (int a = 0; a < kNumAxes; ++a) {
    const auto& af = f.axes[a];
    json list = json::array();
    for (const auto& p : af.filters) list.push_back({{"omega_rad_s", p.omega_rad_s}, {"rho", p.rho}, {"eta", p.eta}});
    // The lead/lag after the peaks (issue 20), with the wire's kind; null without one.
    const json comp = af.compensator ? json{{"kind", to_string(af.compensator->kind)},
                                            {"w_z_rad_s", af.compensator->w_z_rad_s},
                                            {"w_p_rad_s", af.compensator->w_p_rad_s}}
                                     : json(nullptr);
    ax[axis_name(a)] = {{"filters", list},
                        {"compensator", comp},
                        {"alpha", af.alpha},
                        {"alpha_stages", stages_json(af)},
                        {"predicted_rms", {{"without", af.predicted_rms_without}, {"with", af.predicted_rms_with}}}};
  }
  jf["axes"] = ax;
  return jf;
}

json event_json(const EventRow& e) {
  return {{"t_s", e.wall_s},
          {"process", e.status.process},
          {"pid", e.status.pid},
          {"state", net::to_string(e.status.state)},
          {"event", net::to_string(e.status.event)},
          {"scan_id", e.status.scan_id},
          {"design_id", e.status.design_id},
          {"text", e.status.text}};
}

json changes_json(const std::vector<ScanStats>& scans) {
  json out = json::array();
  for (const auto& c : changes_of(scans)) {
    json jc = {{"from_design", c.from_design}, {"to_design", c.to_design}, {"scans_before", c.scans_before},
               {"scans_after", c.scans_after}, {"rms_before", axes_json(c.before)}, {"rms_after", axes_json(c.after)}};
    std::array<double, kNumAxes> pct{};
    for (int a = 0; a < kNumAxes; ++a) pct[a] = c.before[a] > 0.0 ? 100.0 * (c.after[a] - c.before[a]) / c.before[a] : 0.0;
    jc["change_pct"] = axes_json(pct);
    out.push_back(jc);
  }
  return out;
}

json rejected_samples_by_process(const MonitorData& d) { return rejected_samples_by_process(d.rejected_samples, d.events); }

json rejected_samples_by_process(const json& own, const std::vector<EventRow>& events) {
  json by = json::object();
  for (const auto& [topic, n] : own.items())
    if (n.get<std::uint64_t>() > 0) by["monitor"][topic] = n;
  const std::string head = "warning: ", mid = " received samples rejected; last: scantwin/";
  for (const auto& e : events) {
    const std::string& t = e.status.text;
    if (e.status.event != net::StatusEvent::samples_rejected || t.rfind(head, 0) != 0) continue;
    const std::size_t m = t.find(mid), colon = m == std::string::npos ? m : t.find(':', m + mid.size());
    if (colon == std::string::npos) continue;
    std::uint64_t n = 0;
    try {
      n = std::stoull(t.substr(head.size(), m - head.size()));
    } catch (const std::exception&) {
      continue;  // not our format: the event's text is still in "events"
    }
    json& slot = by[e.status.process][t.substr(m + mid.size(), colon - m - mid.size())];
    slot = std::max<std::uint64_t>(slot.is_number() ? slot.get<std::uint64_t>() : 0, n);
  }
  return by;
}

json report_json(const MonitorData& d) {
  json j;
  j["format"] = "scantwin monitor report v1";
  j["units"] = "RMS in count (1 count = 1 nm or 1 nrad), frequencies in Hz, omega in rad/s";
  j["frf"] = json::array();
  for (const auto& f : d.frfs) j["frf"].push_back({{"frf_id", f.first}, {"source", f.second}});
  j["scans"] = json::array();
  for (const auto& s : d.scans) j["scans"].push_back(scan_json(s));
  j["filters"] = json::array();
  for (const auto& [id, f] : d.filters) j["filters"].push_back(filter_json(f));
  j["changes"] = changes_json(d.scans);
  j["events"] = json::array();
  j["rejected"] = json::array();
  j["reverted"] = json::array();
  for (const auto& e : d.events) {
    const json je = event_json(e);
    j["events"].push_back(je);
    if (e.status.event == net::StatusEvent::filter_rejected) j["rejected"].push_back(je);
    if (e.status.event == net::StatusEvent::filter_reverted) j["reverted"].push_back(je);
  }
  j["stream"] = d.stream;
  j["rejected_samples"] = d.rejected_samples;
  j["rejected_samples_by_process"] = rejected_samples_by_process(d);
  j["timed_out"] = d.timed_out;
  // What the record lacks, in words (twin run prints them as INCOMPLETE).
  const std::vector<std::uint32_t> lost = lost_scans(d.scans);
  j["lost_scans"] = lost;
  j["monitor_starts"] = d.starts;
  json why = json::array();
  if (d.timed_out) why.push_back("the monitor timed out");
  if (!lost.empty()) {
    std::string ids;
    for (auto id : lost) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    why.push_back("scan(s) " + ids + " missing from the record (lost while the monitor or the twin was down)");
  }
  for (const auto& n : d.notes) why.push_back(n);
  j["complete"] = why.empty();
  j["incomplete"] = why;
  return j;
}

void write_report_files(const MonitorData& d, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path out_dir(dir);
  write_text(out_dir / "report.json", report_json(d).dump(2) + "\n");

  std::ostringstream s;
  s.precision(10);
  s << "# RMS tracking error per scan (region 0) and per region, count\n";
  s << "scan_id,design_id,region,samples,x,y,tz,z,tx,ty\n";
  for (const auto& sc : d.scans) {
    auto row = [&](const RmsRow& r) {
      s << sc.scan_id << ',' << sc.design_id << ',' << r.region << ',' << r.samples;
      for (double v : r.rms) s << ',' << v;
      s << '\n';
    };
    row(sc.whole);
    for (const auto& r : sc.regions) row(r);
  }
  write_text(out_dir / "rms_scans.csv", s.str());

  std::ostringstream b;
  b.precision(10);
  b << "# RMS before/after each filter change (pooled over the scans of each design), count; predicted: eq. 29 of the new design\n";
  b << "from_design,to_design,axis,before,after,change_pct,predicted_without,predicted_with\n";
  for (const auto& c : changes_of(d.scans)) {
    const auto it = d.filters.find(c.to_design);
    for (int a = 0; a < kNumAxes; ++a) {
      b << c.from_design << ',' << c.to_design << ',' << axis_name(a) << ',' << c.before[a] << ',' << c.after[a] << ','
        << (c.before[a] > 0.0 ? 100.0 * (c.after[a] - c.before[a]) / c.before[a] : 0.0) << ',';
      if (it != d.filters.end()) b << it->second.axes[a].predicted_rms_without << ',' << it->second.axes[a].predicted_rms_with;
      else b << ',';
      b << '\n';
    }
  }
  write_text(out_dir / "rms_before_after.csv", b.str());

  std::ostringstream f;
  f.precision(10);
  // One row per section of every axis' cascade, in series order: the peaks (kind "peak", omega, rho,
  // eta), then the compensator (kind "lead" or "lag", w_z, w_p); a peak's w_z, w_p and a
  // compensator's omega, rho, eta are empty (NaN in run.mat). The new columns are last: readers of
  // the older eleven keep working.
  f << "design_id,designer,based_on_scan,axis,index,omega_rad_s,rho,eta,alpha,predicted_without,predicted_with,kind,"
       "w_z_rad_s,w_p_rad_s\n";
  for (const auto& [id, fs] : d.filters)
    for (int a = 0; a < kNumAxes; ++a) {
      const net::AxisFiltersMsg& af = fs.axes[a];
      auto row_start = [&](std::size_t i) {
        f << id << ',' << csv_text(fs.designer) << ',' << fs.based_on_scan << ',' << axis_name(a) << ',' << i << ',';
      };
      auto row_figures = [&] { f << af.alpha << ',' << af.predicted_rms_without << ',' << af.predicted_rms_with << ','; };
      for (std::size_t i = 0; i < af.filters.size(); ++i) {
        const auto& p = af.filters[i];
        row_start(i);
        f << p.omega_rad_s << ',' << p.rho << ',' << p.eta << ',';
        row_figures();
        f << "peak,,\n";
      }
      if (const auto& c = af.compensator) {
        row_start(af.filters.size());
        f << ",,,";
        row_figures();
        f << to_string(c->kind) << ',' << c->w_z_rad_s << ',' << c->w_p_rad_s << '\n';
      }
    }
  write_text(out_dir / "filters.csv", f.str());

  std::ostringstream e, r;
  e.precision(6);
  e << "t_s,process,event,scan_id,design_id,text\n";
  r << "t_s,process,design_id,reason\n";
  for (const auto& ev : d.events) {
    e << ev.wall_s << ',' << csv_text(ev.status.process) << ',' << net::to_string(ev.status.event) << ','
      << ev.status.scan_id << ',' << ev.status.design_id << ',' << csv_text(ev.status.text) << '\n';
    if (ev.status.event == net::StatusEvent::filter_rejected)
      r << ev.wall_s << ',' << csv_text(ev.status.process) << ',' << ev.status.design_id << ',' << csv_text(ev.status.text)
        << '\n';
  }
  write_text(out_dir / "events.csv", e.str());
  write_text(out_dir / "rejected.csv", r.str());
  write_design_data(d, dir);
}

std::vector<std::string> write_design_data(const MonitorData& d, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path out_dir(dir);
  std::vector<std::string> written;
  const io::Metadata meta = {{"source", "received by the monitor over DDS"}};
  if (d.last_frf) {
    try {
      io::Metadata m = meta;
      m.emplace_back("frf_id", std::to_string(d.last_frf->frf_id));
      m.emplace_back("frf_source", d.last_frf->source);
      m.emplace_back("measured", d.last_frf->measured ? "true" : "false");
      io::write_plant_csv((out_dir / "plant.csv").string(), net::plant_from_message(*d.last_frf), m);
      io::write_controller_csv((out_dir / "controller.csv").string(), net::controller_from_message(*d.last_frf), m);
      written.insert(written.end(), {"plant.csv", "controller.csv"});
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s: the FRF %u was not written: %s\n", d.process_name.c_str(), d.last_frf->frf_id, e.what());
    }
  }
  auto scan_meta = [&](const net::CompletedScan& s) {
    io::Metadata m = meta;
    m.emplace_back("scan_id", std::to_string(s.scan_id));
    m.emplace_back("design_id", std::to_string(s.design_id));
    return m;
  };
  if (d.before_scan) {
    io::write_errors_csv((out_dir / "errors_before.csv").string(), d.before_scan->record, scan_meta(*d.before_scan));
    written.push_back("errors_before.csv");
  }
  if (d.after_scan) {
    io::write_errors_csv((out_dir / "errors_after.csv").string(), d.after_scan->record, scan_meta(*d.after_scan));
    written.push_back("errors_after.csv");
  }
  if (d.designed_scan) {
    io::write_errors_csv((out_dir / "errors_designed.csv").string(), d.designed_scan->record, scan_meta(*d.designed_scan));
    written.push_back("errors_designed.csv");
  }
  io::FilterResultFile out;
  const auto applied = d.after_scan ? d.filters.find(d.after_scan->design_id) : d.filters.end();
  if (applied != d.filters.end()) {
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
    // Every axis' whole cascade as the twin applied it (docs/data-formats.md filter.json "cascade"),
    // and each filtered axis' alpha and eq. 29 figures.
    // How each cascade was reached (alpha per stage, from the wire) as the designer's cascade_design:
    // the run's report shows it as the designer's report does.
    json cascade = json::object(), axes = json::object(), design = json::object();
    for (int a = 0; a < kNumAxes; ++a) {
      const net::AxisFiltersMsg& af = fs.axes[a];
      if (af.filters.empty() && !af.compensator) continue;
      cascade[axis_name(a)] = cascade_json(af);
      axes[axis_name(a)] = {{"feasible", true}, {"alpha", af.alpha}};
      if (!af.alpha_stages.empty())
        design[axis_name(a)] = {{"alpha_single", af.alpha_stages.front().alpha}, {"stages", stages_json(af)}};
    }
    out.extra["cascade"] = cascade;
    out.extra["axes"] = axes;
    if (!design.empty()) out.extra["cascade_design"] = design;
  } else {
    // No applied filter: the loop stayed as it was. Say why (the report shows the loop without filter).
    out.feasible = false;
    std::string failed, rejected;
    int n_rejected = 0;
    for (const auto& ev : d.events) {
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
    } else if (!d.filters.empty()) {
      out.extra["status"] = "NotApplied";
      out.extra["reason"] = "filter set " + std::to_string(d.filters.rbegin()->first) +
                            " was published but no scan with it completed before the run ended";
    } else {
      out.extra["status"] = "NoDesign";
      out.extra["reason"] = "no filter set was published during the run";
    }
  }
  io::write_filter_json((out_dir / "filter.json").string(), out);
  written.push_back("filter.json");
  return written;
}

// ---- the record file -----------------------------------------------------------------

RecordWriter::RecordWriter(const std::string& path, bool truncate) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot write the monitor's record: " + std::strerror(errno));
}

RecordWriter::~RecordWriter() {
  if (fd_ >= 0) ::close(fd_);
}

RecordWriter& RecordWriter::operator=(RecordWriter&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

void RecordWriter::append(const json& line) {
  // One write(2) per line: a process killed at any point leaves whole lines only (an O_APPEND
  // write to a regular file is not interrupted half-way by a signal); fdatasync for a power loss.
  const std::string text = line.dump() + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path_ + ": cannot append to the monitor's record: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  ::fdatasync(fd_);
}

namespace {

std::array<double, kNumAxes> axes_from_json(const json& j) {
  std::array<double, kNumAxes> v{};
  for (int a = 0; a < kNumAxes; ++a) v[a] = j.at(axis_name(a)).get<double>();
  return v;
}

ScanStats scan_from_json(const json& j) {
  ScanStats s;
  s.scan_id = j.at("scan_id").get<std::uint32_t>();
  s.design_id = j.at("design_id").get<std::uint32_t>();
  s.whole.samples = j.at("samples").get<std::uint64_t>();
  s.whole.rms = axes_from_json(j.at("rms"));
  s.wall_s = j.at("completed_after_s").get<double>();
  s.dominant_x_hz = j.value("dominant_x_hz", 0.0);
  for (const auto& r : j.at("regions")) {
    RmsRow row;
    row.region = r.at("region").get<std::uint32_t>();
    row.samples = r.at("samples").get<std::uint64_t>();
    row.rms = axes_from_json(r.at("rms"));
    s.regions.push_back(row);
  }
  return s;
}

net::FilterSetMsg filter_from_json(const json& j) {
  net::FilterSetMsg f;
  f.design_id = j.at("design_id").get<std::uint32_t>();
  f.designer = j.at("designer").get<std::string>();
  f.frf_id = j.at("frf_id").get<std::uint32_t>();
  f.based_on_scan = j.at("based_on_scan").get<std::uint32_t>();
  for (int a = 0; a < kNumAxes; ++a) {
    const json& ax = j.at("axes").at(axis_name(a));
    for (const auto& p : ax.at("filters"))
      f.axes[a].filters.push_back(PeakFilter{p.at("omega_rad_s").get<double>(), p.at("rho").get<double>(), p.at("eta").get<double>()});
    // Absent in records written before the compensator was recorded: no compensator.
    if (const auto c = ax.find("compensator"); c != ax.end() && !c->is_null()) {
      const std::string kind = c->at("kind").get<std::string>();
      if (kind != "lead" && kind != "lag") throw std::invalid_argument("unknown compensator kind '" + kind + "'");
      f.axes[a].compensator = LeadLag{kind == "lead" ? LeadLagKind::lead : LeadLagKind::lag,
                                      c->at("w_z_rad_s").get<double>(), c->at("w_p_rad_s").get<double>()};
    }
    f.axes[a].alpha = ax.at("alpha").get<double>();
    // Absent in records written before the stages were recorded: none.
    if (const auto st = ax.find("alpha_stages"); st != ax.end())
      for (const auto& s : *st)
        f.axes[a].alpha_stages.push_back(
            {s.at("what").get<std::string>(), s.at("sections").get<std::uint32_t>(), s.at("alpha").get<double>()});
    f.axes[a].predicted_rms_without = ax.at("predicted_rms").at("without").get<double>();
    f.axes[a].predicted_rms_with = ax.at("predicted_rms").at("with").get<double>();
  }
  return f;
}

template <class E>
E enum_from(const std::string& name, E last, const char* what) {
  for (std::uint32_t k = 0; k <= static_cast<std::uint32_t>(last); ++k)
    if (name == net::to_string(static_cast<E>(k))) return static_cast<E>(k);
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "'");
}

EventRow event_from_json(const json& j) {
  EventRow e;
  e.wall_s = j.at("t_s").get<double>();
  e.status.process = j.at("process").get<std::string>();
  e.status.pid = j.at("pid").get<std::uint32_t>();
  e.status.state = enum_from(j.at("state").get<std::string>(), net::ProcessState::failed, "process state");
  e.status.event = enum_from(j.at("event").get<std::string>(), net::kLastStatusEvent, "status event");
  e.status.scan_id = j.at("scan_id").get<std::uint32_t>();
  e.status.design_id = j.at("design_id").get<std::uint32_t>();
  e.status.text = j.at("text").get<std::string>();
  return e;
}

// The scan of DIR/NAME (errors_before.csv, errors_after.csv) with its ids from the metadata.
std::optional<net::CompletedScan> scan_file(const std::filesystem::path& p) {
  if (!std::filesystem::is_regular_file(p)) return std::nullopt;
  io::Metadata meta;
  net::CompletedScan s;
  s.record = io::read_errors_csv(p.string(), &meta);
  for (const auto& [k, v] : meta) {
    if (k == "scan_id") s.scan_id = static_cast<std::uint32_t>(std::stoul(v));
    if (k == "design_id") s.design_id = static_cast<std::uint32_t>(std::stoul(v));
  }
  return s;
}

}  // namespace

RecordContents read_record(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path path = fs::path(dir) / "record.jsonl";
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(path.string() + ":0: cannot open the monitor's record");
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);
  // A line without its newline is the torn end of a crashed write.
  f.clear();
  RecordContents rc;
  MonitorData& d = rc.data;
  d.starts = 0;
  json stream_sum = json::object(), stream_life = json::object();
  auto end_life = [&] {
    for (auto it = stream_life.begin(); it != stream_life.end(); ++it)
      stream_sum[it.key()] = stream_sum.value(it.key(), 0ull) + it.value().get<unsigned long long>();
    stream_life = json::object();
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const bool last = i + 1 == lines.size();
    json j;
    try {
      j = json::parse(lines[i]);
      const std::string type = j.at("type").get<std::string>();
      if (type == "start") {
        end_life();
        if (d.starts == 0) rc.first_epoch_s = j.at("epoch_s").get<double>();
        ++d.starts;
      } else if (type == "frf") {
        d.frfs.emplace_back(j.at("frf_id").get<std::uint32_t>(), j.at("source").get<std::string>());
      } else if (type == "filter") {
        const net::FilterSetMsg fs = filter_from_json(j);
        d.filters[fs.design_id] = fs;
      } else if (type == "event") {
        d.events.push_back(event_from_json(j));
      } else if (type == "scan") {
        d.scans.push_back(scan_from_json(j));
        stream_life = j.at("stream");
      } else {
        throw std::invalid_argument("unknown line type '" + type + "'");
      }
      rc.last_t_s = j.value("t_s", j.value("completed_after_s", rc.last_t_s));
    } catch (const std::exception& e) {
      if (last) {
        ++rc.skipped_lines;
        break;
      }
      throw std::invalid_argument(path.string() + ":" + std::to_string(i + 1) + ": malformed record line: " + e.what());
    }
  }
  end_life();
  d.stream = stream_sum;
  if (d.starts == 0) d.starts = 1;
  d.before_scan = scan_file(fs::path(dir) / "errors_before.csv");
  d.after_scan = scan_file(fs::path(dir) / "errors_after.csv");
  d.designed_scan = scan_file(fs::path(dir) / "errors_designed.csv");
  return rc;
}

bool rebuild_report_from_record(const std::string& dir, const std::string& why) {
  if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / "record.jsonl")) return false;
  RecordContents rc = read_record(dir);
  rc.data.notes.push_back("report rebuilt from the record: " + why);
  if (rc.skipped_lines > 0) rc.data.notes.push_back("the record's last line was torn and skipped");
  write_report_files(rc.data, dir);
  return true;
}

}  // namespace scantwin::monitor
