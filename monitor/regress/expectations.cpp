#include "monitor/regress/expectations.h"
#include "twin/format.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace scantwin::monitor {

using nlohmann::json;

namespace {
// The YAML names of the injections, in enum order (to_string and the parser).
const std::vector<std::string>& injection_names() {
  static const std::vector<std::string> names = {"none", "designer_sigkill", "rogue_filter"};
  return names;
}
}  // namespace

const char* to_string(Injection i) {
  const auto k = static_cast<std::size_t>(i);
  return k < injection_names().size() ? injection_names()[k].c_str() : "?";
}

namespace {

// One map of the expect block: every key must be consumed (finish()), every value typed.
class Strict {
 public:
  Strict(const YAML::Node& n, std::string path, const std::string& file) : n_(n), path_(std::move(path)), file_(file) {
    if (!n_.IsMap()) fail(n_, path_, "expected a map");
    std::set<std::string> seen;
    for (auto it = n_.begin(); it != n_.end(); ++it)
      if (!seen.insert(it->first.Scalar()).second) fail(it->first, key(it->first.Scalar()), "duplicate key");
  }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& k, const std::string& problem) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw ExpectError(file_ + ":" + std::to_string(line) + ": key '" + k + "': " + problem);
  }
  std::string key(const std::string& k) const { return path_ + "." + k; }
  YAML::Node get(const char* k) {
    used_.insert(k);
    return n_[k];
  }
  std::optional<double> number(const char* k, double lo, double hi) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    double x = 0.0;
    if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !std::isfinite(x)) fail(v, key(k), "expected a number");
    if (x < lo || x > hi) fail(v, key(k), "out of range [" + format_g(lo, 6) + ", " + format_g(hi, 6) + "]");
    return x;
  }
  std::optional<long long> integer(const char* k, long long lo, long long hi) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    long long x = 0;
    if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x)) fail(v, key(k), "expected an integer");
    if (x < lo || x > hi) fail(v, key(k), "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  std::optional<bool> boolean(const char* k) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    bool b = false;
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) fail(v, key(k), "expected true or false");
    return b;
  }
  std::optional<std::string> text(const char* k, const std::vector<std::string>& allowed = {}) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    if (!v.IsScalar()) fail(v, key(k), "expected a string");
    const std::string s = v.Scalar();
    if (!allowed.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& a : allowed) {
        ok = ok || a == s;
        list += (list.empty() ? "" : " | ") + a;
      }
      if (!ok) fail(v, key(k), "expected one of " + list);
    }
    return s;
  }
  std::optional<Strict> map(const char* k) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    return Strict(v, key(k), file_);
  }
  std::optional<std::vector<double>> numbers(const char* k, double lo, double hi) {
    YAML::Node v = get(k);
    if (!v) return std::nullopt;
    if (!v.IsSequence() || v.size() == 0) fail(v, key(k), "expected a non-empty list of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double x = 0.0;
      if (!v[i].IsScalar() || !YAML::convert<double>::decode(v[i], x) || !std::isfinite(x))
        fail(v[i], key(k), "expected a number at index " + std::to_string(i));
      if (x < lo || x > hi)
        fail(v[i], key(k), "value " + format_g(x, 6) + " out of range [" + format_g(lo, 6) + ", " + format_g(hi, 6) + "]");
      out.push_back(x);
    }
    return out;
  }
  void finish() const {
    for (auto it = n_.begin(); it != n_.end(); ++it)
      if (!used_.count(it->first.Scalar())) fail(it->first, key(it->first.Scalar()), "unknown key");
  }
  const YAML::Node& node() const { return n_; }

 private:
  YAML::Node n_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

Tolerance tolerance_map(Strict m, const char* value_key = "value") {
  Tolerance t;
  const auto v = m.number(value_key, 1e-3, 1e4);
  if (!v) m.fail(m.node(), m.key(value_key), "required value missing");
  t.value = *v;
  t.tolerance = m.number("tolerance", 0.0, 1.0).value_or(0.03);
  m.finish();
  return t;
}

// Per-axis lists of peak frequencies, {x: [6.54, 15.0], y: []}.
void peaks_map(Strict m, std::array<std::optional<std::vector<double>>, kNumAxes>& out) {
  for (auto it = m.node().begin(); it != m.node().end(); ++it) {
    const std::string ax = it->first.Scalar();
    const auto ai = axis_index(ax);
    if (!ai) m.fail(it->first, m.key(ax), "unknown key (axes: x y tz z tx ty)");
    if (!it->second.IsSequence()) m.fail(it->second, m.key(ax), "expected a list of frequencies in Hz ([] for none)");
    std::vector<double> hz;
    const YAML::Node list = it->second;
    for (const auto& v : list) {
      double x = 0.0;
      if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !std::isfinite(x) || x < 1e-3 || x > 1e4)
        m.fail(v, m.key(ax), "expected frequencies in Hz in [0.001, 10000]");
      hz.push_back(x);
    }
    out[*ai] = hz;
    m.get(ax.c_str());
  }
  m.finish();
}

