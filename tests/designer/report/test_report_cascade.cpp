// The report of a filter cascade (issue 20): every section of every filtered axis, the cascade's Bode
// plot, sensitivity and Nyquist with the whole cascade, alpha per added section. From a HAND-WRITTEN
// filter.json (docs/data-formats.md), checked against the closed forms of eq. 1 and the lead/lag
// written out here, and from a real cascade design (design_axes) whose stages the page must list.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "designer/core/design.h"
#include "designer/io/result_json.h"
#include "designer/report/report.h"
#include "tests/designer/report/public_case.h"
#include "tests/support/render_check.h"
#include "twin/io/data_files.h"

namespace sr = scantwin::report;
namespace sd = scantwin::designer;
namespace io = scantwin::io;
using cd = std::complex<double>;

namespace {

// Two peaks and a lead on x (the first peak is the single-filter keys'), one peak on y.
const char* kHandWritten = R"json({
  "axis": "x", "omega_rad_s": 41.04, "rho": 0.5, "eta": 0.04, "alpha": 0.09, "feasible": true,
  "status": "Feasible",
  "cascade": {
    "x": [{"kind": "peak", "omega_rad_s": 41.04, "rho": 0.5, "eta": 0.04, "line_omega_rad_s": 41.04},
          {"kind": "peak", "omega_rad_s": 47.12, "rho": 0.3, "eta": 0.03},
          {"kind": "lead", "w_z_rad_s": 150.0, "w_p_rad_s": 450.0}],
    "y": [{"kind": "peak", "omega_rad_s": 60.0, "rho": 0.2, "eta": 0.02}]
  },
  "cascade_design": {"x": {"alpha_single": 0.06, "stages": [
      {"what": "single filter (paper)", "alpha": 0.06, "sections": 1},
      {"what": "peak 2 at 7.50 Hz", "alpha": 0.075, "sections": 2},
      {"what": "compensator", "alpha": 0.09, "sections": 3}]}},
  "axes": {"x": {"feasible": true, "alpha": 0.09}, "y": {"feasible": true, "alpha": 0.02}}
})json";

// Eq. 1 and the lead/lag, written out (not the designer's functions).
cd peak(double w, double omega, double rho, double eta) {
  const cd s(0.0, w);
  return (s * s + 2.0 * rho * omega * s + omega * omega) / (s * s + 2.0 * eta * omega * s + omega * omega);
}
cd lead(double w, double wz, double wp) { return (1.0 + cd(0.0, w / wz)) / (1.0 + cd(0.0, w / wp)); }

