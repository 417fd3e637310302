#include "designer/io/filter_cascade.h"

#include <cmath>
#include <set>

#include "twin/axes.h"
#include "twin/format.h"

namespace scantwin::designer {

namespace {

using nlohmann::json;

// At most 16 peaks on the wire (idl AxisFilters) and one lead/lag.
constexpr std::size_t kMaxPeaks = 16;

struct Reader {
  const std::string& name;
  io::DataError fail(const std::string& where, const std::string& problem) const {
    return io::DataError(name, 0, where + ": " + problem);
  }
  double number(const json& o, const std::string& where, const char* key, bool required = true) const {
    if (!o.contains(key)) {
      if (required) throw fail(where, std::string("missing key '") + key + "'");
      return NAN;
    }
    if (!o[key].is_number()) throw fail(where, std::string("'") + key + "' is not a number");
    const double v = o[key].get<double>();
    if (!std::isfinite(v)) throw fail(where, std::string("'") + key + "' is not finite");
    return v;
  }
  void only_keys(const json& o, const std::string& where, const std::set<std::string>& keys) const {
    for (auto it = o.begin(); it != o.end(); ++it)
      if (!keys.count(it.key())) throw fail(where, "unknown key '" + it.key() + "'");
  }

  FilterSection section(const json& s, const std::string& where) const {
    if (!s.is_object()) throw fail(where, "a section is a JSON object");
    if (!s.contains("kind") || !s["kind"].is_string()) throw fail(where, "missing or non-string key 'kind'");
    const std::string kind = s["kind"].get<std::string>();
    if (kind == "peak") {
      only_keys(s, where, {"kind", "omega_rad_s", "rho", "eta", "line_omega_rad_s"});
      PeakFilter p{number(s, where, "omega_rad_s"), number(s, where, "rho"), number(s, where, "eta")};
      if (!(p.omega_rad_s > 0.0)) throw fail(where, "'omega_rad_s' must be > 0 rad/s");
      if (!(p.rho >= 0.0 && p.rho <= 1.0)) throw fail(where, "'rho' must be in [0, 1] (eq. 1)");
      if (!(p.eta >= 0.0 && p.eta <= p.rho))
        throw fail(where, "'eta' must be in [0, rho] (eq. 1 with eq. 22: a peak, not a notch)");
      const double line = number(s, where, "line_omega_rad_s", false);
      if (!std::isnan(line) && !(line > 0.0)) throw fail(where, "'line_omega_rad_s' must be > 0 rad/s");
      return FilterSection::peak(p, std::isnan(line) ? 0.0 : line);
    }
    if (kind == "lead") {
      only_keys(s, where, {"kind", "w_z_rad_s", "w_p_rad_s"});
      const double wz = number(s, where, "w_z_rad_s"), wp = number(s, where, "w_p_rad_s");
      if (!(wz > 0.0 && wp > 0.0)) throw fail(where, "'w_z_rad_s' and 'w_p_rad_s' must be > 0 rad/s");
      return FilterSection::lead(wz, wp);
    }
    if (kind == "lag")
      throw fail(where, "kind 'lag' is written \"lead\": the lead/lag section (1 + s/w_z)/(1 + s/w_p), a lag where "
                        "w_z > w_p");
    throw fail(where, "unknown kind '" + kind + "' (expected \"peak\" or \"lead\")");
  }
};

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

}  // namespace

std::map<int, FilterFileCascade> read_filter_cascades(const io::FilterResultFile& file, const std::string& name) {
  std::map<int, FilterFileCascade> out;
  const json& x = file.extra;
  if (!x.is_object() || !x.contains("cascade")) return out;
  const Reader rd{name};
  const json& c = x["cascade"];
  if (!c.is_object()) throw rd.fail("cascade", "is not an object of axis names");
  for (auto it = c.begin(); it != c.end(); ++it) {
    const std::string where = "cascade." + it.key();
    const auto axis = axis_index(it.key());
    if (!axis) throw rd.fail(where, "unknown axis '" + it.key() + "' (expected one of x y tz z tx ty)");
    if (!it->is_array() || it->empty()) throw rd.fail(where, "is not a non-empty list of sections");
    FilterFileCascade fc;
    std::size_t peaks = 0, leads = 0;
    for (std::size_t k = 0; k < it->size(); ++k) {
      const FilterSection s = rd.section((*it)[k], where + "[" + std::to_string(k) + "]");
      (s.kind == FilterSection::Kind::Peak ? peaks : leads) += 1;
      fc.sections.push_back(s);
    }
    if (peaks > kMaxPeaks) throw rd.fail(where, std::to_string(peaks) + " peak sections, at most 16");
    if (leads > 1) throw rd.fail(where, std::to_string(leads) + " lead/lag sections, at most 1");
    if (*axis == axis_index(file.axis) && file.feasible) {
      const FilterSection& f0 = fc.sections.front();
      const PeakFilter& p = file.filter;
      if (f0.kind != FilterSection::Kind::Peak || !same(f0.omega_rad_s, p.omega_rad_s) || !same(f0.rho, p.rho) ||
          !same(f0.eta, p.eta))
        throw rd.fail(where + "[0]", "is not the file's single filter (omega_rad_s " + format_g(p.omega_rad_s, 10) +
                                         ", rho " + format_g(p.rho, 10) + ", eta " + format_g(p.eta, 10) +
                                         "): the single-filter keys hold the first section of the axis' cascade");
    }
    if (x.contains("axes") && x["axes"].is_object() && x["axes"].contains(it.key()) &&
        x["axes"][it.key()].is_object() && x["axes"][it.key()].contains("alpha"))
      fc.alpha = rd.number(x["axes"][it.key()], "axes." + it.key(), "alpha");
    else if (*axis == axis_index(file.axis))
      fc.alpha = file.alpha;
    out[*axis] = std::move(fc);
  }
  if (x.contains("cascade_design")) {
    const json& d = x["cascade_design"];
    if (!d.is_object()) throw rd.fail("cascade_design", "is not an object of axis names");
    for (auto it = d.begin(); it != d.end(); ++it) {
      const std::string where = "cascade_design." + it.key();
      const auto axis = axis_index(it.key());
      if (!axis) throw rd.fail(where, "unknown axis '" + it.key() + "'");
      if (!it->is_object()) throw rd.fail(where, "is not an object");
      auto found = out.find(*axis);
      if (found == out.end()) continue;  // an axis designed but not feasible: no sections to go with it
      FilterFileCascade& fc = found->second;
      if (it->contains("alpha_single")) fc.alpha_single = rd.number(*it, where, "alpha_single");
      if (!it->contains("stages")) continue;
      const json& st = (*it)["stages"];
      if (!st.is_array()) throw rd.fail(where + ".stages", "is not a list");
      for (std::size_t k = 0; k < st.size(); ++k) {
        const std::string w = where + ".stages[" + std::to_string(k) + "]";
        if (!st[k].is_object()) throw rd.fail(w, "is not an object");
        CascadeStage s;
        if (!st[k].contains("what") || !st[k]["what"].is_string()) throw rd.fail(w, "missing or non-string key 'what'");
        s.what = st[k]["what"].get<std::string>();
        s.alpha = rd.number(st[k], w, "alpha");
        if (!(s.alpha >= 0.0)) throw rd.fail(w, "'alpha' must be >= 0");
        if (!st[k].contains("sections") || !st[k]["sections"].is_number_integer() || st[k]["sections"].get<long>() < 0)
          throw rd.fail(w, "'sections' must be an integer >= 0");
        s.sections = st[k]["sections"].get<int>();
        fc.stages.push_back(s);
      }
    }
  }
  return out;
}

}  // namespace scantwin::designer
