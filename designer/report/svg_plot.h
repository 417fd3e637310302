// A small, dependency-free SVG plotting helper for the self-contained HTML report.
//
// Data -> pixel mapping: a Scale maps [lo, hi] (data units) linearly, or linearly in log10 for a log
// axis, onto [p0, p1] (pixels; for a y axis p0 is the BOTTOM of the plot area, so p0 > p1).
// Ticks: "nice" steps 1, 2, 5 x 10^k (linear), and 1, 2, 5 x 10^k labels on log axes spanning up to
// three decades (decades only above that, with 2..9 as unlabelled minor ticks).
// Traces are decimated to at most `max_points` (default 2000) so the page stays small:
//   * function traces (y over increasing x): min and max of y per pixel column (the envelope a
//     display at this resolution shows), in x order;
//   * parametric curves (Nyquist): points closer than 0.5 px to the last kept one are dropped, then a
//     uniform stride if still too many.
// Non-finite points (and points <= 0 on a log axis) break the polyline instead of producing "nan".
// Everything outside the plot area is clipped (clipPath per plot; ids derive from the plot id).
// The <svg> elements are meant to be inlined in HTML5 (no xmlns attribute, so the page has no URL in it).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace scantwin::report::svg {

enum class ScaleKind { Linear, Log10 };

struct Scale {
  ScaleKind kind = ScaleKind::Linear;
  double lo = 0.0, hi = 1.0;  // data range (lo < hi; lo > 0 for Log10)
  double p0 = 0.0, p1 = 1.0;  // pixel positions of lo and hi
  // Throws std::invalid_argument for an empty/inverted range or a non-positive log range.
  Scale(ScaleKind kind, double lo, double hi, double p0, double p1);
  Scale() = default;
  bool representable(double v) const;  // finite, and > 0 on a log axis
  double to_px(double v) const;        // requires representable(v)
};

struct Tick {
  double value = 0.0;
  std::string label;  // empty for a minor tick
  bool major = true;
};

// The 1, 2, 5 x 10^k step closest above span / target (span > 0, target >= 1).
double nice_step(double span, int target);
// Ticks at multiples of nice_step(hi - lo, target) inside [lo, hi] (with a tolerance of 1e-9 step).
std::vector<Tick> linear_ticks(double lo, double hi, int target = 6);
// Log ticks in [lo, hi] (0 < lo < hi): see the header comment.
std::vector<Tick> log_ticks(double lo, double hi);
// Shortest readable label: "0", "0.5", "20", "1500", "1e-05", "2e+06" (at most 4 significant digits;
// values within 1e-12 of a step multiple of zero print "0").
std::string format_number(double v);
// XML-escaped text (& < > " ').
std::string escape(const std::string& text);

struct Point {
  double x = 0.0, y = 0.0;
};

// Min/max per pixel column for a function trace, given pixel x of every point (increasing) and pixel y.
// Keeps first and last point; result has at most max_points points (>= 4).
std::vector<Point> decimate_function(const std::vector<Point>& px, std::size_t max_points = 2000);
// Parametric curve decimation in pixel space (see header comment).
std::vector<Point> decimate_curve(const std::vector<Point>& px, std::size_t max_points = 2000,
                                  double min_distance_px = 0.5);

struct Style {
  Style() = default;
  Style(std::string c, double w = 1.6, std::string d = "", double o = 1.0)
      : color(std::move(c)), width(w), dash(std::move(d)), opacity(o) {}
  std::string color = "#0072B2";
  double width = 1.6;
  std::string dash;        // SVG stroke-dasharray, empty = solid
  double opacity = 1.0;
};

struct AxisSpec {
  std::string label;  // with units, e.g. "frequency f [Hz]"
  ScaleKind kind = ScaleKind::Linear;
  double lo = 0.0, hi = 1.0;
};

enum class LegendPos { TopRight, TopLeft, BottomRight, BottomLeft, None };

