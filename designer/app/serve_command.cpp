#include "designer/app/serve_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "designer/node/node_designer.h"
#include "designer/io/design_yaml.h"
#include "idl/app/cli.h"
#ifdef SCANTWIN_HAVE_DDS
#include "idl/fastdds/dds_cli.h"
#endif

namespace scantwin::designer {

namespace {

struct ServeConfig {
  cli::DdsFlags dds;
  std::string config;
  std::vector<std::string> axes = {"x"};
  DesignerNodeOptions node;
};

}  // namespace

int run_designer_serve(int argc, char** argv) {
  ServeConfig c;
  CLI::App app{"designer serve: designs peak filters from the twin's FRF and scan errors over Fast DDS",
               "designer serve"};
  cli::add_dds_flags(app, c.dds, "no event lines on stderr");
  CLI::Option* axis_flag = app.add_option("--axis", c.axes, "axis to design (repeatable; default x, or design.yaml's axes)");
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
  if (const auto rc = cli::parse(app, argc, argv, "designer serve")) return *rc;
  c.node.verbose = !c.dds.quiet;
  c.node.axes.clear();
  for (const auto& a : c.axes) {
    const auto i = axis_index(a);
    if (!i) {
      std::fprintf(stderr, "designer serve: --axis: unknown axis '%s' (expected one of x y tz z tx ty)\n", a.c_str());
      return 2;
    }
    c.node.axes.push_back(*i);
  }
  const int rc = cli::guarded("designer serve", [&] {
    if (!c.config.empty()) c.node.design = load_design_yaml(c.config);
    c.node.take_running_settings(axis_flag->count() > 0);  // design.yaml's axes, cascade_* keys
    c.node.validate();
    return 0;
  });
  if (rc != 0) return rc;
#ifndef SCANTWIN_HAVE_DDS
  std::fprintf(stderr, "designer serve: this build has no DDS (configure with -DSCANTWIN_WITH_DDS=ON)\n");
  return 2;
#else
  const net::FastDdsBusOptions bo = cli::bus_options(c.dds, "designer");
  return net::run_application("designer serve",
                              [&] { return std::make_unique<net::NodeApplication<DesignerNode>>(bo, c.node); });
#endif
}

}  // namespace scantwin::designer