// expect.cascade (issue 20): phases of the run, the designer's cascade events, the sets applied.
ScenarioExpectations::Cascade parse_cascade(Strict m, const std::string& file) {
  ScenarioExpectations::Cascade c;
  c.peak_tolerance = m.number("peak_tolerance", 0.0, 0.5).value_or(c.peak_tolerance);
  if (const YAML::Node ph = m.get("phases")) {
    if (!ph.IsSequence() || ph.size() == 0) m.fail(ph, m.key("phases"), "expected a non-empty list of phases");
    int last_to = 0;
    for (std::size_t i = 0; i < ph.size(); ++i) {
      Strict p(ph[i], m.key("phases[" + std::to_string(i) + "]"), file);
      ScenarioExpectations::Phase q;
      q.line = ph[i].Mark().line + 1;
      const auto sc = p.numbers("scans", 1, 1e6);
      if (!sc) p.fail(p.node(), p.key("scans"), "required value missing ([from, to], scan ids)");
      if (sc->size() != 2 || (*sc)[0] != std::floor((*sc)[0]) || (*sc)[1] != std::floor((*sc)[1]) || (*sc)[1] < (*sc)[0])
        p.fail(p.node()["scans"], p.key("scans"), "expected [from, to]: two scan ids, from <= to");
      q.from_scan = static_cast<int>((*sc)[0]);
      q.to_scan = static_cast<int>((*sc)[1]);
      if (q.from_scan <= last_to) p.fail(p.node()["scans"], p.key("scans"), "phases must not overlap and be in scan order");
      last_to = q.to_scan;
      if (auto pk = p.map("peaks_hz")) peaks_map(*pk, q.peaks_hz);
      if (auto r = p.map("rms")) {
        for (auto it = r->node().begin(); it != r->node().end(); ++it) {
          const std::string ax = it->first.Scalar();
          const auto ai = axis_index(ax);
          if (!ai) r->fail(it->first, r->key(ax), "unknown key (axes: x y tz z tx ty)");
          Strict b(it->second, r->key(ax), file);
          q.max_rms[*ai] = b.number("max", 0.0, 1e9);
          q.min_rms[*ai] = b.number("min", 0.0, 1e9);
          b.finish();
          r->get(ax.c_str());
        }
        r->finish();
      }
      p.finish();
      c.phases.push_back(q);
    }
  }
  if (auto ev = m.map("events")) {
    auto bound = [&](const char* k, const char* which) -> std::optional<int> {
      auto b = ev->map(k);
      if (!b) return std::nullopt;
      const auto v = b->integer(which, 0, 1000);
      if (!v) b->fail(b->node(), b->key(which), "required value missing");
      b->finish();
      return static_cast<int>(*v);
    };
    c.added_min = bound("added", "min");
    c.removed_min = bound("removed", "min");
    c.redesigned_max = bound("redesigned", "max");
    ev->finish();
  }
  if (auto a = m.integer("max_applied_sets", 1, 1000)) c.max_applied_sets = static_cast<int>(*a);
  m.finish();
  return c;
}

}  // namespace

