#include "twin/io/mat/design_mat.h"

#include "twin/io/mat/data_vars.h"
#include "twin/io/mat/mat_file.h"

namespace scantwin::io::mat {

void write_design_mat(const std::string& path, const DesignMatInput& in, const nlohmann::json& result) {
  if (!in.plant || !in.controller || !in.errors) throw std::invalid_argument("write_design_mat: plant, controller and errors are required");
  Writer w(path);
  w.write(text("format", "scantwin design.mat v1"));
  w.write(axes_var());
  w.write(freq_var(in.plant->freq_hz));
  w.write(plant_var("P", *in.plant));
  w.write(controller_var("C", *in.controller));
  w.write(errors_var("errors", *in.errors));
  if (in.disturbance) w.write(disturbance_var("d", *in.disturbance));
  w.write(text("axis", in.axis));
  if (in.omega_rad_s) w.write(scalar("omega_rad_s", *in.omega_rad_s));
  w.write(from_json("sources", in.sources));
  // The result exactly as filter.json holds it (the same JSON, as a struct).
  w.write(from_json("result", result));
  w.commit();
}

}  // namespace scantwin::io::mat
