// `twin regress [DIR or FILES] [--jobs 2] [--junit FILE]`: the scenario regression suite.
//
// Each scenario file (scenarios/*.yaml: the twin's scenario + `design:` + `expect:`, see
// docs/scenarios.md) is run as one multi-process run of the distributed twin through the
// launcher (monitor/launcher/launcher.h run_twin: monitor, designer serve, stage_sim serve) on its own DDS
// domain id, `--jobs` of them at a time. Each run is a child `twin regress --child ...` process
// (its own stdout log, its own signal handling) that adds a regress observer participant on the
// same domain (shipped XML profile) which
//   - records the twin's FRF and the filter sets, for the constraint check at the applied set (whole cascades)
//     (set_constraint_worst below on the twin's FRF: eqs. 20 and 21),
//   - assembles the first unfiltered scan for the per-region x peak frequencies,
//   - for `inject: rogue_filter`, publishes an unsafe filter set as another participant;
// and, for `inject: designer_sigkill`, runs the designer under a supervisor that SIGKILLs it
// after its first published filter set and restarts it.
// The parent prints a table (scenario, PASS/FAIL, key figures, wall time), writes JUnit XML and
// exits 0 when every scenario passed, 1 when one failed, 2 on a bad flag or scenario file.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "designer/core/options.h"
#include "idl/messages.h"
#include "monitor/regress/expectations.h"
#include "monitor/launcher/launcher.h"

namespace scantwin::monitor {

struct ScenarioOutcome {
  std::string name, file;
  bool passed = false;
  std::string error;  // setup failure (one line), empty otherwise
  std::vector<CheckResult> checks;
  std::string figures;  // one line of key figures
  double wall_s = 0.0;
  std::string run_dir;
};

// Scenario files from directories (*.yaml, sorted) and files, in order; throws std::invalid_argument.
std::vector<std::string> collect_scenario_files(const std::vector<std::string>& inputs);

// One line of key figures from the facts (x RMS before -> after, filter, rejections, losses).
std::string key_figures(const RunFacts& f);
// The table printed at the end of `twin regress`.
std::string format_table(const std::vector<ScenarioOutcome>& outcomes, double total_s);
// JUnit XML (one testsuite, one testcase per scenario, a <failure> per failed check).
std::string junit_xml(const std::vector<ScenarioOutcome>& outcomes, const std::string& suite, double total_s);
std::string xml_escape(const std::string& s);

// outcome <-> result.json of a child run
nlohmann::json outcome_to_json(const ScenarioOutcome& o);
ScenarioOutcome outcome_from_json(const nlohmann::json& j);

// Eqs. 20 and 21 (normalized g, <= 0 holds) of a filter set on an FRF with the design settings `opt`
// (g_m, Phi_m, Gershgorin band), the worst over its filtered axes, each axis with its WHOLE cascade
// (peaks and lead/lag) as the twin realizes it at the servo period Ts_s (stage_sim's
// axis_filter_chain, twin::filter_chain_frf). Both empty for a set without any section. What
// `margins_held` and `binding` are evaluated on. Throws std::invalid_argument for a bad FRF or section.
struct SetConstraintWorst {
  std::optional<double> circle, gershgorin;  // gershgorin -inf where eq. 21 applies nowhere
};
SetConstraintWorst set_constraint_worst(const PlantFrf& plant, const ControllerFrf& controller, const net::FilterSetMsg& set,
                                        const designer::Options& opt, double Ts_s);

// `twin regress ...`: argv[0] is "regress". `exes` gives the default stage_sim/designer/monitor
// executables (from the launcher's defaults). Returns the exit status above.
int regress_main(int argc, char** argv, const LauncherOptions& exes);

}  // namespace scantwin::monitor