ScenarioSpec parse_scenario_spec(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ExpectError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ExpectError(file + ":1: key '(top level)': expected a map");
  ScenarioSpec s;
  s.file = file;
  s.name = root["name"] && root["name"].IsScalar() ? root["name"].Scalar() : "";
  if (const YAML::Node d = root["design"]) {
    if (!d.IsMap()) throw ExpectError(file + ":" + std::to_string(d.Mark().line + 1) + ": key 'design': expected a map");
    s.design_line = d.Mark().line + 1;
    for (auto it = d.begin(); it != d.end(); ++it) s.design_key_lines.emplace_back(it->first.Scalar(), it->first.Mark().line + 1);
    YAML::Emitter em;
    em << d;
    s.design_yaml = std::string(em.c_str()) + "\n";
  }
  const YAML::Node en = root["expect"];
  if (!en) return s;
  Strict e(en, "expect", file);
  ScenarioExpectations& x = s.expect;
  if (auto r = e.map("run")) {
    x.run.scans = static_cast<int>(r->integer("scans", 1, 1000).value_or(x.run.scans));
    x.run.after_filter = static_cast<int>(r->integer("after_filter", 0, 1000).value_or(x.run.after_filter));
    if (x.run.after_filter > x.run.scans) r->fail(r->node(), r->key("after_filter"), "must be <= scans");
    x.run.timeout_s = r->number("timeout_s", 1.0, 3600.0).value_or(x.run.timeout_s);
    if (auto sp = r->text("speed")) {
      char* end = nullptr;
      const double v = std::strtod(sp->c_str(), &end);
      if (*sp != "max" && (end == sp->c_str() || *end != '\0' || !(v > 0.0)))
        r->fail(r->node()["speed"], r->key("speed"), "expected 'max' or a positive number");
      x.run.speed = *sp;
    }
    x.run.repeat_disturbance = r->boolean("repeat_disturbance").value_or(false);
    if (auto in = r->text("inject", injection_names())) {
      const auto& names = injection_names();
      x.run.inject = static_cast<Injection>(std::find(names.begin(), names.end(), *in) - names.begin());
    }
    r->finish();
  }
  x.feasible = e.boolean("feasible");
  x.filter_applied = e.boolean("filter_applied");
  x.margins_held = e.boolean("margins_held");
  x.single_design = e.boolean("single_design");
  if (auto m = e.map("filter_hz")) x.filter_hz = tolerance_map(*m);
  if (auto m = e.map("dominant_hz")) x.dominant_hz = tolerance_map(*m);
  x.filter_near_dominant = e.number("filter_near_dominant", 0.0, 1.0);
  if (auto m = e.map("region_peaks_hz")) {
    x.region_peaks_hz = m->numbers("values", 1e-3, 1e4);
    if (!x.region_peaks_hz) m->fail(m->node(), m->key("values"), "required value missing");
    x.region_peaks_tolerance = m->number("tolerance", 0.0, 1.0).value_or(0.03);
    m->finish();
  }
  if (auto m = e.map("rms")) {
    for (auto it = m->node().begin(); it != m->node().end(); ++it) {
      const std::string ax = it->first.Scalar();
      const auto ai = axis_index(ax);
      if (!ai) m->fail(it->first, m->key(ax), "unknown key (axes: x y tz z tx ty)");
      Strict b(it->second, m->key(ax), file);
      AxisRmsBounds& r = x.rms[*ai];
      r.max_ratio = b.number("max_ratio", 0.0, 100.0);
      r.min_ratio = b.number("min_ratio", 0.0, 100.0);
      r.max_after = b.number("max_after", 0.0, 1e9);
      r.min_before = b.number("min_before", 0.0, 1e9);
      r.max_before = b.number("max_before", 0.0, 1e9);
      b.finish();
      m->get(ax.c_str());
    }
    m->finish();
  }
  x.prediction_tolerance = e.number("prediction_tolerance", 0.0, 10.0);
  x.binding = e.text("binding", {"circle", "gershgorin"});
  if (auto m = e.map("rejected")) {
    RejectedBounds r;
    r.min = static_cast<int>(m->integer("min", 0, 1000).value_or(0));
    if (auto mx = m->integer("max", 0, 1000)) r.max = static_cast<int>(*mx);
    if (r.max && *r.max < r.min) m->fail(m->node(), m->key("max"), "must be >= min");
    r.reason = m->text("reason").value_or("");
    m->finish();
    x.rejected = r;
  }
  x.samples_lost = e.integer("samples_lost", 0, 1000000000);
  if (auto d = e.integer("designer_restarts", 0, 100)) x.designer_restarts = static_cast<int>(*d);
  if (auto m = e.map("redesign")) {
    ScenarioExpectations::Redesign r;
    if (auto a = m->map("applied_designs")) {
      const auto mn = a->integer("min", 1, 1000);
      if (!mn) a->fail(a->node(), a->key("min"), "required value missing");
      r.min_applied_designs = static_cast<int>(*mn);
      a->finish();
    }
    if (auto t = m->map("last_filter_hz")) r.last_filter_hz = tolerance_map(*t);
    if (auto v = m->map("x_vs_scan")) {
      const auto sc = v->integer("scan", 1, 1000000);
      const auto mr = v->number("max_ratio", 0.0, 100.0);
      if (!sc) v->fail(v->node(), v->key("scan"), "required value missing");
      if (!mr) v->fail(v->node(), v->key("max_ratio"), "required value missing");
      r.reference_scan = static_cast<int>(*sc);
      r.max_ratio_vs_scan = *mr;
      v->finish();
    }
    m->finish();
    x.redesign = r;
  }
  if (auto m = e.map("cascade")) x.cascade = parse_cascade(*m, file);
  e.finish();
  return s;
}

