#include "designer/io/design_yaml.h"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "twin/axes.h"
#include "twin/io/data_files.h"
#include "twin/io/input_file.h"
#include "twin/io/yaml_text.h"

namespace scantwin::designer {

namespace {
std::size_t line_of(const YAML::Mark& m) { return m.line >= 0 ? static_cast<std::size_t>(m.line + 1) : 0; }
Options parse_design_yaml(const std::string& text, const std::string& path, const Options& base, KeyLines* key_lines_out);
}  // namespace

Options load_design_yaml(const std::string& path, const Options& base, KeyLines* key_lines) {
  // Read once, whole (io::read_input_file: no device, no FIFO without writer, bounded size).
  return parse_design_yaml_text(io::read_input_file(path, io::kMaxSettingsBytes), path, base, key_lines);
}

Options parse_design_yaml_text(const std::string& text, const std::string& name, const Options& base,
                               KeyLines* key_lines) {
  try {
    return parse_design_yaml(text, name, base, key_lines);
  } catch (const YAML::Exception& e) {  // anything the checks below do not name more precisely
    throw io::DataError(name, line_of(e.mark), "YAML: " + e.msg);
  }
}

namespace {
Options parse_design_yaml(const std::string& text, const std::string& path, const Options& base, KeyLines* key_lines_out) {
  const YAML::Node root = io::load_single_yaml_document(text, path, "design.yaml");
  Options o = base;
  if (root.IsNull()) return o;  // empty file: all defaults
  if (!root.IsMap()) throw io::DataError(path, 1, "top level must be a mapping of settings");

  auto line_of = [](const YAML::Node& n) { return designer::line_of(n.Mark()); };
  auto scalar = [&](const std::string& key, const YAML::Node& n) {
    if (!n.IsScalar()) throw io::DataError(path, line_of(n), "key '" + key + "': expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) throw io::DataError(path, line_of(n), "key '" + key + "': value is not finite");
      return v;
    } catch (const YAML::BadConversion&) {
      throw io::DataError(path, line_of(n), "key '" + key + "': '" + n.Scalar() + "' is not a number");
    }
  };
  auto integer = [&](const std::string& key, const YAML::Node& n) {
    const double v = scalar(key, n);
    if (v != std::floor(v) || std::abs(v) > 1e9)
      throw io::DataError(path, line_of(n), "key '" + key + "': expected an integer");
    return static_cast<int>(v);
  };
  auto boolean = [&](const std::string& key, const YAML::Node& n) {
    if (n.IsScalar()) {
      const std::string v = n.Scalar();
      if (v == "true") return true;
      if (v == "false") return false;
    }
    throw io::DataError(path, line_of(n), "key '" + key + "': expected true or false");
  };
  auto pair = [&](const std::string& key, const YAML::Node& n) {
    if (!n.IsSequence() || n.size() != 2)
      throw io::DataError(path, line_of(n), "key '" + key + "': expected a list of two numbers [lo, hi]");
    return std::array<double, 2>{scalar(key, n[0]), scalar(key, n[1])};
  };

  auto axis_list = [&](const std::string& key, const YAML::Node& n) {
    if (!n.IsSequence() || n.size() == 0)
      throw io::DataError(path, line_of(n), "key '" + key + "': expected a non-empty list of axes [x, y, ...]");
    std::vector<int> out;
    for (const auto& a : n) {
      const auto i = a.IsScalar() ? axis_index(a.Scalar()) : std::nullopt;
      if (!i) throw io::DataError(path, line_of(a), "key '" + key + "': expected axis names x y tz z tx ty");
      out.push_back(*i);
    }
    return out;
  };

  using Setter = std::function<void(const std::string&, const YAML::Node&)>;
  const std::map<std::string, Setter> setters = {
      {"gm_db", [&](auto& k, auto& n) { o.margins.gm_db = scalar(k, n); }},
      {"pm_deg", [&](auto& k, auto& n) { o.margins.pm_deg = scalar(k, n); }},
      {"beta", [&](auto& k, auto& n) { o.beta = scalar(k, n); }},
      {"rho_ini", [&](auto& k, auto& n) { o.rho_ini = scalar(k, n); }},
      {"eta_ini", [&](auto& k, auto& n) { o.eta_ini = scalar(k, n); }},
      {"alpha_min", [&](auto& k, auto& n) { o.alpha_min = scalar(k, n); }},
      {"alpha_max", [&](auto& k, auto& n) { o.alpha_max = scalar(k, n); }},
      {"alpha_stop_ratio", [&](auto& k, auto& n) { o.alpha_stop_ratio = scalar(k, n); }},
      {"gershgorin_band", [&](auto& k, auto& n) { o.gershgorin_band = pair(k, n); }},
      {"peak_band_hz", [&](auto& k, auto& n) { o.peak_band_hz = pair(k, n); }},
      {"ccp_tol", [&](auto& k, auto& n) { o.ccp_tol = scalar(k, n); }},
      {"ccp_max_iterations", [&](auto& k, auto& n) { o.ccp_max_iterations = integer(k, n); }},
      {"constraint_margin", [&](auto& k, auto& n) { o.constraint_margin = scalar(k, n); }},
      {"global_seed", [&](auto& k, auto& n) { o.global_seed = boolean(k, n); }},
      // The cascade (issue 20; designer/core/cascade.h): opt-in, the defaults are the paper's one filter.
      {"filters", [&](auto& k, auto& n) { o.cascade.filters = n.IsScalar() && n.Scalar() == "auto" ? 0 : integer(k, n); }},
      {"tune_omega", [&](auto& k, auto& n) { o.cascade.tune_omega = boolean(k, n); }},
      {"omega_band", [&](auto& k, auto& n) { o.cascade.omega_band = scalar(k, n); }},
      {"compensator", [&](auto& k, auto& n) { o.cascade.compensator = boolean(k, n); }},
      {"compensator_band", [&](auto& k, auto& n) { o.cascade.compensator_band = pair(k, n); }},
      {"compensator_max_ratio", [&](auto& k, auto& n) { o.cascade.compensator_max_ratio = scalar(k, n); }},
      {"cascade_max_sweeps", [&](auto& k, auto& n) { o.cascade.max_sweeps = integer(k, n); }},
      {"cascade_joint_min_gain", [&](auto& k, auto& n) { o.cascade.joint_min_gain = scalar(k, n); }},
      {"parallel_axes", [&](auto& k, auto& n) { o.parallel_axes = boolean(k, n); }},
      // The running designer (`designer serve`, docs/designer-node.md): ignored by `designer design`.
      {"axes", [&](auto& k, auto& n) { o.running.axes = axis_list(k, n); }},
      {"cascade_gone_fraction", [&](auto& k, auto& n) { o.running.cascade_gone_fraction = scalar(k, n); }},
      {"cascade_redesign_margin", [&](auto& k, auto& n) { o.running.cascade_redesign_margin = scalar(k, n); }},
  };
  std::map<std::string, std::size_t> key_lines;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!it->first.IsScalar())
      throw io::DataError(path, line_of(it->first), "a key must be a plain name, not a list or mapping");
    const std::string key = it->first.Scalar();
    const auto s = setters.find(key);
    if (s == setters.end()) throw io::DataError(path, line_of(it->first), "unknown key '" + key + "'");
    if (!key_lines.emplace(key, line_of(it->second)).second)
      throw io::DataError(path, line_of(it->first), "key '" + key + "' given twice");
    s->second(key, it->second);
  }
  // Range checks on the combined settings; the message is attributed to the key it names first.
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    const std::string prefix = "design options: ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    std::size_t best_pos = std::string::npos, line = 0;
    std::string best_key;
    for (const auto& [key, l] : key_lines) {
      const auto pos = msg.find(key);
      // (at the same position the longer key: "compensator_band" over "compensator")
      if (pos != std::string::npos &&
          (best_pos == std::string::npos || pos < best_pos || (pos == best_pos && key.size() > best_key.size()))) {
        best_pos = pos;
        best_key = key;
        line = l;
      }
    }
    if (best_key.empty()) throw io::DataError(path, 0, msg);
    throw io::DataError(path, line, "key '" + best_key + "': " + msg);
  }
  if (key_lines_out) *key_lines_out = key_lines;
  return o;
}
}  // namespace

}  // namespace scantwin::designer
