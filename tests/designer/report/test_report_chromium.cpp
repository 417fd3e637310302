// The report rendered by headless Chromium (Debian package `chromium`): every figure is present and
// non-empty in the rendered DOM, has a laid-out size and drawn paths with nonzero extent, and the
// screenshot is not blank. Skips (GTEST_SKIP, with a message) only when no Chromium is installed.
// Artifacts are kept in <build>/report_artifacts/ (report.html, report.png, dom.html) for inspection.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "tests/support/render_check.h"
#include "designer/report/report.h"
#include "tests/designer/report/public_case.h"

namespace fs = std::filesystem;
namespace sr = scantwin::report;
namespace sd = scantwin::designer;

namespace {

std::string page_of_public_case() {
  const auto c = sr::testing::load_public_case();
  const sd::DesignResult result = sd::design_peak_filter(c.input, c.options);
  sr::ReportSources src{"plant.csv", "controller.csv", "errors.csv", "disturbance.csv", "", "design.yaml", ""};
  return sr::render_html_report(sr::make_report_input(c.input, c.options, result, src));
}

// The flags of the team brief: no network, no first-run, throw-away profile.
std::string chromium_command(const std::string& exe, const fs::path& profile, const std::string& action,
                             const std::string& url) {
  return sr::shell_quote(exe) +
         " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
         " --disable-component-update --disable-sync --hide-scrollbars --user-data-dir=" +
         sr::shell_quote(profile.string()) + " " + action + " " + sr::shell_quote(url);
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

}  // namespace

TEST(ReportChromium, EveryFigureIsRenderedAndNonEmpty) {
  const auto exe = sr::find_chromium();
  if (!exe) GTEST_SKIP() << "chromium is not installed (apt-get install -y chromium): headless render test skipped";
  std::cout << "using " << *exe << "\n";

  const fs::path out = fs::path(SCANTWIN_BINARY_DIR) / "report_artifacts";
  fs::create_directories(out);
  const fs::path profile = fs::temp_directory_path() / ("scantwin_chromium_profile_" + std::to_string(getpid()));
  fs::create_directories(profile);
  const std::string html = page_of_public_case();
  write(out / "report.html", html);
  write(out / "report_probe.html", sr::inject_layout_probe(html));
  const std::string log = (out / "chromium.log").string();

  // 1. DOM as parsed by the browser: the same six figures with the same drawn content as the source.
  const sr::CommandResult dom =
      sr::run_command(chromium_command(*exe, profile, "--dump-dom", "file://" + (out / "report.html").string()), 120, log);
  ASSERT_EQ(dom.exit_code, 0) << "chromium --dump-dom failed, see " << log;
  write(out / "dom.html", dom.output);
  const auto src = sr::figure_census(html);
  const auto rendered = sr::figure_census(dom.output);
  ASSERT_EQ(rendered.size(), 6u) << "figures in the rendered DOM (the paper's five and the filter's Bode plot)";
  ASSERT_EQ(src.size(), rendered.size());
  for (std::size_t i = 0; i < rendered.size(); ++i) {
    SCOPED_TRACE(rendered[i].id);
    EXPECT_EQ(rendered[i].id, src[i].id);
    EXPECT_EQ(rendered[i].svgs, 1);
    EXPECT_GT(rendered[i].paths + rendered[i].bars, 0);
    EXPECT_EQ(rendered[i].paths, src[i].paths);
    EXPECT_EQ(rendered[i].ellipses, src[i].ellipses);
    EXPECT_EQ(rendered[i].bars, src[i].bars);
    EXPECT_TRUE(rendered[i].caption);
  }

  // 2. Layout: each figure's svg has a size on the page and its paths have a nonzero bounding box.
  const sr::CommandResult probe = sr::run_command(
      chromium_command(*exe, profile, "--dump-dom", "file://" + (out / "report_probe.html").string()), 120, log);
  ASSERT_EQ(probe.exit_code, 0);
  const auto layout = sr::parse_layout_probe(probe.output);
  ASSERT_EQ(layout.size(), 6u) << "layout probe output missing (script did not run?)";
  for (const auto& l : layout) {
    SCOPED_TRACE(l.id);
    EXPECT_GT(l.svg_width, 300.0);
    EXPECT_GT(l.svg_height, 200.0);
    EXPECT_GT(l.paths, 0);
    EXPECT_GE(l.visible_paths, l.paths * 9 / 10);
  }

  // 3. Screenshot of the whole page: not blank, colourful (traces), ink in every stripe of the page.
  const fs::path png = out / "report.png";
  fs::remove(png);
  const sr::CommandResult shot = sr::run_command(
      chromium_command(*exe, profile, "--window-size=1100,4200 --screenshot=" + sr::shell_quote(png.string()),
                       "file://" + (out / "report.html").string()),
      120, log);
  ASSERT_EQ(shot.exit_code, 0) << "chromium --screenshot failed, see " << log;
  const sr::PngStats st = sr::png_stats(png.string(), 8);
  ASSERT_TRUE(st.ok) << st.error;
  EXPECT_EQ(st.width, 1100);
  EXPECT_EQ(st.height, 4200);
  EXPECT_GT(st.nonwhite_fraction, 0.05);
  EXPECT_GT(st.distinct_colors, 30);
  for (std::size_t b = 0; b < st.band_nonwhite.size(); ++b) EXPECT_GT(st.band_nonwhite[b], 0.01) << "stripe " << b;
  std::cout << "screenshot " << png.string() << ": " << st.width << "x" << st.height << ", non-white "
            << st.nonwhite_fraction << ", colours " << st.distinct_colors << "\n";
  fs::remove_all(profile);
}
