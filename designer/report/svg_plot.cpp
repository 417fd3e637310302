// SVG plotting helper (see svg_plot.h).
#include "designer/report/svg_plot.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace scantwin::report::svg {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
// Pixel coordinate, one decimal; far-off values clamped (they lie outside the clip area anyway).
std::string px(double v) { return fmt("%.1f", std::clamp(v, -1e4, 1e4)); }

std::string stroke_attrs(const Style& s) {
  std::string a = "stroke=\"" + escape(s.color) + "\" stroke-width=\"" + fmt("%.2g", s.width) + "\"";
  if (!s.dash.empty()) a += " stroke-dasharray=\"" + escape(s.dash) + "\"";
  if (s.opacity < 1.0) a += " stroke-opacity=\"" + fmt("%.2g", s.opacity) + "\"";
  return a;
}

bool valid_id(const std::string& id) {
  if (id.empty()) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

// Approximate text width for 11-12 px sans-serif (for legend boxes).
double text_width(const std::string& s, double font_px) {
  std::size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;  // count UTF-8 code points
  return 0.56 * font_px * static_cast<double>(n);
}

}  // namespace

// ---------------------------------------------------------------- scales and ticks

Scale::Scale(ScaleKind k, double l, double h, double a, double b) : kind(k), lo(l), hi(h), p0(a), p1(b) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
    throw std::invalid_argument("svg::Scale: need finite lo < hi (got " + format_number(lo) + ", " +
                                format_number(hi) + ")");
  if (kind == ScaleKind::Log10 && !(lo > 0.0))
    throw std::invalid_argument("svg::Scale: a log axis needs lo > 0 (got " + format_number(lo) + ")");
  if (!(std::isfinite(p0) && std::isfinite(p1) && p0 != p1))
    throw std::invalid_argument("svg::Scale: need two distinct finite pixel positions");
}

bool Scale::representable(double v) const {
  return std::isfinite(v) && (kind == ScaleKind::Linear || v > 0.0);
}

double Scale::to_px(double v) const {
  const double u = kind == ScaleKind::Linear ? (v - lo) / (hi - lo)
                                             : (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
  return p0 + u * (p1 - p0);
}

double nice_step(double span, int target) {
  if (!(span > 0.0) || !std::isfinite(span) || target < 1)
    throw std::invalid_argument("svg::nice_step: need span > 0 and target >= 1");
  const double raw = span / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw * (1.0 - 1e-12)) return m * p;
  return 10.0 * p;
}

std::vector<Tick> linear_ticks(double lo, double hi, int target) {
  if (!(lo < hi)) throw std::invalid_argument("svg::linear_ticks: need lo < hi");
  const double step = nice_step(hi - lo, target);
  std::vector<Tick> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  for (double i = first; i <= last; i += 1.0) {
    double v = i * step;
    if (std::abs(v) < 1e-9 * step) v = 0.0;
    ticks.push_back({v, format_number(v), true});
  }
  return ticks;
}

std::vector<Tick> log_ticks(double lo, double hi) {
  if (!(lo > 0.0 && lo < hi)) throw std::invalid_argument("svg::log_ticks: need 0 < lo < hi");
  const double decades = std::log10(hi / lo);
  const bool label_125 = decades <= 3.0 + 1e-9;
  std::vector<Tick> ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo))) - 1;
  const int k1 = static_cast<int>(std::ceil(std::log10(hi))) + 1;
  for (int k = k0; k <= k1; ++k) {
    const double p = std::pow(10.0, k);
    for (int m = 1; m <= 9; ++m) {
      const double v = m * p;
      if (v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9)) continue;
      const bool labelled = m == 1 || (label_125 && (m == 2 || m == 5));
      ticks.push_back({v, labelled ? format_number(v) : std::string(), m == 1});
    }
  }
  int labels = 0;
  for (const auto& t : ticks) labels += t.label.empty() ? 0 : 1;
  if (labels < 2)  // less than a decade with at most one labelled 1/2/5: label every tick
    for (auto& t : ticks) t.label = format_number(t.value);
  return ticks;
}

