// The public design case (tests/data/public_paperlike) loaded with the project's readers, shared by the
// report tests.
#pragma once

#include <string>

#include "designer/core/design.h"
#include "designer/io/design_yaml.h"
#include "designer/core/options.h"
#include "twin/io/data_files.h"

namespace scantwin::report::testing {

inline const std::string kPublicCase = std::string(SCANTWIN_TEST_DATA) + "/public_paperlike/";

struct PublicCaseInput {
  designer::DesignInput input;
  designer::Options options;
};

inline PublicCaseInput load_public_case() {
  PublicCaseInput c;
  c.options = designer::load_design_yaml(kPublicCase + "design.yaml");
  c.input.plant = io::read_plant_csv(kPublicCase + "plant.csv");
  c.input.controller = io::read_controller_csv(kPublicCase + "controller.csv", {&c.input.plant.freq_hz});
  c.input.errors = io::read_errors_csv(kPublicCase + "errors.csv");
  c.input.disturbance = io::read_disturbance_csv(kPublicCase + "disturbance.csv", {&c.input.plant.freq_hz});
  c.input.axis = 0;  // x
  return c;
}

}  // namespace scantwin::report::testing
