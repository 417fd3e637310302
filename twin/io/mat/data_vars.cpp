#include "twin/io/mat/data_vars.h"

#include <set>

namespace scantwin::io::mat {

Var axes_var() {
  std::vector<std::string> a;
  for (int i = 0; i < kNumAxes; ++i) a.push_back(axis_name(i));
  return cellstr("axes", a);
}

Var freq_var(const std::vector<double>& freq_hz) { return column("freq_hz", freq_hz); }

Var plant_var(const std::string& name, const PlantFrf& plant) {
  std::vector<std::complex<double>> v;
  v.reserve(plant.size() * kNumAxes * kNumAxes);
  for (const auto& P : plant.P)  // column-major 6 x 6 x N: out fastest, then in, then k
    for (int in = 0; in < kNumAxes; ++in)
      for (int out = 0; out < kNumAxes; ++out) v.push_back(P(out, in));
  return complex(name, {kNumAxes, kNumAxes, plant.size()}, v);
}

Var controller_var(const std::string& name, const ControllerFrf& controller) {
  std::vector<std::complex<double>> v;
  for (const auto& C : controller.C)
    for (int a = 0; a < kNumAxes; ++a) v.push_back(C(a));
  return complex(name, {kNumAxes, controller.size()}, v);
}

Var disturbance_var(const std::string& name, const DisturbanceSpectrum& d) {
  std::vector<double> v;
  for (const auto& a : d.amplitude)
    for (int i = 0; i < kNumAxes; ++i) v.push_back(a(i));
  return real(name, {kNumAxes, d.size()}, v);
}

Var metadata_var(const std::string& name, const Metadata& metadata) {
  std::vector<Var> f;
  std::set<std::string> seen;
  for (const auto& [k, v] : metadata)
    if (seen.insert(valid_name(k)).second) f.push_back(text(valid_name(k), v));
  return structure(name, std::move(f));
}

Var errors_var(const std::string& name, const ScanRecord& record, const Metadata& metadata) {
  std::vector<double> region, t, ids, ts;
  std::size_t n = 0;
  for (const auto& r : record.regions) n += r.samples();
  std::vector<double> e(n * kNumAxes);
  std::size_t row = 0;
  for (const auto& r : record.regions) {
    ids.push_back(r.region);
    ts.push_back(r.sample_period_s);
    for (std::size_t i = 0; i < r.samples(); ++i, ++row) {
      region.push_back(r.region);
      t.push_back(r.t_s[i]);
      for (int a = 0; a < kNumAxes; ++a) e[row + n * a] = r.error(a, static_cast<Eigen::Index>(i));
    }
  }
  std::vector<Var> f;
  f.push_back(column("region", region));
  f.push_back(column("t_s", t));
  f.push_back(real("e", {n, kNumAxes}, e));
  f.push_back(column("regions", ids));
  f.push_back(column("sample_period_s", ts));
  f.push_back(metadata_var("metadata", metadata));
  return structure(name, std::move(f));
}

}  // namespace scantwin::io::mat