std::string format_number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "undefined" : (v > 0 ? "+infinite" : "-infinite");
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e-3 && a < 1e5) {
    std::string s = fmt("%.4g", v);
    return s;
  }
  // m e k without '+' and leading zeros: 1e-5, 2.5e6
  const int k = static_cast<int>(std::floor(std::log10(a)));
  double m = v / std::pow(10.0, k);
  std::string ms = fmt("%.3g", m);
  if (ms == "10" || ms == "-10") return fmt("%.3g", v / std::pow(10.0, k + 1)) + "e" + std::to_string(k + 1);
  return ms + "e" + std::to_string(k);
}

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

// ---------------------------------------------------------------- decimation

std::vector<Point> decimate_function(const std::vector<Point>& pts, std::size_t max_points) {
  max_points = std::max<std::size_t>(max_points, 4);
  if (pts.size() <= max_points) return pts;
  const std::size_t buckets = (max_points - 2) / 2;
  const double x0 = pts.front().x, x1 = pts.back().x;
  const double bw = std::max((x1 - x0) / static_cast<double>(buckets), 1e-9);
  std::vector<Point> out;
  out.reserve(max_points);
  out.push_back(pts.front());
  std::size_t i = 1;
  const std::size_t end = pts.size() - 1;  // last point is appended separately
  while (i < end) {
    const double b = std::floor((pts[i].x - x0) / bw);
    std::size_t j = i, imin = i, imax = i;
    while (j < end && std::floor((pts[j].x - x0) / bw) == b) {
      if (pts[j].y < pts[imin].y) imin = j;
      if (pts[j].y > pts[imax].y) imax = j;
      ++j;
    }
    if (imin == imax) {
      out.push_back(pts[imin]);
    } else {
      out.push_back(pts[std::min(imin, imax)]);
      out.push_back(pts[std::max(imin, imax)]);
    }
    i = j;
  }
  out.push_back(pts.back());
  if (out.size() > max_points) {  // floating-point bucket edges: never exceed the budget
    std::vector<Point> s;
    const double stride = static_cast<double>(out.size() - 1) / static_cast<double>(max_points - 1);
    for (std::size_t k = 0; k < max_points; ++k) s.push_back(out[static_cast<std::size_t>(std::round(k * stride))]);
    out.swap(s);
  }
  return out;
}

std::vector<Point> decimate_curve(const std::vector<Point>& pts, std::size_t max_points, double min_distance_px) {
  max_points = std::max<std::size_t>(max_points, 2);
  if (pts.size() <= 2) return pts;
  std::vector<Point> out;
  out.push_back(pts.front());
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const double dx = pts[i].x - out.back().x, dy = pts[i].y - out.back().y;
    if (dx * dx + dy * dy >= min_distance_px * min_distance_px) out.push_back(pts[i]);
  }
  out.push_back(pts.back());
  if (out.size() > max_points) {
    std::vector<Point> s;
    const double stride = static_cast<double>(out.size() - 1) / static_cast<double>(max_points - 1);
    for (std::size_t k = 0; k < max_points; ++k) s.push_back(out[static_cast<std::size_t>(std::round(k * stride))]);
    out.swap(s);
  }
  return out;
}

// ---------------------------------------------------------------- Plot

Plot::Plot(std::string id, double width, double height, AxisSpec x, AxisSpec y)
    : id_(std::move(id)), width_(width), height_(height), xa_(std::move(x)), ya_(std::move(y)) {
  if (!valid_id(id_)) throw std::invalid_argument("svg::Plot: id must be [A-Za-z0-9_-]+ (got '" + id_ + "')");
  if (!(width_ > 120 && height_ > 100 && width_ < 1e4 && height_ < 1e4))
    throw std::invalid_argument("svg::Plot '" + id_ + "': size must be within (120..1e4) x (100..1e4) px");
  rebuild_scales();
}

void Plot::set_margins(double left, double right, double top, double bottom) {
  ml_ = left, mr_ = right, mt_ = top, mb_ = bottom;
  rebuild_scales();
}

void Plot::rebuild_scales() {
  xs_ = Scale(xa_.kind, xa_.lo, xa_.hi, ml_, width_ - mr_);
  ys_ = Scale(ya_.kind, ya_.lo, ya_.hi, height_ - mb_, mt_);
}

std::string Plot::path_data(const std::vector<Point>& pts) const {
  std::string d;
  d.reserve(pts.size() * 14);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d += i == 0 ? "M" : "L";
    d += px(pts[i].x);
    d += ' ';
    d += px(pts[i].y);
  }
  return d;
}