ScenarioSpec load_scenario_spec(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ExpectError(path + ":0: cannot open the scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario_spec(ss.str(), path);
}

// ---- facts ----

void facts_from_report(const json& r, RunFacts& f) {
  f.have_report = true;
  f.scans = 0;
  f.scan_designs.clear();
  f.scan_ids.clear();
  f.scan_rms_x.clear();
  f.scan_samples.clear();
  for (const auto& s : r.value("scans", json::array())) {
    ++f.scans;
    f.scan_designs.push_back(s.value("design_id", 0u));
    f.scan_ids.push_back(s.value("scan_id", 0u));
    f.scan_rms_x.push_back(s.contains("rms") ? s["rms"].value("x", 0.0) : 0.0);
    f.scan_samples.push_back(s.value("samples", 0.0));
    if (f.dominant_x_hz == 0.0 && s.value("design_id", 1u) == 0u && s.contains("dominant_x_hz"))
      f.dominant_x_hz = s["dominant_x_hz"].get<double>();
  }
  for (const auto& c : r.value("changes", json::array())) {
    if (c.value("from_design", 1u) != 0u || c.value("to_design", 0u) == 0u) continue;
    f.changed = true;
    f.applied_design = c["to_design"].get<unsigned>();
    for (int a = 0; a < kNumAxes; ++a) {
      f.rms_before[a] = c["rms_before"][axis_name(a)].get<double>();
      f.rms_after[a] = c["rms_after"][axis_name(a)].get<double>();
    }
    break;
  }
  // The x filter and its eq. 29 prediction: of the applied set (another participant's set may be
  // on the topic too); without an applied set the designer's log gives them (facts_from_logs).
  for (const auto& fs : r.value("filters", json::array())) {
    if (!f.changed || fs.value("design_id", 0u) != f.applied_design || !fs.contains("axes")) continue;
    const auto& ax = fs["axes"]["x"];
    if (!ax.contains("filters") || ax["filters"].empty()) continue;
    f.filter_hz = ax["filters"][0]["omega_rad_s"].get<double>() / (2 * M_PI);
    const double p = ax["predicted_rms"].value("with", 0.0);
    if (p > 0.0) f.predicted_x_with = p;
    const unsigned based_on = fs.value("based_on_scan", 0u);
    for (const auto& s : r.value("scans", json::array()))
      if (s.value("scan_id", 0u) == based_on && s.value("design_id", 1u) == 0u && s.contains("dominant_x_hz"))
        f.design_scan_dominant_x_hz = s["dominant_x_hz"].get<double>();
  }
  unsigned last = 0;
  for (unsigned d : f.scan_designs)
    if (d != 0) last = d;
  for (const auto& fs : r.value("filters", json::array()))
    if (last != 0 && fs.value("design_id", 0u) == last && fs.contains("axes") && fs["axes"]["x"].contains("filters") &&
        !fs["axes"]["x"]["filters"].empty())
      f.last_filter_hz = fs["axes"]["x"]["filters"][0]["omega_rad_s"].get<double>() / (2 * M_PI);
  // Issue 20: every axis per scan, the peaks of every set.
  f.scan_rms.clear();
  f.set_peaks_hz.clear();
  for (const auto& s : r.value("scans", json::array())) {
    std::array<double, kNumAxes> rms{};
    for (int a = 0; a < kNumAxes; ++a) rms[a] = s.contains("rms") ? s["rms"].value(axis_name(a), 0.0) : 0.0;
    f.scan_rms.push_back(rms);
  }
  for (const auto& fs : r.value("filters", json::array())) {
    if (!fs.contains("axes")) continue;
    auto& peaks = f.set_peaks_hz[fs.value("design_id", 0u)];
    for (int a = 0; a < kNumAxes; ++a)
      if (fs["axes"].contains(axis_name(a)))
        for (const auto& p : fs["axes"][axis_name(a)].value("filters", json::array()))
          peaks[a].push_back(p.value("omega_rad_s", 0.0) / (2 * M_PI));
  }
  if (r.contains("stream")) {
    f.sequence_gaps = r["stream"].value("sequence_gaps", 0ll);
    f.lost_samples = r["stream"].value("reader_lost_samples", 0ll);
  }
}

void facts_from_logs(const std::string& designer_log, const std::string& stage_sim_log, RunFacts& f) {
  // designer: "designer: published filter set N from scan M (...): SUMMARY"  /  "designer: design from
  // scan M failed: REASON". Every published set counts, whatever its summary names: a design's
  // "x: omega W rad/s (F Hz), ..., predicted RMS A -> B count;" (filter_hz and predicted_x_with come from
  // the first one that names x), a grown or shrunk cascade's "x: cascade ..." or one that changes only y.
  static const std::regex pub_x(R"((?:^|; )x: omega [0-9.eE+-]+ rad/s \(([0-9.eE+-]+) Hz\)([^;]*predicted RMS [0-9.eE+-]+ -> ([0-9.eE+-]+) count)?)");  // [^;]: x's own part
  static const std::regex published(R"(^designer: published filter set \d+ from scan \d+ )");
  static const std::regex failed(R"(^designer: design from scan \d+ failed: (.*)$)");
  static const std::regex rej(R"(^stage_sim: rejected (.*)$)");
  std::istringstream d(designer_log);
  std::string line;
  f.designs_published = 0;
  f.designs_failed = 0;
  f.design_failures.clear();
  f.designer_frf_receptions = 0;
  f.designer_restarts = 0;
  f.cascade_added = f.cascade_removed = f.cascade_redesigned = 0;
  while (std::getline(d, line)) {
    std::smatch m;
    if (line.rfind("designer: published filter set ", 0) == 0) {  // issue 20's cascade events (designer/node)
      // (a whole redesign that won says what the grown cascade would have been too: not counted)
      const bool whole = line.find("whole cascade designed again") != std::string::npos;
      f.cascade_redesigned += whole;
      f.cascade_added += !whole && line.find("added a peak at") != std::string::npos;
      f.cascade_removed += !whole && line.find("removed the peak at") != std::string::npos;
    }
    if (std::regex_search(line, m, published)) {
      ++f.designs_published;
      // The summary follows the status text's last "): " (the why-part in parentheses before it may
      // quote another set's "(not ours; ...): "); its "x: omega" starts it or follows "; " (not "tx: omega").
      const std::size_t head = line.rfind("): ");
      const std::string summary = head == std::string::npos ? std::string() : line.substr(head + 3);
      if (std::regex_search(summary, m, pub_x)) {
        if (!f.filter_hz) f.filter_hz = std::stod(m[1]);
        if (!f.predicted_x_with && m[3].matched) f.predicted_x_with = std::stod(m[3]);
      }
    } else if (std::regex_search(line, m, failed)) {
      ++f.designs_failed;
      f.design_failures.push_back(m[1]);
    } else if (line.rfind("designer: received FRF", 0) == 0) {
      ++f.designer_frf_receptions;
    } else if (line.rfind("regress supervisor: designer restarted", 0) == 0) {
      ++f.designer_restarts;
    }
  }
  std::istringstream s(stage_sim_log);
  f.rejected = 0;
  f.rejections.clear();
  while (std::getline(s, line)) {
    std::smatch m;
    if (std::regex_search(line, m, rej)) {
      ++f.rejected;
      f.rejections.push_back(m[1]);
    }
  }
}

// ---- evaluation ----

namespace {

std::string hz(double a) { return format_c("%.3f", a) + " Hz"; }
bool within(double v, const Tolerance& t) { return std::abs(v - t.value) <= t.tolerance * t.value; }

// Appends one check (passed, text) to a list.
struct AddCheck {
  std::vector<CheckResult>& out;
  void operator()(bool ok, std::string text) const { out.push_back({std::move(text), ok}); }
};

// The run itself, always: it completed, saw its scans, lost no chunks.
void check_run(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  // Always: the run completed and the report exists.
  add(f.launcher_status == 0 && f.have_report,
      "run completed (launcher status " + std::to_string(f.launcher_status) + (f.have_report ? "" : ", no report") +
          (f.launcher_failure.empty() ? "" : ": " + f.launcher_failure) + ")");
  if (f.scans < e.run.scans) add(false, std::to_string(f.scans) + " scans seen, " + std::to_string(e.run.scans) + " expected");
  const long long lost = f.sequence_gaps + f.lost_samples;
  const long long max_lost = e.samples_lost.value_or(0);
  add(lost <= max_lost, "error chunks lost: " + std::to_string(f.sequence_gaps) + " sequence gaps + " +
                            std::to_string(f.lost_samples) + " lost samples (<= " + std::to_string(max_lost) + ")");
}

// What was designed and applied, and at which frequency.
void check_design(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  if (e.feasible) {
    if (*e.feasible)
      add(f.designs_published >= 1 && f.designs_failed == 0,
          "design feasible: " + std::to_string(f.designs_published) + " filter set(s) published, " +
              std::to_string(f.designs_failed) + " failed");
    else
      add(f.designs_published == 0 && f.designs_failed >= 1,
          "design infeasible: " + std::to_string(f.designs_failed) + " reported infeasible, " +
              std::to_string(f.designs_published) + " published" +
              (f.design_failures.empty() ? "" : " (" + f.design_failures.front().substr(0, 160) + ")"));
  }
  if (e.filter_applied) {
    bool any = false;
    for (unsigned d : f.scan_designs) any = any || d != 0;
    if (*e.filter_applied)
      add(f.changed && any, "filter applied by the twin" + (f.changed ? " (design " + std::to_string(f.applied_design) + ")" : std::string()));
    else
      add(!any && !f.changed, "loop unchanged: every scan ran without a filter (" + std::to_string(f.scans) + " scans)");
  }
  if (e.filter_hz) {
    if (!f.filter_hz)
      add(false, "x filter frequency: no filter designed");
    else
      add(within(*f.filter_hz, *e.filter_hz), "x filter at " + hz(*f.filter_hz) + ", expected " + hz(e.filter_hz->value) +
                                                  " +- " + format_c("%.1f", 100 * e.filter_hz->tolerance) + " %");
  }
  if (e.dominant_hz)
    add(f.dominant_x_hz > 0 && within(f.dominant_x_hz, *e.dominant_hz),
        "dominant x error frequency " + hz(f.dominant_x_hz) + ", expected " + hz(e.dominant_hz->value) + " +- " +
            format_c("%.1f", 100 * e.dominant_hz->tolerance) + " %");
  if (e.filter_near_dominant) {
    // The design saw one scan: the filter is compared with that scan's leading line.
    const double fd = f.design_scan_dominant_x_hz > 0 ? f.design_scan_dominant_x_hz : f.dominant_x_hz;
    const bool ok = f.filter_hz && fd > 0 && std::abs(*f.filter_hz - fd) <= *e.filter_near_dominant * fd;
    add(ok, "x filter " + (f.filter_hz ? hz(*f.filter_hz) : std::string("(none)")) + " within " +
                format_c("%.0f", 100 * *e.filter_near_dominant) + " % of the dominant x frequency " + hz(fd) +
                (f.design_scan_dominant_x_hz > 0 ? " (of the scan designed from)" : ""));
  }
  if (e.region_peaks_hz) {
    const auto& want = *e.region_peaks_hz;
    bool ok = f.region_peaks_hz.size() == want.size();
    std::string got;
    for (std::size_t i = 0; i < f.region_peaks_hz.size(); ++i) {
      got += (i ? ", " : "") + format_c("%.2f", f.region_peaks_hz[i]);
      ok = ok && i < want.size() && std::abs(f.region_peaks_hz[i] - want[i]) <= e.region_peaks_tolerance * want[i];
    }
    std::string exp;
    for (std::size_t i = 0; i < want.size(); ++i) exp += (i ? ", " : "") + format_c("%.2f", want[i]);
    add(ok, "x peak per region [" + got + "] Hz, expected [" + exp + "] +- " + format_c("%.0f", 100 * e.region_peaks_tolerance) + " %");
  }
}

// The per-axis RMS bounds at the first filter change.
void check_rms(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  for (int a = 0; a < kNumAxes; ++a) {
    const AxisRmsBounds& b = e.rms[a];
    const std::string n = axis_name(a);
    if (!(b.max_ratio || b.min_ratio || b.max_after || b.min_before || b.max_before)) continue;
    if (!f.changed && (b.max_ratio || b.min_ratio || b.max_after)) {
      add(false, n + " RMS after the filter: no filter change seen");
      continue;
    }
    const double be = f.rms_before[a], af = f.rms_after[a];
    if (b.max_ratio)
      add(be > 0 && af / be <= *b.max_ratio, n + " RMS " + format_c("%.3f", be) + " -> " + format_c("%.3f", af) + " count (ratio " +
                                                 format_c("%.3f", be > 0 ? af / be : NAN) + " <= " + format_c("%.3f", *b.max_ratio) + ")");
    if (b.min_ratio)
      add(be > 0 && af / be >= *b.min_ratio, n + " RMS " + format_c("%.3f", be) + " -> " + format_c("%.3f", af) + " count (ratio " +
                                                 format_c("%.3f", be > 0 ? af / be : NAN) + " >= " + format_c("%.3f", *b.min_ratio) + ")");
    if (b.max_after) add(af <= *b.max_after, n + " RMS after " + format_c("%.3f", af) + " <= " + format_c("%.3f", *b.max_after) + " count");
    if (b.min_before) add(be >= *b.min_before, n + " RMS before " + format_c("%.3f", be) + " >= " + format_c("%.3f", *b.min_before) + " count");
    if (b.max_before) add(be <= *b.max_before, n + " RMS before " + format_c("%.3f", be) + " <= " + format_c("%.3f", *b.max_before) + " count");
  }
}

// eq. 29's prediction, and eqs. 20 / 21 at the applied set on the twin's FRF (every filtered axis'
// whole cascade as the twin realizes it, the worst over the axes: regress.cpp constraint_facts).
void check_prediction_and_constraints(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  if (e.prediction_tolerance) {
    if (!f.changed || !f.predicted_x_with || *f.predicted_x_with <= 0)
      add(false, "x RMS vs eq. 29 prediction: no applied filter or no prediction");
    else {
      const double dev = (f.rms_after[0] - *f.predicted_x_with) / *f.predicted_x_with;
      add(std::abs(dev) <= *e.prediction_tolerance, "x RMS after " + format_c("%.3f", f.rms_after[0]) + " vs eq. 29 " +
                                                       format_c("%.3f", *f.predicted_x_with) + ": " + format_c("%+.1f", 100 * dev) +
                                                       " % (<= " + format_c("%.0f", 100 * *e.prediction_tolerance) + " %)");
    }
  }
  if (e.binding || e.margins_held) {
    if (!f.circle_worst || !f.gershgorin_worst) {
      add(false, "constraint check at the applied filter set: no filter or no FRF observed");
    } else {
      const double c = *f.circle_worst, g = *f.gershgorin_worst;
      const std::string fig = "eq. 20 circle g_max " + format_c("%.2e", c) + ", eq. 21 Gershgorin g_max " + format_c("%.2e", g);
      if (e.margins_held)
        add(c <= 1e-3 && g <= 1e-3, "margins held at the applied filter set, every axis' whole cascade as the twin realizes it (" +
                                        fig + ", <= 1e-3)");
      if (e.binding) {
        // Binding: the larger of the two, and active within 1 % (normalized g >= -0.01).
        const std::string b = c >= g ? "circle" : "gershgorin";
        const double gb = c >= g ? c : g;
        add(b == *e.binding && gb >= -0.01,
            "binding constraint " + b + (gb >= -0.01 ? "" : " (not active: g < -0.01)") + " (" + fig + "), expected " +
                *e.binding);
      }
    }
  }
}

// Rejected sets, one design per run, designer restarts.
void check_supervision(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  if (e.rejected) {
    const RejectedBounds& r = *e.rejected;
    bool ok = f.rejected >= r.min && (!r.max || f.rejected <= *r.max);
    for (const auto& why : f.rejections) ok = ok && (r.reason.empty() || why.find(r.reason) != std::string::npos);
    std::string first = f.rejections.empty() ? "" : ": " + f.rejections.front().substr(0, 160);
    add(ok, std::to_string(f.rejected) + " filter set(s) rejected by the twin (expected " + std::to_string(r.min) + ".." +
                (r.max ? std::to_string(*r.max) : std::string("any")) +
                (r.reason.empty() ? "" : ", reason containing '" + r.reason + "'") + ")" + first);
  }
  if (e.single_design) {
    unsigned first = 0;
    bool ok = true;
    for (unsigned d : f.scan_designs) {
      if (first == 0) first = d;
      else ok = ok && d == first;
    }
    add(ok && first != 0, "every scan after the first filter ran with design " + std::to_string(first));
  }
  if (e.designer_restarts)
    add(f.designer_restarts == *e.designer_restarts && f.designer_frf_receptions >= f.designer_restarts + 1,
        "designer restarted " + std::to_string(f.designer_restarts) + " time(s) after SIGKILL (expected " +
            std::to_string(*e.designer_restarts) + "), FRF received " + std::to_string(f.designer_frf_receptions) +
            " time(s) (>= restarts + 1)");
}

// A redesign after the disturbance changed.
void check_redesign(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  if (e.redesign) {
    const auto& rd = *e.redesign;
    std::set<unsigned> applied;
    for (unsigned d : f.scan_designs)
      if (d != 0) applied.insert(d);
    unsigned last = 0;
    for (unsigned d : f.scan_designs)
      if (d != 0) last = d;
    if (rd.min_applied_designs)
      add(static_cast<int>(applied.size()) >= *rd.min_applied_designs,
          std::to_string(applied.size()) + " filter set(s) applied during the run (>= " +
              std::to_string(*rd.min_applied_designs) + ")");
    if (rd.last_filter_hz) {
      if (!f.last_filter_hz)
        add(false, "x filter of the last applied set: none");
      else
        add(within(*f.last_filter_hz, *rd.last_filter_hz),
            "x filter of the last applied set (" + std::to_string(last) + ") at " + hz(*f.last_filter_hz) + ", expected " +
                hz(rd.last_filter_hz->value) + " +- " + format_c("%.1f", 100 * rd.last_filter_hz->tolerance) + " %");
    }
    if (rd.reference_scan > 0) {
      double ref = -1.0, ss = 0.0, n = 0.0;
      int with_last = 0;
      for (std::size_t i = 0; i < f.scan_ids.size() && i < f.scan_rms_x.size() && i < f.scan_samples.size(); ++i) {
        if (f.scan_ids[i] == static_cast<unsigned>(rd.reference_scan)) ref = f.scan_rms_x[i];
        if (last != 0 && f.scan_designs[i] == last && f.scan_ids[i] > static_cast<unsigned>(rd.reference_scan)) {
          ss += f.scan_rms_x[i] * f.scan_rms_x[i] * f.scan_samples[i];
          n += f.scan_samples[i];
          ++with_last;
        }
      }
      const double after = n > 0 ? std::sqrt(ss / n) : NAN;
      add(ref > 0 && n > 0 && after / ref <= rd.max_ratio_vs_scan,
          "x RMS with the last set " + std::to_string(last) + " (" + std::to_string(with_last) + " scan(s)) " +
              format_c("%.3f", after) + " vs scan " + std::to_string(rd.reference_scan) + " " + format_c("%.3f", ref) +
              " count (ratio " + format_c("%.3f", ref > 0 ? after / ref : NAN) + " <= " + format_c("%.3f", rd.max_ratio_vs_scan) +
              ")");
    }
  }
}

// The scans of a phase that ran the set of its last scan (indices into the facts' scan lists).
struct PhaseScans {
  bool any = false;  // the run has scans in the phase
  unsigned set = 0;  // design id of its last scan
  std::vector<std::size_t> idx;
};
PhaseScans phase_scans(const ScenarioExpectations::Phase& p, const RunFacts& f) {
  PhaseScans out;
  const std::size_t n = std::min(f.scan_ids.size(), f.scan_designs.size());
  auto in = [&](std::size_t i) { return f.scan_ids[i] >= static_cast<unsigned>(p.from_scan) && f.scan_ids[i] <= static_cast<unsigned>(p.to_scan); };
  for (std::size_t i = 0; i < n; ++i)
    if (in(i)) {
      out.any = true;
      out.set = f.scan_designs[i];
    }
  for (std::size_t i = 0; i < n; ++i)
    if (in(i) && f.scan_designs[i] == out.set) out.idx.push_back(i);
  return out;
}
// RMS of axis a pooled over the scans idx (weights: samples), count.
double pooled_axis_rms(const RunFacts& f, const std::vector<std::size_t>& idx, int a) {
  double ss = 0.0, n = 0.0;
  for (std::size_t i : idx)
    if (i < f.scan_rms.size() && i < f.scan_samples.size()) {
      ss += f.scan_rms[i][a] * f.scan_rms[i][a] * f.scan_samples[i];
      n += f.scan_samples[i];
    }
  return n > 0 ? std::sqrt(ss / n) : NAN;
}
bool phase_names_axis(const ScenarioExpectations::Phase& p, int a) {
  return p.peaks_hz[a] || p.max_rms[a] || p.min_rms[a];
}
std::string hz_list(std::vector<double> v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_c("%.3f", x);
  return "[" + s + "]";
}

// Issue 20: the cascade grew and shrank as the phases say, by the designer's own events.
void check_cascade(const ScenarioExpectations& e, const RunFacts& f, const AddCheck& add) {
  if (!e.cascade) return;
  const auto& c = *e.cascade;
  for (std::size_t i = 0; i < c.phases.size(); ++i) {
    const auto& p = c.phases[i];
    const std::string name = "phase " + std::to_string(i + 1) + " (scans " + std::to_string(p.from_scan) + ".." +
                             std::to_string(p.to_scan) + ")";
    const PhaseScans ps = phase_scans(p, f);
    if (!ps.any) {
      add(false, name + ": no scans");
      continue;
    }
    const std::string on = "set " + std::to_string(ps.set) + " (" + std::to_string(ps.idx.size()) + " scan(s))";
    for (int a = 0; a < kNumAxes; ++a) {
      const std::string ax = axis_name(a);
      if (p.peaks_hz[a]) {
        std::vector<double> want = *p.peaks_hz[a], got;
        if (ps.set != 0) {
          const auto it = f.set_peaks_hz.find(ps.set);
          if (it != f.set_peaks_hz.end()) got = it->second[a];
        }
        std::sort(want.begin(), want.end());
        std::sort(got.begin(), got.end());
        bool ok = got.size() == want.size();
        for (std::size_t k = 0; ok && k < got.size(); ++k) ok = std::abs(got[k] - want[k]) <= c.peak_tolerance * want[k];
        add(ok, name + ": " + ax + " peak filters of " + on + " at " + hz_list(got) + " Hz, expected " + hz_list(want) +
                    " +- " + format_c("%.0f", 100 * c.peak_tolerance) + " %");
      }
      const double rms = pooled_axis_rms(f, ps.idx, a);
      if (p.max_rms[a])
        add(rms <= *p.max_rms[a], name + ": " + ax + " RMS with " + on + " " + format_c("%.3f", rms) + " <= " +
                                      format_c("%.3f", *p.max_rms[a]) + " count");
      if (p.min_rms[a])
        add(rms >= *p.min_rms[a], name + ": " + ax + " RMS with " + on + " " + format_c("%.3f", rms) + " >= " +
                                      format_c("%.3f", *p.min_rms[a]) + " count");
    }
  }
  if (c.added_min)
    add(f.cascade_added >= *c.added_min, "designer added a peak with the running filters in the loop " +
                                             std::to_string(f.cascade_added) + " time(s) (>= " + std::to_string(*c.added_min) + ")");
  if (c.removed_min)
    add(f.cascade_removed >= *c.removed_min, "designer removed a peak whose line was gone " + std::to_string(f.cascade_removed) +
                                                 " time(s) (>= " + std::to_string(*c.removed_min) + ")");
  if (c.redesigned_max)
    add(f.cascade_redesigned <= *c.redesigned_max, "designer replaced the running cascade by a whole redesign " +
                                                       std::to_string(f.cascade_redesigned) + " time(s) (<= " +
                                                       std::to_string(*c.redesigned_max) + ")");
  if (c.max_applied_sets) {
    std::set<unsigned> applied;
    for (unsigned d : f.scan_designs)
      if (d != 0) applied.insert(d);
    add(static_cast<int>(applied.size()) <= *c.max_applied_sets,
        std::to_string(applied.size()) + " filter set(s) applied during the run (<= " + std::to_string(*c.max_applied_sets) +
            ": no swapping back and forth)");
  }
}

}  // namespace

void phase_facts(const ScenarioExpectations& e, RunFacts& f) {
  f.phase_figures.clear();
  f.x_after_golden = !(e.cascade && !e.cascade->phases.empty());
  if (!e.cascade) return;
  for (std::size_t i = 0; i < e.cascade->phases.size(); ++i) {
    const auto& p = e.cascade->phases[i];
    const PhaseScans ps = phase_scans(p, f);
    if (ps.idx.empty()) continue;
    for (int a = 0; a < kNumAxes; ++a)
      if (phase_names_axis(p, a))
        f.phase_figures.emplace_back("phase" + std::to_string(i + 1) + "_" + axis_name(a) + "_rms",
                                     pooled_axis_rms(f, ps.idx, a));
  }
}

std::vector<CheckResult> evaluate(const ScenarioExpectations& e, const RunFacts& f) {
  std::vector<CheckResult> out;
  const AddCheck add{out};
  check_run(e, f, add);
  check_design(e, f, add);
  check_rms(e, f, add);
  check_prediction_and_constraints(e, f, add);
  check_supervision(e, f, add);
  check_redesign(e, f, add);
  check_cascade(e, f, add);
  return out;
}

namespace {
std::optional<double> golden_value(const RunFacts& f, const std::string& key) {
  if (key == "x_before" && f.changed) return f.rms_before[0];
  if (key == "x_after" && f.changed && f.x_after_golden) return f.rms_after[0];
  if (key == "filter_hz") return f.filter_hz;
  if (key == "predicted_x_with") return f.predicted_x_with;
  for (const auto& [k, v] : f.phase_figures)  // expect.cascade's phases (phase_facts)
    if (k == key) return v;
  return std::nullopt;
}
constexpr double kPhaseRmsTolerance = 0.02;  // relative, as x_before / x_after
const std::vector<std::pair<std::string, double>>& golden_keys() {
  static const std::vector<std::pair<std::string, double>> k = {
      {"x_before", 0.02}, {"x_after", 0.02}, {"filter_hz", 0.005}, {"predicted_x_with", 0.01}};
  return k;
}
}  // namespace

json golden_from_facts(const RunFacts& f, const std::string& scenario) {
  json g = {{"scenario", scenario},
            {"units", "RMS in count, frequency in Hz; tolerance relative"},
            {"written_by", "twin regress --update-golden"}};
  for (const auto& [key, tol] : golden_keys())
    if (const auto v = golden_value(f, key)) g[key] = {{"value", *v}, {"tolerance", tol}};
  for (const auto& [key, v] : f.phase_figures) g[key] = {{"value", v}, {"tolerance", kPhaseRmsTolerance}};
  return g;
}

std::vector<CheckResult> compare_golden(const json& golden, const RunFacts& f, const std::string& golden_file) {
  std::vector<CheckResult> out;
  if (!golden.is_object()) return {{golden_file + ": golden figures: expected a JSON object", false}};
  std::vector<std::string> keys;
  for (const auto& [key, tol] : golden_keys()) keys.push_back(key);
  for (auto it = golden.begin(); it != golden.end(); ++it)  // per-phase figures (phase_facts)
    if (it.key().rfind("phase", 0) == 0) keys.push_back(it.key());
  for (const std::string& key : keys) {
    if (!golden.contains(key)) continue;
    const json& e = golden[key];
    if (!e.is_object() || !e.contains("value") || !e["value"].is_number() || !e.contains("tolerance") ||
        !e["tolerance"].is_number() || !(e["tolerance"].get<double>() >= 0.0)) {
      out.push_back({golden_file + ": golden '" + key + "': expected {value: number, tolerance: number >= 0}", false});
      continue;
    }
    const double want = e["value"].get<double>(), t = e["tolerance"].get<double>();
    const auto got = golden_value(f, key);
    const bool ok = got && std::abs(*got - want) <= t * std::abs(want);
    out.push_back({"golden " + key + " " + (got ? format_c("%.4f", *got) : std::string("(none)")) + " vs " + format_c("%.4f", want) +
                       " +- " + format_c("%.1f", 100 * t) + " %" + (got && want != 0.0 ? " (" + format_c("%+.2f", 100 * (*got - want) / want) + " %)" : ""),
                   ok});
  }
  return out;
}

bool all_passed(const std::vector<CheckResult>& checks) {
  for (const auto& c : checks)
    if (!c.passed) return false;
  return !checks.empty();
}

}  // namespace scantwin::monitor
