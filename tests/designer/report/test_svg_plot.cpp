// svg_plot: scales, ticks and number labels against hand-computed values; data -> pixel mapping of a
// known polyline read back from the SVG; decimation keeps the envelope and respects the budget.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "designer/report/svg_plot.h"

namespace s = scantwin::report::svg;

namespace {

std::vector<std::string> labels(const std::vector<s::Tick>& t) {
  std::vector<std::string> out;
  for (const auto& x : t)
    if (!x.label.empty()) out.push_back(x.label);
  return out;
}

// All d="..." of <path class="trace"> in order.
std::vector<std::string> trace_paths(const std::string& svg) {
  std::vector<std::string> out;
  static const std::regex re(R"re(<path class="trace" d="([^"]*)")re");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

// Parses "M1 2L3 4..." into points.
std::vector<s::Point> parse_d(const std::string& d, int* moves = nullptr) {
  std::vector<s::Point> pts;
  static const std::regex re(R"(([ML])(-?[0-9.]+) (-?[0-9.]+))");
  int m = 0;
  for (auto it = std::sregex_iterator(d.begin(), d.end(), re); it != std::sregex_iterator(); ++it) {
    if ((*it)[1] == "M") ++m;
    pts.push_back({std::stod((*it)[2]), std::stod((*it)[3])});
  }
  if (moves) *moves = m;
  return pts;
}

}  // namespace

TEST(SvgScale, LinearAndLogMapping) {
  const s::Scale lin(s::ScaleKind::Linear, 0.0, 10.0, 100.0, 200.0);
  EXPECT_DOUBLE_EQ(lin.to_px(2.5), 125.0);
  EXPECT_DOUBLE_EQ(lin.to_px(0.0), 100.0);
  EXPECT_DOUBLE_EQ(lin.to_px(10.0), 200.0);
  EXPECT_DOUBLE_EQ(lin.to_px(-5.0), 50.0);  // extrapolates (clipping is the plot's job)
  const s::Scale y(s::ScaleKind::Linear, 0.0, 1.0, 300.0, 100.0);  // y axis: bottom pixel first
  EXPECT_DOUBLE_EQ(y.to_px(0.25), 250.0);
  const s::Scale lg(s::ScaleKind::Log10, 1.0, 100.0, 0.0, 200.0);
  EXPECT_NEAR(lg.to_px(10.0), 100.0, 1e-12);
  EXPECT_NEAR(lg.to_px(std::sqrt(10.0)), 50.0, 1e-12);
  EXPECT_NEAR(lg.to_px(100.0), 200.0, 1e-12);
  EXPECT_FALSE(lg.representable(0.0));
  EXPECT_FALSE(lg.representable(-1.0));
  EXPECT_FALSE(lin.representable(NAN));
  EXPECT_TRUE(lin.representable(-1.0));
  EXPECT_THROW(s::Scale(s::ScaleKind::Linear, 1.0, 1.0, 0, 1), std::invalid_argument);
  EXPECT_THROW(s::Scale(s::ScaleKind::Log10, 0.0, 10.0, 0, 1), std::invalid_argument);
  EXPECT_THROW(s::Scale(s::ScaleKind::Linear, 0.0, NAN, 0, 1), std::invalid_argument);
}

TEST(SvgTicks, NiceStepIs125TimesPowerOfTen) {
  EXPECT_DOUBLE_EQ(s::nice_step(10.0, 5), 2.0);     // 2.0 exactly
  EXPECT_DOUBLE_EQ(s::nice_step(7.0, 6), 2.0);      // raw 1.17 -> 2
  EXPECT_DOUBLE_EQ(s::nice_step(100.0, 4), 50.0);   // raw 25 -> 50
  EXPECT_NEAR(s::nice_step(0.3, 3), 0.1, 1e-15);    // raw 0.1 -> 0.1
  EXPECT_DOUBLE_EQ(s::nice_step(4.0, 7), 1.0);      // raw 0.571 -> 1
  EXPECT_DOUBLE_EQ(s::nice_step(9.0, 1), 10.0);
  EXPECT_THROW(s::nice_step(0.0, 5), std::invalid_argument);
}

TEST(SvgTicks, LinearTicksHandComputed) {
  EXPECT_EQ(labels(s::linear_ticks(-3.0, 1.0, 7)), (std::vector<std::string>{"-3", "-2", "-1", "0", "1"}));
  EXPECT_EQ(labels(s::linear_ticks(0.0, 97.0, 5)), (std::vector<std::string>{"0", "20", "40", "60", "80"}));
  // 0 must print as "0", not "-0" or "5.55e-17".
  EXPECT_EQ(labels(s::linear_ticks(-0.3, 0.3, 6)),
            (std::vector<std::string>{"-0.3", "-0.2", "-0.1", "0", "0.1", "0.2", "0.3"}));
  EXPECT_EQ(labels(s::linear_ticks(-60.0, 20.0, 6)),
            (std::vector<std::string>{"-60", "-40", "-20", "0", "20"}));
  const auto t = s::linear_ticks(0.05, 0.35, 3);  // step 0.1: 0.1, 0.2, 0.3
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[0].value, 0.1, 1e-15);
  EXPECT_NEAR(t[2].value, 0.3, 1e-15);
}

TEST(SvgTicks, LogTicksLabel125UpToThreeDecades) {
  const auto t = s::log_ticks(1.0, 500.0);
  EXPECT_EQ(labels(t), (std::vector<std::string>{"1", "2", "5", "10", "20", "50", "100", "200", "500"}));
  EXPECT_EQ(t.size(), 9u + 9u + 5u);  // 1..9, 10..90, 100..500
  int majors = 0;
  for (const auto& x : t) majors += x.major;
  EXPECT_EQ(majors, 3);  // 1, 10, 100
  // Five decades: decades only.
  EXPECT_EQ(labels(s::log_ticks(1e-2, 1e3)), (std::vector<std::string>{"0.01", "0.1", "1", "10", "100", "1000"}));
  EXPECT_EQ(labels(s::log_ticks(1e-7, 1e-5)).back(), "1e-5");
  // Less than a decade with a single 1/2/5 inside: every integer multiple is labelled.
  EXPECT_EQ(labels(s::log_ticks(3.0, 7.0)), (std::vector<std::string>{"3", "4", "5", "6", "7"}));
  EXPECT_THROW(s::log_ticks(0.0, 1.0), std::invalid_argument);
}

TEST(SvgTicks, NumberFormat) {
  EXPECT_EQ(s::format_number(0.0), "0");
  EXPECT_EQ(s::format_number(0.5), "0.5");
  EXPECT_EQ(s::format_number(-20.0), "-20");
  EXPECT_EQ(s::format_number(1500.0), "1500");
  EXPECT_EQ(s::format_number(1e-5), "1e-5");
  EXPECT_EQ(s::format_number(2e6), "2e6");
  EXPECT_EQ(s::format_number(123456.0), "1.23e5");
  EXPECT_EQ(s::format_number(9.999e5), "1e6");  // mantissa rounding to 10 moves the exponent
  EXPECT_EQ(s::escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
}

TEST(SvgPlot, KnownPolylineMapsToHandComputedPixels) {
  // Plot area: x 50..390 px, y 270 (bottom) .. 20 (top).
  s::Plot p("t1", 400, 300, {"x [s]", s::ScaleKind::Linear, 0.0, 10.0}, {"y [count]", s::ScaleKind::Linear, 0.0, 100.0});
  p.set_margins(50, 10, 20, 30);
  p.line({0.0, 5.0, 10.0}, {0.0, 50.0, 100.0}, {"#000000", 1.0});
  const auto d = trace_paths(p.svg());
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "M50.0 270.0L220.0 145.0L390.0 20.0");

  s::Plot q("t2", 400, 300, {"f [Hz]", s::ScaleKind::Log10, 1.0, 100.0}, {"a [dB]", s::ScaleKind::Linear, -20.0, 20.0});
  q.set_margins(50, 10, 20, 30);
  q.line({1.0, 10.0, 100.0}, {-20.0, 0.0, 20.0}, {"#000000", 1.0});
  EXPECT_EQ(trace_paths(q.svg())[0], "M50.0 270.0L220.0 145.0L390.0 20.0");
  // Axis labels and clip path are present.
  const std::string svg = q.svg();
  EXPECT_NE(svg.find(">f [Hz]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">a [dB]</text>"), std::string::npos);
  EXPECT_NE(svg.find("clip-path=\"url(#t2-clip)\""), std::string::npos);
}

TEST(SvgPlot, NonFiniteAndNonPositiveLogPointsBreakTheLine) {
  s::Plot p("t3", 400, 300, {"f [Hz]", s::ScaleKind::Log10, 1.0, 100.0}, {"y", s::ScaleKind::Linear, 0.0, 1.0});
  p.line({1.0, 2.0, 3.0, 4.0, 0.0, 6.0, 7.0}, {0.1, 0.2, NAN, 0.4, 0.5, 0.6, INFINITY}, {"#000000", 1.0});
  const std::string svg = p.svg();
  int moves = 0;
  const auto pts = parse_d(trace_paths(svg).at(0), &moves);
  EXPECT_EQ(moves, 3);           // runs {1,2}, {4}, {6}
  EXPECT_EQ(pts.size(), 4u);
  static const std::regex bad("nan|inf", std::regex::icase);
  EXPECT_FALSE(std::regex_search(svg, bad));
}

TEST(SvgPlot, DiscRadiusFollowsPixelScale) {
  // x: 340 px for 4 units (85 px/unit), y: 250 px for 4 units (62.5 px/unit).
  s::Plot p("t4", 400, 300, {"Re", s::ScaleKind::Linear, -3.0, 1.0}, {"Im", s::ScaleKind::Linear, -2.0, 2.0});
  p.set_margins(50, 10, 20, 30);
  p.disc(-1.0, 0.0, 1.0, {"#000000", 1.0}, "none", 0.0);
  const std::string svg = p.svg();
  EXPECT_NE(svg.find("<ellipse cx=\"220.0\" cy=\"145.0\" rx=\"85.0\" ry=\"62.5\""), std::string::npos) << svg;
  s::Plot lg("t5", 400, 300, {"f", s::ScaleKind::Log10, 1.0, 10.0}, {"y", s::ScaleKind::Linear, 0.0, 1.0});
  EXPECT_THROW(lg.disc(1.0, 0.0, 1.0, {}, "none", 0.0), std::invalid_argument);
}

TEST(SvgDecimation, FunctionKeepsEnvelopeWithinBudget) {
  const std::size_t n = 100000;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = static_cast<double>(i) / n;
    y[i] = std::sin(2 * M_PI * 37.0 * x[i]);
  }
  y[54321] = 3.0;  // a one-sample spike must survive
  s::Plot p("t6", 800, 300, {"t [s]", s::ScaleKind::Linear, 0.0, 1.0}, {"e", s::ScaleKind::Linear, -4.0, 4.0});
  const std::size_t drawn = p.line(x, y, {"#000000", 1.0});
  EXPECT_LE(drawn, 2000u);
  const auto pts = parse_d(trace_paths(p.svg()).at(0));
  EXPECT_EQ(pts.size(), drawn);
  double ymin = 1e9;
  for (const auto& q : pts) ymin = std::min(ymin, q.y);  // smallest pixel y = largest value
  EXPECT_NEAR(ymin, p.y_scale().to_px(3.0), 0.051);
  // Direct: the pixel-column envelope.
  std::vector<s::Point> px(n);
  for (std::size_t i = 0; i < n; ++i) px[i] = {i * 0.001, y[i]};
  const auto dec = s::decimate_function(px, 500);
  EXPECT_LE(dec.size(), 500u);
  double mx = -1e9, mn = 1e9;
  for (const auto& q : dec) mx = std::max(mx, q.y), mn = std::min(mn, q.y);
  EXPECT_DOUBLE_EQ(mx, 3.0);
  EXPECT_NEAR(mn, -1.0, 1e-6);
  EXPECT_DOUBLE_EQ(dec.front().x, px.front().x);
  EXPECT_DOUBLE_EQ(dec.back().x, px.back().x);
}

TEST(SvgDecimation, CurveDropsSubPixelStepsAndRespectsBudget) {
  std::vector<s::Point> pts;
  for (int i = 0; i <= 1000; ++i) pts.push_back({i * 0.125, 0.0});  // 1/8 px apart (exact in binary)
  const auto d = s::decimate_curve(pts, 2000, 0.5);
  ASSERT_GE(d.size(), 2u);
  EXPECT_EQ(d.size(), 251u);  // every 4th of points 0..996 (250), then the last point (1000) kept always
  for (std::size_t i = 1; i + 1 < d.size(); ++i) EXPECT_GE(d[i].x - d[i - 1].x, 0.5 - 1e-9);
  std::vector<s::Point> wide;
  for (int i = 0; i < 10000; ++i) wide.push_back({i * 1.0, 0.0});
  EXPECT_LE(s::decimate_curve(wide, 300).size(), 300u);
}

TEST(SvgBars, HeightsProportionalToValues) {
  const std::string svg = s::grouped_bar_chart("b1", 600, 300, {"x", "y"}, {{"before", "#111111", {10.0, 4.0}},
                                                                           {"after", "#222222", {5.0, 2.0}}},
                                               "RMS [count]", "axis", {"-50 %", "-50 %"});
  static const std::regex re(R"re(<rect class="bar" x="[0-9.]+" y="[0-9.]+" width="[0-9.]+" height="([0-9.]+)")re");
  std::vector<double> h;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    h.push_back(std::stod((*it)[1]));
  ASSERT_EQ(h.size(), 4u);  // order: x before, x after, y before, y after
  EXPECT_NEAR(h[0] / h[1], 2.0, 0.05);
  EXPECT_NEAR(h[0] / h[2], 2.5, 0.05);
  EXPECT_NEAR(h[2] / h[3], 2.0, 0.1);
  EXPECT_NE(svg.find("-50 %"), std::string::npos);
  EXPECT_THROW(s::grouped_bar_chart("b2", 600, 300, {"x"}, {{"a", "#000", {NAN}}}, "y", "x"), std::invalid_argument);
}
