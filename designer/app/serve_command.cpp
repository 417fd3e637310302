#include "designer/app/serve_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "designer/node/node_designer.h"
#include "designer/io/design_yaml.h"
#include "twin/io/data_files.h"
#ifdef SCANTWIN_HAVE_DDS
#include "idl/fastdds/fastdds_bus.h"
#endif

namespace scantwin::designer {

namespace {

struct ServeConfig {
  int domain = 0;
  std::string profiles, config;
  std::vector<std::string> axes = {"x"};
  DesignerNodeOptions node;
};

}  // namespace

int run_designer_serve(int argc, char** argv) {
  ServeConfig c;
  CLI::App app{"designer serve: designs peak filters from the twin's FRF and scan errors over Fast DDS",
               "designer serve"};
  app.add_option("--domain", c.domain, "DDS domain id 0..232 (default 0)");
  app.add_option("--dds-profiles", c.profiles, "Fast DDS XML profiles (default: the shipped idl/scantwin_dds_profiles.xml)");
  app.add_option("--axis", c.axes, "axis to design (repeatable; default x)");
  app.add_option("--config", c.config, "design.yaml (data-formats.md; default: the paper's settings)");
  app.add_option("--redesign-threshold", c.node.redesign_threshold,
                 "redesign when the designed axis' RMS (with any running filter removed by eq. 29) changed by more "
                 "than this, relative (default 0.2)");
  app.add_option("--redesign-peak-shift", c.node.redesign_peak_shift,
                 "redesign when its error-spectrum peak moved by more than this, relative (default 0.03)");
  app.add_option("--redesign-line-factor", c.node.redesign_line_factor,
                 "with a filter running: redesign when a dominant line is more than this times its eq. 29 predicted "
                 "amplitude (default 3)");
  app.add_option("--max-designs", c.node.max_designs, "designs before going idle (default 0: no limit)");
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no event lines on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "designer serve: %s (see --help)\n", e.what());
    return 2;
  }
  c.node.verbose = !quiet;
  c.node.axes.clear();
  for (const auto& a : c.axes) {
    const auto i = axis_index(a);
    if (!i) {
      std::fprintf(stderr, "designer serve: --axis: unknown axis '%s' (expected one of x y tz z tx ty)\n", a.c_str());
      return 2;
    }
    c.node.axes.push_back(*i);
  }
  try {
    if (!c.config.empty()) c.node.design = load_design_yaml(c.config);
    c.node.validate();
  } catch (const io::DataError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "designer serve: %s\n", e.what());
    return 2;
  }
#ifndef SCANTWIN_HAVE_DDS
  std::fprintf(stderr, "designer serve: this build has no DDS (configure with -DSCANTWIN_WITH_DDS=ON)\n");
  return 2;
#else
  net::FastDdsBusOptions bo;
  bo.domain_id = c.domain;
  if (!c.profiles.empty()) bo.profiles_file = c.profiles;
  bo.participant_name = "designer";
  return net::run_application("designer serve",
                              [&] { return std::make_unique<net::NodeApplication<DesignerNode>>(bo, c.node); });
#endif
}

}  // namespace scantwin::designer