// One plot area with axes, gridlines, ticks, traces and a legend. Sizes in pixels.
class Plot {
 public:
  // Throws std::invalid_argument for a bad id (must be [A-Za-z0-9_-]+), size or axis range.
  Plot(std::string id, double width, double height, AxisSpec x, AxisSpec y);

  void set_title(std::string title) { title_ = std::move(title); }
  void set_legend(LegendPos pos) { legend_pos_ = pos; }
  void set_margins(double left, double right, double top, double bottom);
  void set_max_points(std::size_t n) { max_points_ = n; }

  // y over increasing x (min/max decimation). Returns the number of points drawn.
  std::size_t line(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                   const std::string& legend = "");
  // Parametric curve (x_i, y_i) in data units (stride decimation in pixel space).
  std::size_t curve(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                    const std::string& legend = "");
  // Vertical / horizontal reference line across the plot area, with an optional label at its top/right.
  void vline(double x, const Style& style, const std::string& label = "", const std::string& legend = "");
  void hline(double y, const Style& style, const std::string& label = "", const std::string& legend = "");
  // Disc of radius r (data units) centred at (cx, cy); both axes must be linear (an ellipse when the
  // pixel scales differ). fill: colour or "none".
  void disc(double cx, double cy, double r, const Style& stroke, const std::string& fill, double fill_opacity);
  // Legend entry for a swatch (e.g. the family of discs).
  void legend_patch(const std::string& label, const std::string& fill, double fill_opacity,
                    const std::string& stroke);
  // Point marker: "plus", "cross", "dot".
  void marker(double x, double y, const std::string& shape, const Style& style, const std::string& label = "",
              const std::string& legend = "");

  const Scale& x_scale() const { return xs_; }
  const Scale& y_scale() const { return ys_; }
  double width() const { return width_; }
  double height() const { return height_; }
  const std::string& id() const { return id_; }

  // The plot as an SVG group translated by (x0, y0) (for small multiples in one <svg>).
  std::string group(double x0, double y0) const;
  // A complete <svg> element with this plot only.
  std::string svg(const std::string& aria_label = "") const;

 private:
  void rebuild_scales();
  std::size_t trace(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                    const std::string& legend, bool function);
  std::string path_data(const std::vector<Point>& pts) const;
  struct LegendEntry {
    std::string label;
    Style style;
    bool patch = false;
    std::string fill;
    double fill_opacity = 0.0;
    bool marker = false;
  };
  std::string id_, title_;
  double width_, height_;
  double ml_ = 66, mr_ = 16, mt_ = 30, mb_ = 46;
  AxisSpec xa_, ya_;
  Scale xs_, ys_;
  std::size_t max_points_ = 2000;
  LegendPos legend_pos_ = LegendPos::TopRight;
  std::vector<std::string> back_, body_, front_;  // clipped underlay, clipped traces, unclipped labels
  std::vector<LegendEntry> legend_;
};

// Several plots in one <svg> element: plots[i] drawn at offsets[i]; `extra` (SVG markup, e.g. a
// legend_row) is appended last.
std::string compose(const std::string& id, double width, double height, const std::vector<const Plot*>& plots,
                    const std::vector<Point>& offsets, const std::string& aria_label = "",
                    const std::string& extra = "");

// A one-line legend (line swatch + label per entry) starting at (x, y) (baseline of the text), for a
// figure of small multiples that share one legend.
std::string legend_row(const std::vector<std::pair<std::string, Style>>& entries, double x, double y);

struct BarGroup {
  std::string label;  // legend, e.g. "before"
  std::string color;
  std::vector<double> values;  // one per category (finite, >= 0)
};
// Grouped bar chart, y linear from 0, value printed above every bar; `annotations` (one per category,
// optional) printed above the group (e.g. "-74 %").
std::string grouped_bar_chart(const std::string& id, double width, double height,
                              const std::vector<std::string>& categories, const std::vector<BarGroup>& groups,
                              const std::string& y_label, const std::string& x_label,
                              const std::vector<std::string>& annotations = {});

}  // namespace scantwin::report::svg