std::string figure_body(const std::string& html, const std::string& id) {
  const std::size_t a = html.find("<figure id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  return html.substr(a, html.find("</figure>", a) - a);
}
std::string table_body(const std::string& html, const std::string& id) {
  const std::size_t a = html.find("<table id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  return html.substr(a, html.find("</table>", a) - a);
}
int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(ReportCascade, EverySectionOfEveryAxisFromAHandWrittenFilterJson) {
  const auto c = sr::testing::load_public_case();
  const io::FilterResultFile f = io::filter_result_from_json(io::parse_json_text(kHandWritten, "hand.json"), "hand.json");
  const sr::ReportInput r = sr::make_report_input(c.input, c.options, f, {"p", "c", "e", "d", "hand.json", "", ""});
  ASSERT_EQ(r.cascades.size(), 2u);
  EXPECT_EQ(r.cascades[0].axis, 0);
  EXPECT_EQ(r.cascades[1].axis, 1);
  ASSERT_EQ(r.cascades[0].sections.size(), 3u);
  ASSERT_EQ(r.cascades[1].sections.size(), 1u);
  EXPECT_DOUBLE_EQ(r.cascades[0].alpha, 0.09);
  EXPECT_DOUBLE_EQ(r.cascades[1].alpha, 0.02);
  ASSERT_EQ(r.cascades[0].stages.size(), 3u);
  EXPECT_DOUBLE_EQ(r.cascades[0].stages[1].alpha, 0.075);

  // The loops with the WHOLE cascade at every FRF point, against P_ll C_l times the closed forms.
  const auto& P = c.input.plant;
  const auto& C = c.input.controller;
  for (std::size_t k = 0; k < P.size(); ++k) {
    const double w = 2.0 * M_PI * P.freq_hz[k];
    const cd Lx = P.P[k](0, 0) * C.C[k](0);
    const cd Ly = P.P[k](1, 1) * C.C[k](1);
    const cd Fx = peak(w, 41.04, 0.5, 0.04) * peak(w, 47.12, 0.3, 0.03) * lead(w, 150.0, 450.0);
    const cd Fy = peak(w, 60.0, 0.2, 0.02);
    EXPECT_LE(std::abs(r.frequency.loop_with[k] - Lx * Fx), 1e-12 * std::abs(Lx * Fx)) << "x, point " << k;
    EXPECT_LE(std::abs(r.cascades[1].frequency.loop_without[k] - Ly), 1e-12 * std::abs(Ly)) << "y, point " << k;
    EXPECT_LE(std::abs(r.cascades[1].frequency.loop_with[k] - Ly * Fy), 1e-12 * std::abs(Ly * Fy)) << "y, point " << k;
  }
  // The eq. 29 prediction has y's filter in it: y's RMS changes (it would stay without it).
  ASSERT_TRUE(r.rms_after && r.rms_before);
  EXPECT_GT(std::abs((*r.rms_after)[1] - (*r.rms_before)[1]), 1e-6 * (*r.rms_before)[1]);

  const std::string html = sr::render_html_report(r);
  {  // kept for a look in a browser, as test_report.cpp's variants
    const std::filesystem::path dir = std::filesystem::path(SCANTWIN_BINARY_DIR) / "report_artifacts";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "report_cascade.html") << html;
  }
  const auto census = sr::figure_census(html);
  std::vector<std::string> ids;
  for (const auto& fc : census) {
    ids.push_back(fc.id);
    EXPECT_EQ(fc.empty_paths, 0) << fc.id;
    EXPECT_TRUE(fc.caption) << fc.id;
  }
  const std::vector<std::string> want = {"fig-sensitivity", "fig-nyquist", "fig-bode-x", "fig-bode-y", "fig-sensitivity-y",
                                         "fig-nyquist-y", "fig-error-time", "fig-spectrum", "fig-rms"};
  EXPECT_EQ(ids, want);
  // Bode: physical units on both axes, one dashed trace per section plus the whole cascade.
  const std::string bx = figure_body(html, "fig-bode-x");
  for (const char* label : {">magnitude |F| [dB]</text>", ">phase ∠F [deg]</text>", ">frequency f [Hz]</text>"})
    EXPECT_NE(bx.find(label), std::string::npos) << label;
  static const std::regex trace(R"(<path class="trace" d="M[^"]{200,}")");
  EXPECT_EQ(std::distance(std::sregex_iterator(bx.begin(), bx.end(), trace), std::sregex_iterator()), 2 * (3 + 1));
  // Legend: the peaks' frequency and gain rho/eta (0.5/0.04 = 21.94 dB; 0.3/0.03 = 20.00 dB), the lead's corners.
  EXPECT_NE(bx.find("peak 1: f = 6.532 Hz, ρ/η = 21.9 dB"), std::string::npos);
  EXPECT_NE(bx.find("peak 2: f = 7.499 Hz, ρ/η = 20.0 dB"), std::string::npos);
  EXPECT_NE(bx.find("lead: f_z = 23.87 Hz, f_p = 71.62 Hz"), std::string::npos);
  // The sensitivity and Nyquist of x are with the whole cascade, y has its own.
  EXPECT_NE(figure_body(html, "fig-sensitivity").find("|S| with the 2 peak filters + lead/lag"), std::string::npos);
  EXPECT_NE(figure_body(html, "fig-nyquist-y").find("L = P_ll C_l F (with the peak filter)"), std::string::npos);
  // Tables: four sections, the lead's largest phase asin((3 - 1)/(3 + 1)) = 30.0 deg at sqrt(150 450)/2 pi = 41.35 Hz.
  const std::string tc = table_body(html, "tab-cascade");
  EXPECT_EQ(count(tc, "<tr data-axis=\"x\">"), 3);
  EXPECT_EQ(count(tc, "<tr data-axis=\"y\">"), 1);
  EXPECT_NE(tc.find("30.0 deg at 41.350 Hz"), std::string::npos);
  EXPECT_NE(tc.find("high-f 9.54 dB"), std::string::npos);  // 20 log10(3)
  const std::string ts = table_body(html, "tab-stages");
  EXPECT_EQ(count(ts, "<tr data-axis=\"x\">"), 3);
  EXPECT_NE(ts.find("<td>compensator</td><td>3</td><td>0.09</td><td>1.5</td>"), std::string::npos);
  EXPECT_NE(ts.find("<td>peak 2 at 7.50 Hz</td><td>2</td><td>0.075</td><td>1.25</td>"), std::string::npos);
}

TEST(ReportCascade, AFilterJsonWhoseCascadeDisagreesWithItsSingleFilterIsRefusedByName) {
  const auto c = sr::testing::load_public_case();
  std::string text = kHandWritten;
  text.replace(text.find("\"rho\": 0.5, \"eta\": 0.04, \"line"), 10, "\"rho\": 0.6");  // cascade.x[0] rho 0.6
  const io::FilterResultFile f = io::filter_result_from_json(io::parse_json_text(text, "bad.json"), "bad.json");
  try {
    sr::make_report_input(c.input, c.options, f, {"p", "c", "e", "d", "bad.json", "", ""});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cascade.x[0]"), std::string::npos) << e.what();
  }
}

TEST(ReportCascade, ADesignedCascadeShowsAlphaPerAddedSection) {
  auto c = sr::testing::load_public_case();
  c.options.cascade.filters = 2;
  c.options.cascade.tune_omega = true;
  c.options.cascade.compensator = true;
  const sd::MultiAxisResult m = sd::design_axes(c.input, {0}, c.options);
  ASSERT_TRUE(m.axes.front().feasible()) << m.axes.front().reason;
  ASSERT_TRUE(m.axes.front().cascade);
  const sd::CascadeSummary& cs = *m.axes.front().cascade;
  const sr::ReportInput r = sr::make_report_input(c.input, c.options, m);
  ASSERT_EQ(r.cascades.size(), 1u);
  EXPECT_EQ(r.cascades[0].sections.size(), m.filters[0].size());
  ASSERT_EQ(r.cascades[0].stages.size(), cs.stages.size());
  const std::string html = sr::render_html_report(r);
  const std::string ts = table_body(html, "tab-stages");
  EXPECT_EQ(count(ts, "<tr data-axis=\"x\">"), static_cast<int>(cs.stages.size()));
  for (const sd::CascadeStage& st : cs.stages) {
    char a[64];
    std::snprintf(a, sizeof a, "<td>%d</td><td>%.5g</td>", st.sections, st.alpha);
    EXPECT_NE(ts.find(a), std::string::npos) << st.what << ": " << a;
  }
  // The design's cascade in filter.json, read back with the strict reader, makes the same page data.
  const io::FilterResultFile f =
      io::filter_result_from_json(sd::multi_result_to_json(m, true, ""), "multi.json");
  const sr::ReportInput rf = sr::make_report_input(c.input, c.options, f);
  ASSERT_EQ(rf.cascades.size(), 1u);
  ASSERT_EQ(rf.cascades[0].sections.size(), r.cascades[0].sections.size());
  for (std::size_t k = 0; k < r.frequency.loop_with.size(); ++k)
    EXPECT_EQ(rf.frequency.loop_with[k], r.frequency.loop_with[k]);
  EXPECT_EQ(rf.cascades[0].stages.size(), cs.stages.size());
  EXPECT_TRUE(rf.constraints_hold);  // eqs. 19-22 of the whole cascade, checked directly
}
