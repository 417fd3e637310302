// The strict design.yaml loader (docs/data-formats.md "Design settings").
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include "designer/core/options.h"

namespace scantwin::designer {

// Loads design.yaml (YAML or JSON object, data-formats.md). Keys: gm_db, pm_deg, beta, rho_ini, eta_ini,
// alpha_min, alpha_max, alpha_stop_ratio, gershgorin_band, and (extensions) peak_band_hz, ccp_tol,
// ccp_max_iterations, constraint_margin, global_seed (true/false), and the cascade's filters (1..4 or auto),
// tune_omega, omega_band, compensator, compensator_band, compensator_max_ratio, cascade_max_sweeps, and for the
// running designer only axes, cascade_gone_fraction, cascade_redesign_margin (Options::running). Unknown key, wrong type or out-of-range value ->
// io::DataError("FILE:LINE: key 'k': problem"); so are a directory, a key that is not a plain name and
// a second YAML document. Unset keys keep the values of `base`. `key_lines`, when given, receives the
// 1-based line of each key's value (for messages about a value that only the data can refute, e.g. a
// peak_band_hz that holds no FRF point).
using KeyLines = std::map<std::string, std::size_t>;
Options load_design_yaml(const std::string& path, const Options& base = {}, KeyLines* key_lines = nullptr);
// The same on the file's text (`name` in messages); load_design_yaml reads the file and calls it.
Options parse_design_yaml_text(const std::string& text, const std::string& name, const Options& base = {},
                               KeyLines* key_lines = nullptr);

}  // namespace scantwin::designer
