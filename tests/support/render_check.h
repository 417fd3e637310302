// Checks of a report page as rendered by a browser (used by tests/report and CI):
//   * figure_census(): per <figure id=...>, how many <svg>, drawn paths (non-empty d), ellipses, bars,
//     text nodes and whether it has a <figcaption> — on the source page or on Chromium's --dump-dom.
//   * layout probe: inject_layout_probe() adds a script to a COPY of the page (the report itself has no
//     script) that, after layout, writes per figure the rendered svg size and the number of paths with a
//     non-zero bounding box into <pre id="layout-probe">; parse_layout_probe() reads it from the dumped DOM.
//   * png_stats(): size, share of non-white pixels and number of distinct colours of a screenshot (libpng).
//   * find_chromium() / run_command(): locate a Chromium binary on PATH and run it with a timeout.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace scantwin::report {

struct FigureCensus {
  std::string id;
  int svgs = 0;
  int paths = 0;         // <path> elements with a non-empty d attribute
  int empty_paths = 0;   // <path> without d or with d=""
  int ellipses = 0;
  int bars = 0;          // <rect class="bar">
  int texts = 0;         // <text> elements
  bool caption = false;  // has a <figcaption>
};
std::vector<FigureCensus> figure_census(const std::string& html);

std::string inject_layout_probe(const std::string& html);

struct LayoutProbe {
  std::string id;
  double svg_width = 0.0, svg_height = 0.0;  // rendered size, CSS px
  int paths = 0;                             // <path> elements in the figure
  int visible_paths = 0;                     // with a bounding box of nonzero width or height
};
// Empty if the probe output is missing (e.g. the script did not run).
std::vector<LayoutProbe> parse_layout_probe(const std::string& dom);

struct PngStats {
  bool ok = false;
  std::string error;
  int width = 0, height = 0;
  double nonwhite_fraction = 0.0;  // pixels with any channel < 245
  int distinct_colors = 0;         // distinct RGB values, quantized to 5 bits per channel
  // Share of non-white pixels in each of `bands` horizontal stripes (top to bottom).
  std::vector<double> band_nonwhite;
};
PngStats png_stats(const std::string& path, int bands = 8);

// First of chromium, chromium-browser, google-chrome found on PATH (or $CHROMIUM if set and executable).
std::optional<std::string> find_chromium();

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout
};
// Runs `command` through /bin/sh with `timeout SECONDS`; stderr goes to `stderr_file` (or /dev/null).
CommandResult run_command(const std::string& command, int timeout_s, const std::string& stderr_file = "");

// Quoted for /bin/sh.
std::string shell_quote(const std::string& s);

}  // namespace scantwin::report