namespace {
// Splits (x, y) into runs of points representable on both scales.
std::vector<std::vector<Point>> pixel_runs(const std::vector<double>& x, const std::vector<double>& y,
                                           const Scale& xs, const Scale& ys, bool clip_x) {
  if (x.size() != y.size()) throw std::invalid_argument("svg::Plot: x and y of a trace differ in length");
  std::vector<std::vector<Point>> runs(1);
  const double xlo = std::min(xs.lo, xs.hi), xhi = std::max(xs.lo, xs.hi);
  for (std::size_t i = 0; i < x.size(); ++i) {
    bool ok = xs.representable(x[i]) && ys.representable(y[i]);
    if (ok && clip_x) {  // keep points inside the x range and their direct neighbours (continuity)
      auto inside = [&](std::size_t j) { return x[j] >= xlo && x[j] <= xhi; };
      ok = inside(i) || (i > 0 && inside(i - 1)) || (i + 1 < x.size() && inside(i + 1));
    }
    if (ok) {
      runs.back().push_back({xs.to_px(x[i]), ys.to_px(y[i])});
    } else if (!runs.back().empty()) {
      runs.emplace_back();
    }
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}
}  // namespace

std::size_t Plot::trace(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                        const std::string& legend, bool function) {
  auto runs = pixel_runs(x, y, xs_, ys_, function);
  std::size_t total = 0;
  for (const auto& r : runs) total += r.size();
  std::string d;
  std::size_t drawn = 0;
  for (const auto& r : runs) {  // the point budget is shared by the runs in proportion to their size
    const std::size_t budget = std::max<std::size_t>(
        function ? 4 : 2, static_cast<std::size_t>(static_cast<double>(max_points_) * r.size() / total));
    const auto pts = function ? decimate_function(r, budget) : decimate_curve(r, budget);
    drawn += pts.size();
    d += path_data(pts);
  }
  if (!d.empty())
    body_.push_back("<path class=\"trace\" d=\"" + d + "\" fill=\"none\" " + stroke_attrs(style) +
                    " stroke-linejoin=\"round\"/>");
  if (!legend.empty()) legend_.push_back({legend, style, false, "", 0.0, false});
  return drawn;
}

std::size_t Plot::line(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                       const std::string& legend) {
  return trace(x, y, style, legend, true);
}

std::size_t Plot::curve(const std::vector<double>& x, const std::vector<double>& y, const Style& style,
                        const std::string& legend) {
  return trace(x, y, style, legend, false);
}

void Plot::vline(double x, const Style& style, const std::string& label, const std::string& legend) {
  if (!xs_.representable(x)) return;
  const double p = xs_.to_px(x);
  body_.push_back("<path class=\"ref\" d=\"M" + px(p) + " " + px(ys_.p0) + "V" + px(ys_.p1) + "\" fill=\"none\" " +
                  stroke_attrs(style) + "/>");
  if (!label.empty() && p >= xs_.p0 && p <= xs_.p1) {
    const bool right = p < (xs_.p0 + xs_.p1) / 2 || p + text_width(label, 11) + 4 < xs_.p1;
    front_.push_back("<text x=\"" + px(right ? p + 4 : p - 4) + "\" y=\"" + px(ys_.p1 + 12) +
                     "\" font-size=\"11\" fill=\"" + escape(style.color) + "\" text-anchor=\"" +
                     (right ? "start" : "end") + "\">" + escape(label) + "</text>");
  }
  if (!legend.empty()) legend_.push_back({legend, style, false, "", 0.0, false});
}

void Plot::hline(double y, const Style& style, const std::string& label, const std::string& legend) {
  if (!ys_.representable(y)) return;
  const double p = ys_.to_px(y);
  body_.push_back("<path class=\"ref\" d=\"M" + px(xs_.p0) + " " + px(p) + "H" + px(xs_.p1) + "\" fill=\"none\" " +
                  stroke_attrs(style) + "/>");
  if (!label.empty() && p <= ys_.p0 && p >= ys_.p1)
    front_.push_back("<text x=\"" + px(xs_.p1 - 4) + "\" y=\"" + px(p - 4) + "\" font-size=\"11\" fill=\"" +
                     escape(style.color) + "\" text-anchor=\"end\">" + escape(label) + "</text>");
  if (!legend.empty()) legend_.push_back({legend, style, false, "", 0.0, false});
}

void Plot::disc(double cx, double cy, double r, const Style& stroke, const std::string& fill, double fill_opacity) {
  if (xs_.kind != ScaleKind::Linear || ys_.kind != ScaleKind::Linear)
    throw std::invalid_argument("svg::Plot::disc: needs linear axes");
  if (!(std::isfinite(cx) && std::isfinite(cy) && std::isfinite(r) && r >= 0.0)) return;
  const double sx = std::abs(xs_.p1 - xs_.p0) / (xs_.hi - xs_.lo), sy = std::abs(ys_.p1 - ys_.p0) / (ys_.hi - ys_.lo);
  std::string e = "<ellipse cx=\"" + px(xs_.to_px(cx)) + "\" cy=\"" + px(ys_.to_px(cy)) + "\" rx=\"" +
                  px(r * sx) + "\" ry=\"" + px(r * sy) + "\" fill=\"" + escape(fill) + "\"";
  if (fill != "none") e += " fill-opacity=\"" + fmt("%.3g", fill_opacity) + "\"";
  e += stroke.color == "none" ? std::string(" stroke=\"none\"") : " " + stroke_attrs(stroke);
  e += "/>";
  back_.push_back(e);
}

void Plot::legend_patch(const std::string& label, const std::string& fill, double fill_opacity,
                        const std::string& stroke) {
  LegendEntry e{label, Style{stroke, 1.0, "", 1.0}, true, fill, fill_opacity, false};
  legend_.push_back(e);
}

void Plot::marker(double x, double y, const std::string& shape, const Style& style, const std::string& label,
                  const std::string& legend) {
  if (!xs_.representable(x) || !ys_.representable(y)) return;
  const double X = xs_.to_px(x), Y = ys_.to_px(y), s = 5.5;
  std::string m;
  if (shape == "plus")
    m = "<path class=\"marker\" d=\"M" + px(X - s) + " " + px(Y) + "H" + px(X + s) + "M" + px(X) + " " + px(Y - s) +
        "V" + px(Y + s) + "\" " + stroke_attrs(style) + "/>";
  else if (shape == "cross")
    m = "<path class=\"marker\" d=\"M" + px(X - s) + " " + px(Y - s) + "L" + px(X + s) + " " + px(Y + s) + "M" +
        px(X - s) + " " + px(Y + s) + "L" + px(X + s) + " " + px(Y - s) + "\" " + stroke_attrs(style) + "/>";
  else
    m = "<circle class=\"marker\" cx=\"" + px(X) + "\" cy=\"" + px(Y) + "\" r=\"3\" fill=\"" + escape(style.color) +
        "\"/>";
  body_.push_back(m);
  if (!label.empty() && X >= xs_.p0 && X <= xs_.p1 && Y <= ys_.p0 && Y >= ys_.p1)
    front_.push_back("<text x=\"" + px(X + 7) + "\" y=\"" + px(Y - 6) + "\" font-size=\"11\" fill=\"" +
                     escape(style.color) + "\">" + escape(label) + "</text>");
  if (!legend.empty()) {
    LegendEntry e{legend, style, false, "", 0.0, true};
    legend_.push_back(e);
  }
}

std::string Plot::group(double x0, double y0) const {
  std::ostringstream o;
  const double L = xs_.p0, R = xs_.p1, B = ys_.p0, T = ys_.p1;
  o << "<g id=\"" << id_ << "\" transform=\"translate(" << px(x0) << " " << px(y0) << ")\">\n";
  o << "<clipPath id=\"" << id_ << "-clip\"><rect x=\"" << px(L) << "\" y=\"" << px(T) << "\" width=\"" << px(R - L)
    << "\" height=\"" << px(B - T) << "\"/></clipPath>\n";
  o << "<rect x=\"" << px(L) << "\" y=\"" << px(T) << "\" width=\"" << px(R - L) << "\" height=\"" << px(B - T)
    << "\" fill=\"#ffffff\" stroke=\"none\"/>\n";
  // gridlines and ticks
  auto xt = xa_.kind == ScaleKind::Log10 ? log_ticks(xa_.lo, xa_.hi) : linear_ticks(xa_.lo, xa_.hi, 7);
  auto yt = ya_.kind == ScaleKind::Log10 ? log_ticks(ya_.lo, ya_.hi) : linear_ticks(ya_.lo, ya_.hi, 6);
  std::string grid_major, grid_minor, tick_marks, labels;
  for (const auto& t : xt) {
    const double p = xs_.to_px(t.value);
    (t.major || !t.label.empty() ? grid_major : grid_minor) += "M" + px(p) + " " + px(B) + "V" + px(T);
    tick_marks += "M" + px(p) + " " + px(B) + "v" + (t.label.empty() ? "3" : "5");
    if (!t.label.empty())
      labels += "<text x=\"" + px(p) + "\" y=\"" + px(B + 17) + "\" text-anchor=\"middle\">" + escape(t.label) +
                "</text>";
  }
  for (const auto& t : yt) {
    const double p = ys_.to_px(t.value);
    (t.major || !t.label.empty() ? grid_major : grid_minor) += "M" + px(L) + " " + px(p) + "H" + px(R);
    tick_marks += "M" + px(L) + " " + px(p) + "h" + (t.label.empty() ? "-3" : "-5");
    if (!t.label.empty())
      labels += "<text x=\"" + px(L - 8) + "\" y=\"" + px(p + 4) + "\" text-anchor=\"end\">" + escape(t.label) +
                "</text>";
  }
  if (!grid_minor.empty()) o << "<path class=\"grid-minor\" d=\"" << grid_minor << "\" stroke=\"#eeeeee\" stroke-width=\"1\"/>\n";
  o << "<path class=\"grid\" d=\"" << grid_major << "\" stroke=\"#d4d4d4\" stroke-width=\"1\"/>\n";
  // clipped content
  o << "<g clip-path=\"url(#" << id_ << "-clip)\">\n";
  for (const auto& s : back_) o << s << "\n";
  for (const auto& s : body_) o << s << "\n";
  o << "</g>\n";
  // frame, ticks, labels
  o << "<rect x=\"" << px(L) << "\" y=\"" << px(T) << "\" width=\"" << px(R - L) << "\" height=\"" << px(B - T)
    << "\" fill=\"none\" stroke=\"#444444\" stroke-width=\"1\"/>\n";
  o << "<path class=\"ticks\" d=\"" << tick_marks << "\" stroke=\"#444444\" stroke-width=\"1\"/>\n";
  o << "<g class=\"tick-labels\" font-size=\"11\" fill=\"#333333\">" << labels << "</g>\n";
  o << "<text class=\"axis-label\" x=\"" << px((L + R) / 2) << "\" y=\"" << px(B + 36)
    << "\" text-anchor=\"middle\" font-size=\"12.5\" fill=\"#222222\">" << escape(xa_.label) << "</text>\n";
  o << "<text class=\"axis-label\" transform=\"translate(" << px(L - ml_ + 15) << " " << px((T + B) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12.5\" fill=\"#222222\">" << escape(ya_.label)
    << "</text>\n";
  if (!title_.empty())
    o << "<text class=\"plot-title\" x=\"" << px((L + R) / 2) << "\" y=\"" << px(T - 10)
      << "\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"600\" fill=\"#111111\">" << escape(title_)
      << "</text>\n";
  for (const auto& s : front_) o << s << "\n";
  // legend
  if (legend_pos_ != LegendPos::None && !legend_.empty()) {
    double w = 0;
    for (const auto& e : legend_) w = std::max(w, text_width(e.label, 11.5));
    w += 40;
    const double h = 8 + 17.0 * legend_.size();
    const bool right = legend_pos_ == LegendPos::TopRight || legend_pos_ == LegendPos::BottomRight;
    const bool top = legend_pos_ == LegendPos::TopRight || legend_pos_ == LegendPos::TopLeft;
    const double lx = right ? R - w - 6 : L + 6, ly = top ? T + 6 : B - h - 6;
    o << "<g class=\"legend\" font-size=\"11.5\" fill=\"#222222\">\n<rect x=\"" << px(lx) << "\" y=\"" << px(ly)
      << "\" width=\"" << px(w) << "\" height=\"" << px(h)
      << "\" fill=\"#ffffff\" fill-opacity=\"0.88\" stroke=\"#bbbbbb\" rx=\"3\"/>\n";
    for (std::size_t i = 0; i < legend_.size(); ++i) {
      const auto& e = legend_[i];
      const double y = ly + 4 + 17.0 * i + 9;
      if (e.patch) {
        o << "<rect x=\"" << px(lx + 8) << "\" y=\"" << px(y - 6) << "\" width=\"22\" height=\"12\" fill=\""
          << escape(e.fill) << "\" fill-opacity=\"" << fmt("%.3g", e.fill_opacity) << "\" stroke=\""
          << escape(e.style.color) << "\"/>";
      } else if (e.marker) {
        o << "<path d=\"M" << px(lx + 14) << " " << px(y) << "h10M" << px(lx + 19) << " " << px(y - 5) << "v10\" "
          << stroke_attrs(e.style) << "/>";
      } else {
        o << "<path d=\"M" << px(lx + 8) << " " << px(y) << "h22\" " << stroke_attrs(e.style) << "/>";
      }
      o << "<text x=\"" << px(lx + 36) << "\" y=\"" << px(y + 4) << "\">" << escape(e.label) << "</text>\n";
    }
    o << "</g>\n";
  }
  o << "</g>\n";
  return o.str();
}

std::string Plot::svg(const std::string& aria_label) const {
  return compose(id_ + "-svg", width_, height_, {this}, {{0.0, 0.0}}, aria_label.empty() ? title_ : aria_label);
}

std::string legend_row(const std::vector<std::pair<std::string, Style>>& entries, double x, double y) {
  std::ostringstream o;
  o << "<g class=\"legend\" font-size=\"12\" fill=\"#222222\">";
  for (const auto& [label, style] : entries) {
    o << "<path d=\"M" << px(x) << " " << px(y - 4) << "h24\" " << stroke_attrs(Style{style.color, std::max(style.width, 2.0), style.dash, style.opacity}) << "/>";
    o << "<text x=\"" << px(x + 30) << "\" y=\"" << px(y) << "\">" << escape(label) << "</text>";
    x += 30 + text_width(label, 12) + 26;
  }
  o << "</g>\n";
  return o.str();
}

std::string compose(const std::string& id, double width, double height, const std::vector<const Plot*>& plots,
                    const std::vector<Point>& offsets, const std::string& aria_label, const std::string& extra) {
  if (plots.size() != offsets.size()) throw std::invalid_argument("svg::compose: one offset per plot");
  std::ostringstream o;
  o << "<svg id=\"" << escape(id) << "\" width=\"" << px(width)
    << "\" height=\"" << px(height) << "\" viewBox=\"0 0 " << px(width) << " " << px(height)
    << "\" role=\"img\" aria-label=\"" << escape(aria_label)
    << "\" font-family=\"'DejaVu Sans', 'Liberation Sans', Arial, sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  for (std::size_t i = 0; i < plots.size(); ++i) o << plots[i]->group(offsets[i].x, offsets[i].y);
  o << extra;
  o << "</svg>\n";
  return o.str();
}

std::string grouped_bar_chart(const std::string& id, double width, double height,
                              const std::vector<std::string>& categories, const std::vector<BarGroup>& groups,
                              const std::string& y_label, const std::string& x_label,
                              const std::vector<std::string>& annotations) {
  if (categories.empty() || groups.empty()) throw std::invalid_argument("svg::grouped_bar_chart: no data");
  double vmax = 0.0;
  for (const auto& g : groups) {
    if (g.values.size() != categories.size())
      throw std::invalid_argument("svg::grouped_bar_chart: group '" + g.label + "' needs one value per category");
    for (double v : g.values) {
      if (!(std::isfinite(v) && v >= 0.0))
        throw std::invalid_argument("svg::grouped_bar_chart: values must be finite and >= 0");
      vmax = std::max(vmax, v);
    }
  }
  if (vmax <= 0.0) vmax = 1.0;
  const double top = nice_step(vmax * 1.18, 5) * std::ceil(vmax * 1.18 / nice_step(vmax * 1.18, 5));
  Plot p(id, width, height, {x_label, ScaleKind::Linear, 0.0, static_cast<double>(categories.size())},
         {y_label, ScaleKind::Linear, 0.0, top});
  p.set_legend(LegendPos::None);
  // The category axis is drawn by hand: hide the numeric x ticks by composing our own group.
  const Scale& xs = p.x_scale();
  const Scale& ys = p.y_scale();
  const double slot = (xs.p1 - xs.p0) / categories.size();
  const double bw = slot * 0.72 / groups.size();
  std::ostringstream bars, text;
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double x0 = xs.p0 + slot * c + slot * 0.14;
    double ytop = ys.p0;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const double v = groups[g].values[c];
      const double y = ys.to_px(v);
      ytop = std::min(ytop, y);
      bars << "<rect class=\"bar\" x=\"" << px(x0 + bw * g) << "\" y=\"" << px(y) << "\" width=\"" << px(bw - 2)
           << "\" height=\"" << px(ys.p0 - y) << "\" fill=\"" << escape(groups[g].color) << "\"><title>"
           << escape(categories[c] + " " + groups[g].label + ": " + format_number(v)) << "</title></rect>\n";
      text << "<text x=\"" << px(x0 + bw * g + (bw - 2) / 2) << "\" y=\"" << px(y - 4)
           << "\" text-anchor=\"middle\" font-size=\"10.5\" fill=\"#333333\">" << escape(fmt("%.3g", v)) << "</text>\n";
    }
    text << "<text x=\"" << px(xs.p0 + slot * (c + 0.5)) << "\" y=\"" << px(ys.p0 + 17)
         << "\" text-anchor=\"middle\" font-size=\"12\" font-weight=\"600\" fill=\"#222222\">"
         << escape(categories[c]) << "</text>\n";
    if (c < annotations.size() && !annotations[c].empty())
      text << "<text x=\"" << px(xs.p0 + slot * (c + 0.5)) << "\" y=\"" << px(ytop - 18)
           << "\" text-anchor=\"middle\" font-size=\"11\" font-weight=\"600\" fill=\"#222222\">"
           << escape(annotations[c]) << "</text>\n";
  }
  // legend
  double lx = xs.p1 - 8;
  std::ostringstream leg;
  for (std::size_t g = groups.size(); g-- > 0;) {
    const double w = 0.56 * 11.5 * groups[g].label.size() + 30;
    lx -= w;
    leg << "<rect x=\"" << px(lx) << "\" y=\"" << px(ys.p1 + 8) << "\" width=\"14\" height=\"12\" fill=\""
        << escape(groups[g].color) << "\"/><text x=\"" << px(lx + 19) << "\" y=\"" << px(ys.p1 + 18)
        << "\" font-size=\"11.5\">" << escape(groups[g].label) << "</text>\n";
  }
  // Assemble: gridlines/labels of y from a Plot-like layout, category labels instead of x ticks.
  std::ostringstream o;
  const double L = xs.p0, R = xs.p1, B = ys.p0, T = ys.p1;
  o << "<svg id=\"" << escape(id) << "\" width=\"" << px(width) << "\" height=\""
    << px(height) << "\" viewBox=\"0 0 " << px(width) << " " << px(height) << "\" role=\"img\" aria-label=\""
    << escape(y_label) << "\" font-family=\"'DejaVu Sans', 'Liberation Sans', Arial, sans-serif\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  std::string grid, labels;
  for (const auto& t : linear_ticks(0.0, top, 6)) {
    const double y = ys.to_px(t.value);
    grid += "M" + px(L) + " " + px(y) + "H" + px(R);
    labels += "<text x=\"" + px(L - 8) + "\" y=\"" + px(y + 4) + "\" text-anchor=\"end\">" + escape(t.label) + "</text>";
  }
  o << "<path class=\"grid\" d=\"" << grid << "\" stroke=\"#d4d4d4\" stroke-width=\"1\"/>\n";
  o << bars.str();
  o << "<path d=\"M" << px(L) << " " << px(T) << "V" << px(B) << "H" << px(R) << "\" fill=\"none\" stroke=\"#444444\"/>\n";
  o << "<g class=\"tick-labels\" font-size=\"11\" fill=\"#333333\">" << labels << "</g>\n";
  o << text.str() << leg.str();
  o << "<text class=\"axis-label\" x=\"" << px((L + R) / 2) << "\" y=\"" << px(B + 38)
    << "\" text-anchor=\"middle\" font-size=\"12.5\" fill=\"#222222\">" << escape(x_label) << "</text>\n";
  o << "<text class=\"axis-label\" transform=\"translate(" << px(15) << " " << px((T + B) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12.5\" fill=\"#222222\">" << escape(y_label) << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace scantwin::report::svg
