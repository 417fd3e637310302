// The HTML report built from the public design case (tests/data/public_paperlike) with the designer:
// five figures with drawn content, titles and axis labels with units; no nan/inf; self-contained;
// numbers on the page against the case's reference answer (expected.json) and against closed forms
// (circle of eqs. 14-15, pixel position of the filter-frequency marker); measured / infeasible variants;
// the CLI (exit codes, one-line errors, no output on error).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "tests/support/text_checks.h"
#include "designer/core/design.h"
#include "designer/io/result_json.h"
#include "designer/core/options.h"
#include "tests/support/render_check.h"
#include "designer/app/report_command.h"
#include "designer/report/report.h"
#include "tests/designer/report/public_case.h"
#include "twin/io/data_files.h"

namespace fs = std::filesystem;
namespace sr = scantwin::report;
namespace sd = scantwin::designer;
namespace io = scantwin::io;

namespace {

const std::string& kCase = sr::testing::kPublicCase;

struct Case {
  sd::DesignInput input;
  sd::Options options;
  sd::DesignResult result;
  nlohmann::json expected;
  sr::ReportInput report;
  std::string html;
};

const Case& public_case() {
  static const Case c = [] {
    Case k;
    const auto loaded = sr::testing::load_public_case();
    k.options = loaded.options;
    k.input = loaded.input;
    k.result = sd::design_peak_filter(k.input, k.options);
    std::ifstream f(kCase + "expected.json");
    f >> k.expected;
    sr::ReportSources src{"plant.csv", "controller.csv", "errors.csv", "disturbance.csv", "", "design.yaml", ""};
    k.report = sr::make_report_input(k.input, k.options, k.result, src);
    k.html = sr::render_html_report(k.report);
    return k;
  }();
  return c;
}

std::string figure_body(const std::string& html, const std::string& id) {
  const std::size_t a = html.find("<figure id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  const std::size_t b = html.find("</figure>", a);
  return html.substr(a, b - a);
}

// Pages of the variants are kept in <build>/report_artifacts/ for a look in a browser.
void keep_artifact(const std::string& name, const std::string& html) {
  const fs::path dir = fs::path(SCANTWIN_BINARY_DIR) / "report_artifacts";
  fs::create_directories(dir);
  std::ofstream(dir / name) << html;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("scantwin_report_" + name + "_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(ReportPage, FiveFiguresWithDrawnContentCaptionsAndAxisLabelsWithUnits) {
  const Case& c = public_case();
  ASSERT_TRUE(c.result.feasible()) << c.result.reason;
  const auto census = sr::figure_census(c.html);
  // The paper's five, plus the Bode plot of the axis' filter (a cascade of one peak; issue 20).
  const std::vector<std::string> ids = {"fig-sensitivity", "fig-nyquist", "fig-bode-x", "fig-error-time", "fig-spectrum",
                                        "fig-rms"};
  ASSERT_EQ(census.size(), ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(census[i].id, ids[i]);
    EXPECT_EQ(census[i].svgs, 1) << ids[i];
    EXPECT_TRUE(census[i].caption) << ids[i];
    EXPECT_EQ(census[i].empty_paths, 0) << ids[i];
    EXPECT_GT(census[i].texts, 10) << ids[i];  // tick labels, axis labels, title
  }
  EXPECT_GE(census[0].paths, 5);                 // |S| x2, 1/|W_S| x2, marker, grid...
  EXPECT_GT(census[1].ellipses, 20);             // Gershgorin discs (both panels) + 2 circles
  EXPECT_EQ(census[5].bars, 12);                 // 6 axes x (before, after)
  // Traces: each figure has <path class="trace"> with many points.
  for (const auto& id : {"fig-sensitivity", "fig-nyquist", "fig-bode-x", "fig-error-time", "fig-spectrum"}) {
    const std::string body = figure_body(c.html, id);
    static const std::regex trace(R"(<path class="trace" d="M[^"]{200,}")");
    EXPECT_TRUE(std::regex_search(body, trace)) << id;
  }
  // Axis labels with units.
  auto has = [&](const std::string& id, const std::string& text) {
    EXPECT_NE(figure_body(c.html, id).find(">" + text + "</text>"), std::string::npos) << id << ": " << text;
  };
  has("fig-sensitivity", "frequency f [Hz]");
  has("fig-sensitivity", "magnitude [dB]");
  has("fig-nyquist", "Re L");
  has("fig-nyquist", "Im L");
  has("fig-error-time", "time t [s]");
  has("fig-error-time", "error e_x [count]");
  has("fig-spectrum", "frequency f [Hz]");
  has("fig-spectrum", "amplitude |e_x| [count]");
  has("fig-rms", "RMS error [count]");
  has("fig-bode-x", "magnitude |F| [dB]");
  has("fig-bode-x", "phase ∠F [deg]");
  has("fig-bode-x", "frequency f [Hz]");
  // One panel per region (4 regions in the case) in the small multiples.
  for (int r = 1; r <= 4; ++r) {
    EXPECT_NE(figure_body(c.html, "fig-error-time").find("id=\"p-err-" + std::to_string(r) + "\""), std::string::npos);
    EXPECT_NE(figure_body(c.html, "fig-spectrum").find("id=\"p-spec-" + std::to_string(r) + "\""), std::string::npos);
  }
  // "after" is labelled as the eq. 29 prediction.
  EXPECT_NE(c.html.find("after, predicted (eq. 29)"), std::string::npos);
  EXPECT_EQ(c.html.find("measured</text>"), std::string::npos);
}

TEST(ReportPage, NoNanInfAndSelfContained) {
  const std::string& html = public_case().html;
  static const std::regex nonfinite(R"((^|[^A-Za-z])(nan|inf|infinity)([^A-Za-z]|$))", std::regex::icase);
  std::smatch m;
  EXPECT_FALSE(std::regex_search(html, m, nonfinite)) << "found '" << m.str() << "'";
  scantwin::test::expect_lacks(html, {"http://", "https://", "<script", "<link", "@import", "<img", "src="});
  static const std::regex external_url(R"(url\((?!#))");
  EXPECT_FALSE(std::regex_search(html, external_url));
  EXPECT_LT(html.size(), 1500000u) << "page too large: decimation not effective";
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\">"), std::string::npos);
}

TEST(ReportPage, NumbersMatchTheReferenceAnswerOfThePublicCase) {
  const Case& c = public_case();
  const auto& e = c.expected;
  const std::string& html = c.html;
  char buf[64];
  // Filter frequency (peak of the region-averaged x error spectrum), Hz with 4 decimals.
  std::snprintf(buf, sizeof buf, "%.4f Hz", e["f_peak_hz"].get<double>());
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  std::snprintf(buf, sizeof buf, "%.4f rad/s", e["omega_rad_s"].get<double>());
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  // alpha without filter (closed form of the reference), 5 significant digits.
  std::snprintf(buf, sizeof buf, "%.5g 1/count", e["alpha_plain"].get<double>());
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  // x RMS without filter over the four regions.
  std::snprintf(buf, sizeof buf, "<td>x</td><td>%.3f</td>", e["rms_x_without"].get<double>());
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  // Designed alpha within the reference's acceptance (>= 0.97 alpha*) and shown.
  EXPECT_GE(c.report.alpha, 0.97 * e["alpha_star"].get<double>());
  std::snprintf(buf, sizeof buf, "%.5g 1/count", c.result.alpha.value);
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  // Peak gain in dB = 20 log10(rho/eta).
  std::snprintf(buf, sizeof buf, "%.2f dB", 20.0 * std::log10(c.result.filter.rho / c.result.filter.eta));
  EXPECT_NE(html.find(buf), std::string::npos) << buf;
  // Active constraints of the reference (eq. 19 near 7.6 Hz, eq. 20 near 34 Hz) are listed.
  auto active_f = [&](const std::string& name) {
    const std::size_t a = html.find(name + "</td><td>");
    return a == std::string::npos ? -1.0 : std::stod(html.substr(a + name.size() + 9, 12));
  };
  EXPECT_NEAR(active_f("eq. 19: |S W<sub>S</sub>| ≤ 1"), 7.6, 0.15);
  EXPECT_NEAR(active_f("eq. 20: outside the g<sub>m</sub>/Φ<sub>m</sub> circle"), 34.0, 1.0);
  // Provenance names the files and the axis.
  EXPECT_NE(html.find("<code>plant.csv</code>"), std::string::npos);
  EXPECT_NE(html.find("<code>errors.csv</code>"), std::string::npos);
  EXPECT_NE(html.find("<th>designed axis</th><td><code>x</code>"), std::string::npos);
}

TEST(ReportPage, NyquistCircleAndFilterMarkerAtHandComputedPixels) {
  const Case& c = public_case();
  // Eqs. 14-15 for g_m = 4 dB, Phi_m = 20 deg, computed here independently.
  const double gm = std::pow(10.0, 4.0 / 20.0), pm = 20.0 * M_PI / 180.0;
  const double sigma = (gm * gm - 1) / (2 * gm * (gm * std::cos(pm) - 1));
  const double rm = ((gm - 1) * (gm - 1) + 2 * gm * (1 - std::cos(pm))) / (2 * gm * (gm * std::cos(pm) - 1));
  // Nyquist panel (a): 470 x 476 px, margins 56/14/30/46 -> area x 56..456 (4 units), y 430..30 (4 units).
  char buf[160];
  std::snprintf(buf, sizeof buf, "<ellipse cx=\"%.1f\" cy=\"%.1f\" rx=\"%.1f\" ry=\"%.1f\"", 56 + (-sigma + 3) * 100,
                430.0 - 2.0 * 100, rm * 100, rm * 100);
  EXPECT_NE(figure_body(c.html, "fig-nyquist").find(buf), std::string::npos) << buf;
  // Sensitivity plot: 900 px wide, margins 66/16 -> area x 66..884, log x from 1 to 500 Hz.
  const double f = c.result.filter.omega_rad_s / (2 * M_PI);
  std::snprintf(buf, sizeof buf, "<path class=\"ref\" d=\"M%.1f ", 66 + 818 * std::log10(f) / std::log10(500.0));
  EXPECT_NE(figure_body(c.html, "fig-sensitivity").find(buf), std::string::npos) << buf;
  // -1 point marker ("plus") centred at (-1, 0): x = 56 + 2 * 100 = 256, y = 230.
  EXPECT_NE(figure_body(c.html, "fig-nyquist").find("<path class=\"marker\" d=\"M250.5 230.0H261.5M256.0 224.5V235.5\""),
            std::string::npos);
}

TEST(ReportInputData, SensitivityDataAgreesWithDirectClosedLoopAtEveryPoint) {
  const Case& c = public_case();
  const auto& fd = c.report.frequency;
  ASSERT_EQ(fd.freq_hz.size(), c.input.plant.size());
  ASSERT_EQ(fd.loop_with.size(), fd.freq_hz.size());
  for (std::size_t k = 0; k < fd.freq_hz.size(); k += 37) {
    // Independent: P_xx C_x F(j w) with eq. 1 written out here.
    const double w = 2 * M_PI * fd.freq_hz[k], om = c.result.filter.omega_rad_s;
    const std::complex<double> s(0.0, w);
    const std::complex<double> F = (s * s + 2.0 * c.result.filter.rho * om * s + om * om) / (s * s + 2.0 * c.result.filter.eta * om * s + om * om);
    const std::complex<double> L0 = c.input.plant.P[k](0, 0) * c.input.controller.C[k](0);
    EXPECT_NEAR(std::abs(fd.loop_without[k] - L0), 0.0, 1e-12 * std::abs(L0));
    EXPECT_NEAR(std::abs(fd.loop_with[k] - L0 * F), 0.0, 1e-9 * std::abs(L0 * F));
    EXPECT_DOUBLE_EQ(fd.disturbance[k], (*c.input.disturbance).amplitude[k](0));
  }
  // Eq. 13 holds on the page's data: |S| <= 1/|W_S| with the designed alpha.
  for (std::size_t k = 0; k < fd.freq_hz.size(); ++k)
    EXPECT_LE(c.report.alpha * fd.disturbance[k] / std::abs(1.0 + fd.loop_with[k]), 1.0 + 1e-9) << fd.freq_hz[k];
  // Regions: before equals the record, RMS pooled = sqrt(mean e^2) computed here.
  double ss = 0;
  std::size_t n = 0;
  for (const auto& r : c.report.regions)
    for (double v : r.before) ss += v * v, ++n;
  EXPECT_NEAR((*c.report.rms_before)[0], std::sqrt(ss / n), 1e-9);
  EXPECT_NEAR((*c.report.rms_before)[0], c.expected["rms_x_without"].get<double>(), 1e-6);
  ASSERT_TRUE(c.report.rms_after);
  EXPECT_LT((*c.report.rms_after)[0], 0.5 * (*c.report.rms_before)[0]);  // the filter helps (reference: -74 %)
}

TEST(ReportInputData, MeasuredAfterIsLabelledMeasuredAndUsed) {
  const Case& c = public_case();
  scantwin::ScanRecord measured = c.input.errors;
  for (auto& r : measured.regions) r.error *= 0.5;  // a "measured" scan with half the error everywhere
  const sr::ReportInput in = sr::make_report_input(c.input, c.options, c.result, {}, &measured);
  EXPECT_EQ(in.after_kind, sr::AfterKind::Measured);
  for (int a = 0; a < 6; ++a) EXPECT_NEAR((*in.rms_after)[a], 0.5 * (*in.rms_before)[a], 1e-9 * (*in.rms_before)[a]);
  // Spectrum is linear in the data: after = 0.5 before at every bin.
  for (std::size_t b = 0; b < in.regions[0].spectrum_before.size(); b += 11)
    EXPECT_NEAR(in.regions[0].spectrum_after[b], 0.5 * in.regions[0].spectrum_before[b], 1e-9);
  const std::string html = sr::render_html_report(in);
  keep_artifact("report_measured.html", html);
  EXPECT_NE(html.find("after, measured"), std::string::npos);
  EXPECT_EQ(html.find("predicted (eq. 29)"), std::string::npos);
  EXPECT_NE(html.find("−50.0 %"), std::string::npos);
  // Mismatched regions are the caller's mistake.
  scantwin::ScanRecord wrong = measured;
  wrong.regions.pop_back();
  EXPECT_THROW(sr::make_report_input(c.input, c.options, c.result, {}, &wrong), std::invalid_argument);
}

TEST(ReportInputData, FromFilterFileRecomputesMarginsAndAlphaPlain) {
  const Case& c = public_case();
  const fs::path dir = temp_dir("filterfile");
  const std::string path = (dir / "filter.json").string();
  io::write_file_atomically(path, sd::result_to_json(c.result).dump(2));
  const io::FilterResultFile f = io::read_filter_json(path);
  sd::DesignInput in = c.input;
  const sr::ReportInput r = sr::make_report_input(in, c.options, f, {"p", "c", "e", "d", "filter.json", "", ""});
  EXPECT_NEAR(r.alpha_plain, c.expected["alpha_plain"].get<double>(), 1e-9);
  EXPECT_TRUE(r.constraints_hold);
  ASSERT_TRUE(r.margins_with.phase_margin_deg && c.result.constraints.margins.phase_margin_deg);
  EXPECT_NEAR(*r.margins_with.phase_margin_deg, *c.result.constraints.margins.phase_margin_deg, 1e-9);
  EXPECT_NEAR(r.margins_with.min_circle_distance, c.result.constraints.margins.min_circle_distance, 1e-12);
  EXPECT_EQ(r.status, "feasible");
  EXPECT_GT(r.timings_s.size(), 3u);  // design timings from the file + report time
  // The same figures as from the result.
  EXPECT_EQ(sr::figure_census(sr::render_html_report(r)).size(), 6u);
  // Axis mismatch is a caller error.
  in.axis = 1;
  EXPECT_THROW(sr::make_report_input(in, c.options, f), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(ReportInputData, NoFeasibleFilterShowsTheUnchangedLoop) {
  const Case& c = public_case();
  io::FilterResultFile f;
  f.axis = "x";
  f.filter.omega_rad_s = c.result.filter.omega_rad_s;
  f.feasible = false;
  f.extra["status"] = "infeasible";
  f.extra["reason"] = "no peak filter meets eqs. 19-22 at the lower end of the bracket";
  const sr::ReportInput r = sr::make_report_input(c.input, c.options, f);
  EXPECT_FALSE(r.has_filter);
  EXPECT_TRUE(r.frequency.loop_with.empty());
  EXPECT_FALSE(r.rms_after);
  const std::string html = sr::render_html_report(r);
  keep_artifact("report_infeasible.html", html);
  EXPECT_NE(html.find("No feasible peak filter."), std::string::npos);
  EXPECT_EQ(html.find("|S| with filter"), std::string::npos);
  const auto census = sr::figure_census(html);
  ASSERT_EQ(census.size(), 5u);
  for (const auto& fc : census) EXPECT_GT(fc.paths + fc.bars, 0) << fc.id;
  EXPECT_EQ(census[4].bars, 6);
  static const std::regex nonfinite(R"((^|[^A-Za-z])(nan|inf)([^A-Za-z]|$))", std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, nonfinite));
}

TEST(ReportInputData, ValidateNamesTheInconsistency) {
  sr::ReportInput r = public_case().report;
  r.frequency.lambda.pop_back();
  try {
    r.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda"), std::string::npos) << e.what();
  }
  r = public_case().report;
  r.filter.eta = r.filter.rho * 2;  // a notch is not a peak filter
  EXPECT_THROW(r.validate(), std::invalid_argument);
  r = public_case().report;
  r.regions.clear();
  EXPECT_THROW(sr::render_html_report(r), std::invalid_argument);
}

TEST(ReportCommand, WritesThePageAndRejectsBadInputWithOneLine) {
  const Case& c = public_case();
  const fs::path dir = temp_dir("cli");
  const std::string filter = (dir / "filter.json").string();
  io::write_file_atomically(filter, sd::result_to_json(c.result).dump(2));
  const std::string out = (dir / "report.html").string();
  auto run = [](std::vector<std::string> args, std::string* err_text) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    std::ostringstream o, e;
    const int rc = sr::run_report_command(static_cast<int>(argv.size()), argv.data(), o, e);
    *err_text = e.str();
    return rc;
  };
  std::string err;
  const std::vector<std::string> good = {"report", "--plant", kCase + "plant.csv", "--controller", kCase + "controller.csv",
                                         "--errors", kCase + "errors.csv", "--disturbance", kCase + "disturbance.csv",
                                         "--config", kCase + "design.yaml", "--filter", filter, "--axis", "x", "--out", out};
  ASSERT_EQ(run(good, &err), 0) << err;
  ASSERT_TRUE(fs::exists(out));
  std::ifstream in(out);
  std::stringstream page;
  page << in.rdbuf();
  EXPECT_EQ(sr::figure_census(page.str()).size(), 6u);
  EXPECT_NE(page.str().find("<code>" + filter + "</code>"), std::string::npos);

  // Bad plant file: exit 2, one line naming the file, no output.
  const std::string bad_plant = (dir / "plant_bad.csv").string();
  { std::ofstream(bad_plant) << "f_hz,nonsense\n1,2\n"; }
  const std::string out2 = (dir / "report2.html").string();
  auto args = good;
  args[2] = bad_plant;
  args.back() = out2;
  EXPECT_EQ(run(args, &err), 2);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("plant_bad.csv:"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out2));
  // Axis not matching the filter file.
  args = good;
  args[14] = "y";
  args.back() = out2;
  EXPECT_EQ(run(args, &err), 2);
  EXPECT_NE(err.find("filter is for axis 'x'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out2));
  // Missing required flag.
  EXPECT_EQ(run({"report", "--plant", kCase + "plant.csv", "--out", out2}, &err), 2);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out2));
  fs::remove_all(dir);
}
