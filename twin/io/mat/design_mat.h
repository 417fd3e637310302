// The inputs and the result of one design as a MAT v7.3 file (`designer design --mat FILE`;
// docs/data-formats.md "design.mat").
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "twin/frequency_response.h"
#include "twin/scan_record.h"

namespace scantwin::io::mat {

struct DesignMatInput {
  const PlantFrf* plant = nullptr;
  const ControllerFrf* controller = nullptr;
  const ScanRecord* errors = nullptr;
  const DisturbanceSpectrum* disturbance = nullptr;  // null: estimated by the designer (eq. 10)
  std::string axis;
  std::optional<double> omega_rad_s;                 // given by the caller
  nlohmann::json sources = nlohmann::json::object();  // file names of the inputs
};

// Throws std::runtime_error naming the path when it cannot be written (nothing left at the path).
void write_design_mat(const std::string& path, const DesignMatInput& in, const nlohmann::json& result);

}  // namespace scantwin::io::mat
