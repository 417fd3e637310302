// HTML page of the design report (see report.h). Plotting only: quantities shown are the paper's
// definitions applied to the data in ReportInput (|S| = 1/|1 + L| (eq. 7, SISO loop of axis l),
// 1/|W_S| = 1/(alpha |d|) (eq. 12), r_g = lambda |L| (eq. 17)).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "designer/report/report.h"
#include "designer/report/svg_plot.h"
#include "twin/io/data_files.h"

namespace scantwin::report {

namespace {

namespace s = svg;

// Colour-blind-safe palette (Okabe & Ito).
constexpr const char* kBefore = "#0072B2";   // blue: without filter / before
constexpr const char* kAfter = "#D55E00";    // vermillion: with filter / after
constexpr const char* kWeight = "#009E73";   // green: 1/|W_S|
constexpr const char* kCircle = "#CC79A7";   // reddish purple: circle condition
constexpr const char* kBandFill = "#F6D58E"; // light orange: Gershgorin bands
constexpr const char* kBandEdge = "#E69F00";
constexpr const char* kMarker = "#555555";   // filter frequency

std::string num(double v, int sig = 4) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", sig, v);
  return b;
}
std::string fixed(double v, int dec) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", dec, v);
  return b;
}
std::string opt_num(const std::optional<double>& v, int dec, const char* unit) {
  return v && std::isfinite(*v) ? fixed(*v, dec) + " " + unit : "n/a";
}
std::string esc(const std::string& t) { return s::escape(t); }

double db(double v) { return 20.0 * std::log10(v); }

double filter_hz(const ReportInput& in) { return in.filter.omega_rad_s / (2.0 * M_PI); }

// Rounds a range outward to multiples of `step`.
std::pair<double, double> round_out(double lo, double hi, double step) {
  return {std::floor(lo / step) * step, std::ceil(hi / step) * step};
}

// The 1-2-5 value at or above v (v > 0).
double ceil_125(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10 * p;
}
double floor_125(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v * (1 + 1e-12)) return m * p;
  return p;
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double a = 0;
  for (double x : v) a += x * x;
  return std::sqrt(a / v.size());
}

std::string figure(const std::string& id, const std::string& svg, const std::string& caption) {
  return "<figure id=\"" + id + "\">\n" + svg + "<figcaption>" + caption + "</figcaption>\n</figure>\n";
}

std::string after_name(const ReportInput& in) { return std::string("after, ") + after_label(in.after_kind); }
bool has_after(const ReportInput& in) { return in.rms_after.has_value(); }

// " and after, predicted (eq. 29) (orange)" or a note that there is no "after".
std::string and_after(const ReportInput& in) {
  return has_after(in) ? " and " + esc(after_name(in)) + " (orange)" : std::string(" (no filter: no \"after\" data)");
}

// Relative change in percent with an explicit sign ("−74.0 %", "+1.2 %", "0.0 %").
std::string percent_change(double before, double after) {
  if (!(before > 0)) return "n/a";
  const double p = 100.0 * (after - before) / before;
  if (std::abs(p) < 0.05) return "0.0 %";
  return std::string(p < 0 ? "−" : "+") + fixed(std::abs(p), 1) + " %";
}

// One axis' loop as the sensitivity and Nyquist figures draw it: the designed axis (from ReportInput)
// or another filtered axis (its AxisCascade).
struct LoopView {
  int axis = 0;
  const FrequencyData* fd = nullptr;
  double alpha = 0.0, alpha_plain = 0.0;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  const designer::Cascade* sections = nullptr;  // null: no filter
  std::string suffix;                           // "" for the designed axis, "-<axis>" otherwise
};

LoopView designed_view(const ReportInput& in) {
  return {in.axis, &in.frequency, in.alpha, in.alpha_plain, in.band_lo_hz, in.band_hi_hz,
          in.cascades.empty() ? nullptr : &in.cascades.front().sections, ""};
}
LoopView axis_view(const AxisCascade& c) {
  return {c.axis, &c.frequency, c.alpha, c.alpha_plain, c.band_lo_hz, c.band_hi_hz, &c.sections, "-" + axis_name(c.axis)};
}

std::size_t peak_count(const designer::Cascade& c) {
  return static_cast<std::size_t>(std::count_if(c.begin(), c.end(), [](const designer::FilterSection& s) {
    return s.kind == designer::FilterSection::Kind::Peak;
  }));
}
bool has_lead(const designer::Cascade& c) { return peak_count(c) < c.size(); }
// "peak filter", "3 peak filters + lead/lag" (the words of the figure captions).
std::string cascade_words(const designer::Cascade& c) {
  const std::size_t n = peak_count(c);
  std::string w = n == 1 ? "peak filter" : std::to_string(n) + " peak filters";
  if (has_lead(c)) w += " + lead/lag";
  return w;
}
// The lead/lag's name by its phase: a lead where w_z < w_p, a lag where w_z > w_p.
std::string lead_or_lag(const designer::FilterSection& s) { return s.w_z_rad_s <= s.w_p_rad_s ? "lead" : "lag"; }
// Largest phase change of (1 + s/w_z)/(1 + s/w_p), at sqrt(w_z w_p): asin((r - 1)/(r + 1)), r = w_p/w_z.
double lead_max_phase_deg(const designer::FilterSection& s) {
  const double r = s.w_p_rad_s / s.w_z_rad_s;
  return std::asin((r - 1.0) / (r + 1.0)) * 180.0 / M_PI;
}
// The marks of a loop's filter frequencies: every peak's f = omega / 2 pi, one legend entry (or,
// with `label`, the frequencies at the first mark: near lines, such as 6.5 and 7.5 Hz, would overlap).
void mark_peaks(s::Plot& p, const designer::Cascade* c, bool label) {
  if (c == nullptr) return;
  std::string fs;
  for (const auto& sec : *c)
    if (sec.kind == designer::FilterSection::Kind::Peak) fs += (fs.empty() ? "" : ", ") + num(sec.omega_rad_s / (2.0 * M_PI), 3);
  bool first = true;
  for (const auto& sec : *c)
    if (sec.kind == designer::FilterSection::Kind::Peak) {
      const std::string text = first ? (peak_count(*c) == 1 ? "filter " : "filters ") + fs + " Hz" : "";
      p.vline(sec.omega_rad_s / (2.0 * M_PI), {kMarker, 1.2, "4 3"}, label ? text : "", label ? "" : text);
      first = false;
    }
}

// ---------------------------------------------------------------- Fig. sensitivity (paper Figs. 10, 13)
std::string fig_sensitivity(const ReportInput& in, const LoopView& v) {
  const auto& fd = *v.fd;
  const std::size_t n = fd.freq_hz.size();
  std::vector<double> s0(n), s1, w(n), w0(n);
  double smin = 1e300, smax = -1e300;
  for (std::size_t k = 0; k < n; ++k) {
    s0[k] = db(1.0 / std::abs(1.0 + fd.loop_without[k]));
    smin = std::min(smin, s0[k]), smax = std::max(smax, s0[k]);
    w[k] = v.alpha > 0 && fd.disturbance[k] > 0 ? db(1.0 / (v.alpha * fd.disturbance[k])) : NAN;
    w0[k] = v.alpha_plain > 0 && fd.disturbance[k] > 0 ? db(1.0 / (v.alpha_plain * fd.disturbance[k])) : NAN;
  }
  if (!fd.loop_with.empty()) {
    s1.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      s1[k] = db(1.0 / std::abs(1.0 + fd.loop_with[k]));
      smin = std::min(smin, s1[k]), smax = std::max(smax, s1[k]);
    }
  }
  // Range: all of |S|, and 1/|W_S| where it is within 30 dB above |S|max (it climbs far where |d| is small).
  double wmin = 1e300;
  for (std::size_t k = 0; k < n; ++k)
    if (std::isfinite(w[k])) wmin = std::min(wmin, w[k]);
  auto [ylo, yhi] = round_out(std::min(smin, std::isfinite(wmin) && wmin < 1e299 ? wmin : smin) - 3.0, smax + 30.0, 10.0);
  ylo = std::max(ylo, smin - 40.0);
  const double flo = fd.freq_hz.front(), fhi = fd.freq_hz.back();
  const std::string what = v.sections ? cascade_words(*v.sections) : std::string("filter");
  s::Plot p("p-sens" + v.suffix, 900, 420, {"frequency f [Hz]", s::ScaleKind::Log10, floor_125(flo), ceil_125(fhi)},
            {"magnitude [dB]", s::ScaleKind::Linear, ylo, yhi});
  p.set_title("Sensitivity |S_ll| (axis " + axis_name(v.axis) + ") and bound 1/|W_S| = 1/(α |d|), eq. 13");
  p.set_legend(s::LegendPos::BottomRight);
  p.hline(0.0, {"#888888", 1.0, "2 3"});
  p.line(fd.freq_hz, w0, {kWeight, 1.4, "6 4"}, "1/|W_S| at α_plain = " + num(v.alpha_plain) + " 1/" + in.error_unit + " (no filter)");
  if (v.alpha > 0)
    p.line(fd.freq_hz, w, {kWeight, 1.8}, "1/|W_S| at α = " + num(v.alpha) + " 1/" + in.error_unit + " (designed)");
  p.line(fd.freq_hz, s0, {kBefore, 1.8}, "|S| without filter");
  if (!s1.empty()) p.line(fd.freq_hz, s1, {kAfter, 1.8}, "|S| with the " + what);
  if (v.sections) mark_peaks(p, v.sections, false);
  else p.vline(filter_hz(in), {kMarker, 1.2, "4 3"}, "filter f = " + num(filter_hz(in), 3) + " Hz");
  return figure("fig-sensitivity" + v.suffix, p.svg("Sensitivity magnitude of axis " + axis_name(v.axis) + " with and without the " + what),
                "<b>Sensitivity of axis " + esc(axis_name(v.axis)) + "</b> (paper Figs. 10, 13): |S<sub>ll</sub>| = 1/|1 + P<sub>ll</sub>C<sub>l</sub>F<sub>l</sub>| "
                "without (blue)" + std::string(s1.empty() ? "" : " and with (orange) the " + esc(what) + " (F<sub>l</sub> the whole cascade)") + ", against the bound 1/|W<sub>S</sub>| = 1/(α|d<sub>l</sub>|) "
                "of eq. 13 (green). The design condition |S W<sub>S</sub>| ≤ 1 holds where |S| stays below the green curve; "
                "a larger α pushes the bound down. Dashed grey: the peak filters' frequencies.");
}

// ---------------------------------------------------------------- Fig. Nyquist (paper Figs. 11, 12, 14)
s::Plot nyquist_panel(const ReportInput& in, const LoopView& v, const std::string& id, const std::vector<std::complex<double>>& L,
                      const std::string& title, bool with) {
  s::Plot p(id, 470, 476, {"Re L", s::ScaleKind::Linear, -3.0, 1.0}, {"Im L", s::ScaleKind::Linear, -2.0, 2.0});
  p.set_margins(56, 14, 30, 46);
  p.set_title(title);
  p.set_legend(s::LegendPos::TopLeft);
  const auto& fd = *v.fd;
  bool any_band = false;
  for (std::size_t k = 0; k < L.size(); ++k)
    if (fd.lambda[k] > 0.0) {
      p.disc(L[k].real(), L[k].imag(), fd.lambda[k] * std::abs(L[k]), {"none"}, kBandFill, 1.0);  // eq. 17
      any_band = true;
    }
  p.disc(-in.sigma, 0.0, in.r_m, {kCircle, 1.8}, kCircle, 0.10);  // eqs. 14-15
  if (any_band)
    p.legend_patch("Gershgorin bands r_g = λ|L|, " + num(v.band_lo_hz, 3) + "–" + num(v.band_hi_hz, 3) + " Hz",
                   kBandFill, 1.0, kBandEdge);
  p.legend_patch("circle condition: g_m " + num(in.margins_required.gm_db, 3) + " dB, Φ_m " + num(in.margins_required.pm_deg, 3) + "°", kCircle, 0.10,
                 kCircle);
  std::vector<double> re(L.size()), im(L.size());
  if (with) {
    std::vector<double> r0(L.size()), i0(L.size());
    for (std::size_t k = 0; k < L.size(); ++k) r0[k] = fd.loop_without[k].real(), i0[k] = fd.loop_without[k].imag();
    p.curve(r0, i0, {kBefore, 1.2, "5 3", 0.8}, "L without filter");
  }
  for (std::size_t k = 0; k < L.size(); ++k) re[k] = L[k].real(), im[k] = L[k].imag();
  p.curve(re, im, {with ? kAfter : kBefore, 2.0},
          with ? "L = P_ll C_l F (with the " + (v.sections ? cascade_words(*v.sections) : std::string("filter")) + ")"
               : "L = P_ll C_l (without filter)");
  // Frequency dots along the curve (where inside the view).
  for (double f : {10.0, 20.0, 50.0, 100.0}) {
    auto it = std::lower_bound(fd.freq_hz.begin(), fd.freq_hz.end(), f);
    if (it == fd.freq_hz.begin() || it == fd.freq_hz.end()) continue;
    const std::size_t k = static_cast<std::size_t>(it - fd.freq_hz.begin());
    // Position at exactly f: linear in log f between the two neighbouring FRF points.
    const double u = std::log(f / fd.freq_hz[k - 1]) / std::log(fd.freq_hz[k] / fd.freq_hz[k - 1]);
    const std::complex<double> z = L[k - 1] + u * (L[k] - L[k - 1]);
    if (z.real() > -2.9 && z.real() < 0.9 && std::abs(z.imag()) < 1.9)
      p.marker(z.real(), z.imag(), "dot", {"#333333", 1.0}, num(f, 3) + " Hz");
  }
  p.marker(-1.0, 0.0, "plus", {"#000000", 2.2}, "−1", "critical point −1");
  return p;
}

std::string fig_nyquist(const ReportInput& in, const LoopView& v) {
  const std::string x = v.suffix;
  s::Plot a = nyquist_panel(in, v, "p-nyq-without" + x, v.fd->loop_without, "(a) without filter", false);
  std::string svg;
  if (!v.fd->loop_with.empty()) {
    s::Plot b = nyquist_panel(in, v, "p-nyq-with" + x, v.fd->loop_with,
                              "(b) with the " + (v.sections ? cascade_words(*v.sections) : std::string("filter")), true);
    svg = s::compose("svg-nyquist" + x, 960, 476, {&a, &b}, {{0, 0}, {480, 0}},
                     "Nyquist diagrams of axis " + axis_name(v.axis) + " without and with the filter");
  } else {
    svg = s::compose("svg-nyquist" + x, 480, 476, {&a}, {{0, 0}}, "Nyquist diagram without filter (no feasible filter)");
  }
  return figure("fig-nyquist" + x, svg,
                "<b>Nyquist diagram</b> of the loop of axis " + esc(axis_name(v.axis)) +
                    (v.sections ? " with the whole cascade F<sub>l</sub> (" + esc(cascade_words(*v.sections)) + ")" : std::string()) +
                    " (paper Figs. 11, 12, 14), zoomed to the critical point: positive frequencies, dots mark 10, 20, 50 and "
                    "100 Hz. Purple: circle condition of eqs. 14-15 (centre −σ = " + num(-in.sigma) +
                    ", radius r<sub>m</sub> = " + num(in.r_m) + "); the loop must stay outside it. Orange: generalized "
                    "Gershgorin bands (eq. 17), discs of radius λ|L| around L in the band " + num(v.band_lo_hz, 3) + "–" +
                    num(v.band_hi_hz, 3) + " Hz; they must not cover −1.");
}

// ---------------------------------------------------------------- Fig. Bode of a cascade (issue 20)
// Colours of the sections (Okabe & Ito, after the three of the loop figures).
constexpr const char* kSection[] = {"#E69F00", "#56B4E9", "#009E73", "#CC79A7", "#0072B2", "#F0E442"};

std::string section_label(const designer::FilterSection& sec, std::size_t k) {
  if (sec.kind == designer::FilterSection::Kind::Peak)
    return "peak " + std::to_string(k + 1) + ": f = " + num(sec.omega_rad_s / (2.0 * M_PI), 4) + " Hz, ρ/η = " +
           fixed(db(sec.rho / sec.eta), 1) + " dB";
  return lead_or_lag(sec) + ": f_z = " + num(sec.w_z_rad_s / (2.0 * M_PI), 4) + " Hz, f_p = " +
         num(sec.w_p_rad_s / (2.0 * M_PI), 4) + " Hz";
}

std::string fig_bode(const ReportInput& in, const AxisCascade& c) {
  // Dense log grid (the FRF points are too coarse for a sharp peak) plus every peak's exact omega.
  const double flo = floor_125(c.frequency.freq_hz.front()), fhi = ceil_125(c.frequency.freq_hz.back());
  std::vector<double> f;
  const int n = 1600;
  for (int k = 0; k <= n; ++k) f.push_back(flo * std::pow(fhi / flo, static_cast<double>(k) / n));
  for (const auto& sec : c.sections)
    if (sec.kind == designer::FilterSection::Kind::Peak) f.push_back(sec.omega_rad_s / (2.0 * M_PI));
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  auto curves = [&](const designer::Cascade& cs, std::vector<double>& mag, std::vector<double>& ph) {
    mag.resize(f.size());
    ph.resize(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) {
      const std::complex<double> F = designer::cascade_frf(cs, 2.0 * M_PI * f[k]);
      mag[k] = db(std::abs(F));
      ph[k] = std::arg(F) * 180.0 / M_PI;  // each section's phase stays within (-90, 90) deg
    }
  };
  std::vector<double> mag, ph;
  curves(c.sections, mag, ph);
  // The total phase as a continuous curve (the sum of the sections' phases, no wrap).
  std::vector<std::vector<double>> smag(c.sections.size()), sph(c.sections.size());
  std::vector<double> total_ph(f.size(), 0.0);
  for (std::size_t i = 0; i < c.sections.size(); ++i) {
    curves({c.sections[i]}, smag[i], sph[i]);
    for (std::size_t k = 0; k < f.size(); ++k) total_ph[k] += sph[i][k];
  }
  double mlo = 0.0, mhi = 0.0, plo = 0.0, phi = 0.0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    mlo = std::min(mlo, mag[k]), mhi = std::max(mhi, mag[k]);
    plo = std::min(plo, total_ph[k]), phi = std::max(phi, total_ph[k]);
    for (std::size_t i = 0; i < c.sections.size(); ++i)
      mlo = std::min(mlo, smag[i][k]), mhi = std::max(mhi, smag[i][k]), plo = std::min(plo, sph[i][k]),
      phi = std::max(phi, sph[i][k]);
  }
  auto [mylo, myhi] = round_out(mlo - 2.0, mhi + 2.0, 10.0);
  auto [pylo, pyhi] = round_out(plo - 5.0, phi + 5.0, 30.0);
  const std::string ax = axis_name(c.axis);
  s::Plot pm("p-bode-mag-" + ax, 960, 330, {"frequency f [Hz]", s::ScaleKind::Log10, flo, fhi},
             {"magnitude |F| [dB]", s::ScaleKind::Linear, mylo, myhi});
  s::Plot pp("p-bode-phase-" + ax, 960, 300, {"frequency f [Hz]", s::ScaleKind::Log10, flo, fhi},
             {"phase ∠F [deg]", s::ScaleKind::Linear, pylo, pyhi});
  pm.set_title("Filter cascade F_" + ax + " = Π F_" + ax + "k: " + cascade_words(c.sections) + " (magnitude)");
  pp.set_title("Filter cascade F_" + ax + " (phase; negative = lag)");
  pm.set_legend(s::LegendPos::TopRight);
  pp.set_legend(s::LegendPos::None);
  for (s::Plot* p : {&pm, &pp}) p->hline(0.0, {"#888888", 1.0, "2 3"});
  for (std::size_t i = 0; i < c.sections.size(); ++i) {
    const s::Style st{kSection[i % 6], 1.2, "5 3"};
    pm.line(f, smag[i], st, section_label(c.sections[i], i));
    pp.line(f, sph[i], st);
  }
  pm.line(f, mag, {"#1a1a1a", 2.0}, "whole cascade F_" + ax);
  pp.line(f, total_ph, {"#1a1a1a", 2.0});
  if (in.f_c_hz && c.axis == in.axis)
    for (s::Plot* p : {&pm, &pp}) p->vline(*in.f_c_hz, {kCircle, 1.0, "2 2"}, p == &pm ? "f_c " + num(*in.f_c_hz, 3) + " Hz" : "");
  else if (c.f_c_hz)
    for (s::Plot* p : {&pm, &pp}) p->vline(*c.f_c_hz, {kCircle, 1.0, "2 2"}, p == &pm ? "f_c " + num(*c.f_c_hz, 3) + " Hz" : "");
  const std::string svg = s::compose("svg-bode-" + ax, 960, 630, {&pm, &pp}, {{0, 0}, {0, 330}},
                                     "Bode plot of the filter cascade of axis " + ax);
  return figure("fig-bode-" + ax, svg,
                "<b>Bode plot of the filter cascade of axis " + esc(ax) + "</b> (continuous model the design used): "
                "|F| in dB and phase in degrees over f in Hz (log axis). Dashed colours: each section (peak filters of eq. 1, "
                "(s² + 2ρωs + ω²)/(s² + 2ηωs + ω²), gain ρ/η at ω" +
                    std::string(has_lead(c.sections) ? "; the lead/lag (1 + s/w_z)/(1 + s/w_p), gain w_p/w_z at high frequency" : "") +
                    "); black: the whole cascade F<sub>l</sub> = Π<sub>k</sub> F<sub>lk</sub> in the loop. Dotted purple: the "
                    "crossover f<sub>c</sub> without filter, where the phase the cascade costs (or buys) decides the margins.");
}

// ---------------------------------------------------------------- small multiples per region
std::pair<int, int> grid_shape(std::size_t n) {
  const int cols = n <= 1 ? 1 : 2;
  return {cols, static_cast<int>((n + cols - 1) / cols)};
}

// Small multiples in a cols x rows grid below a legend strip of height `top`.
std::string compose_panels(const std::string& id, const std::vector<s::Plot>& plots, int cols, int rows, double W,
                           double H, double top, const std::string& aria, const std::string& legend) {
  std::vector<const s::Plot*> ptr;
  std::vector<s::Point> off;
  for (std::size_t i = 0; i < plots.size(); ++i) {
    ptr.push_back(&plots[i]);
    off.push_back({W * (i % cols), top + H * (i / cols)});
  }
  return s::compose(id, W * cols, top + H * rows, ptr, off, aria, legend);
}

std::string before_after_legend(const ReportInput& in, double width, std::pair<std::string, s::Style> extra) {
  std::vector<std::pair<std::string, s::Style>> leg = {{"before (without filter)", {kBefore, width}}};
  if (has_after(in)) leg.push_back({after_name(in), {kAfter, width}});
  if (!extra.first.empty()) leg.push_back(extra);
  return s::legend_row(leg, 80, 20);
}

std::string fig_error_time(const ReportInput& in) {
  double amax = 0;
  for (const auto& r : in.regions) {
    for (double v : r.before) amax = std::max(amax, std::abs(v));
    for (double v : r.after) amax = std::max(amax, std::abs(v));
  }
  if (!(amax > 0)) amax = 1;
  const double ystep = s::nice_step(amax, 4);
  const double ylim = ystep * std::ceil(amax * 1.04 / ystep);
  const auto [cols, rows] = grid_shape(in.regions.size());
  const double W = 475, H = 270, top = 30;
  std::vector<s::Plot> plots;
  plots.reserve(in.regions.size());
  for (std::size_t i = 0; i < in.regions.size(); ++i) {
    const auto& r = in.regions[i];
    double t0 = r.t_before_s.front(), t1 = r.t_before_s.back();
    if (!r.t_after_s.empty()) t0 = std::min(t0, r.t_after_s.front()), t1 = std::max(t1, r.t_after_s.back());
    if (!(t1 > t0)) t1 = t0 + 1e-3;
    plots.emplace_back("p-err-" + std::to_string(r.region), W, H,
                       s::AxisSpec{"time t [s]", s::ScaleKind::Linear, t0, t1},
                       s::AxisSpec{"error e_" + axis_name(in.axis) + " [" + in.error_unit + "]", s::ScaleKind::Linear,
                                   -ylim, ylim});
    s::Plot& p = plots.back();
    std::string title = "Region " + std::to_string(r.region) + ": RMS " + num(rms(r.before), 3);
    if (!r.after.empty()) title += " → " + num(rms(r.after), 3);
    p.set_title(title + " " + in.error_unit);
    p.set_legend(s::LegendPos::None);  // one legend row for all panels
    p.line(r.t_before_s, r.before, {kBefore, 1.1});
    if (!r.after.empty()) p.line(r.t_after_s, r.after, {kAfter, 1.1, "", 0.9});
  }
  return figure("fig-error-time",
                compose_panels("svg-error-time", plots, cols, rows, W, H, top, "Scan error per region",
                               before_after_legend(in, 1.1, {})),
                "<b>Scan error per region</b> (paper Fig. 16), axis " + esc(axis_name(in.axis)) +
                    ": before (blue, the recorded scan without filter)" + and_after(in) +
                    ". Same vertical scale in every panel.");
}

std::string fig_spectrum(const ReportInput& in) {
  const double ff = filter_hz(in);
  const double fhi = std::max(50.0, ceil_125(2.0 * ff));
  const double flo = 1.0;
  double amax = 0;
  for (const auto& r : in.regions)
    for (std::size_t b = 0; b < r.spectrum_freq_hz.size(); ++b) {
      if (r.spectrum_freq_hz[b] < flo || r.spectrum_freq_hz[b] > fhi) continue;
      amax = std::max(amax, r.spectrum_before[b]);
      if (!r.spectrum_after.empty()) amax = std::max(amax, r.spectrum_after[b]);
    }
  if (!(amax > 0)) amax = 1;
  const double ystep = s::nice_step(amax * 1.05, 5);
  const double ytop = ystep * std::ceil(amax * 1.05 / ystep);
  const auto [cols, rows] = grid_shape(in.regions.size());
  const double W = 475, H = 270, top = 30;
  std::vector<s::Plot> plots;
  plots.reserve(in.regions.size());
  for (const auto& r : in.regions) {
    plots.emplace_back("p-spec-" + std::to_string(r.region), W, H,
                       s::AxisSpec{"frequency f [Hz]", s::ScaleKind::Log10, flo, fhi},
                       s::AxisSpec{"amplitude |e_" + axis_name(in.axis) + "| [" + in.error_unit + "]",
                                   s::ScaleKind::Linear, 0.0, ytop});
    s::Plot& p = plots.back();
    p.set_title("Region " + std::to_string(r.region));
    p.set_legend(s::LegendPos::None);  // one legend row for all panels
    p.line(r.spectrum_freq_hz, r.spectrum_before, {kBefore, 1.5});
    if (!r.spectrum_after.empty()) p.line(r.spectrum_freq_hz, r.spectrum_after, {kAfter, 1.5});
    if (in.cascades.empty()) p.vline(ff, {kMarker, 1.2, "4 3"}, "filter " + num(ff, 3) + " Hz");
    else mark_peaks(p, &in.cascades.front().sections, true);
  }

  const double df = in.regions.front().spectrum_freq_hz.size() > 1 ? in.regions.front().spectrum_freq_hz[1] : NAN;
  return figure("fig-spectrum",
                compose_panels("svg-spectrum", plots, cols, rows, W, H, top, "Amplitude spectra per region",
                               before_after_legend(in, 1.5, {"filter frequency " + num(ff, 4) + " Hz",
                                                             {kMarker, 1.2, "4 3"}})),
                "<b>Amplitude spectra per region</b> (paper Fig. 17), axis " + esc(axis_name(in.axis)) +
                    ": Hann window, mean removed, scaled so that a sine of amplitude A reads A (bin spacing " +
                    num(df, 3) + " Hz in region " + std::to_string(in.regions.front().region) +
                    "). Dashed grey: filter frequency " + num(ff, 4) + " Hz.");
}

std::string fig_rms(const ReportInput& in) {
  std::vector<std::string> cats;
  for (int a = 0; a < kNumAxes; ++a) cats.push_back(axis_name(a) + (a == in.axis ? " (designed)" : ""));
  std::vector<s::BarGroup> groups;
  std::vector<double> b(in.rms_before->begin(), in.rms_before->end());
  groups.push_back({"before (without filter)", kBefore, b});
  std::vector<std::string> ann;
  if (in.rms_after) {
    std::vector<double> a(in.rms_after->begin(), in.rms_after->end());
    groups.push_back({after_name(in), kAfter, a});
    for (int i = 0; i < kNumAxes; ++i)
      ann.push_back(b[i] > 0 ? percent_change(b[i], a[i]) : "");
  }
  const std::string svg = s::grouped_bar_chart("svg-rms", 960, 340, cats, groups, "RMS error [" + in.error_unit + "]",
                                               "axis (x y z: 1 count = 1 nm; tz tx ty: 1 count = 1 nrad)", ann);
  return figure("fig-rms", svg,
                "<b>RMS error per axis</b> (paper Fig. 18), all samples of all " + std::to_string(in.regions.size()) +
                    " regions pooled: before (blue)" + and_after(in) +
                    (has_after(in) ? "; the relative change is printed above each pair." : "."));
}

// ---------------------------------------------------------------- tables
std::string row(const std::string& k, const std::string& v) { return "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n"; }

std::string family_name(const std::string& f) {
  if (f == "ws_19") return "eq. 19: |S W<sub>S</sub>| ≤ 1";
  if (f == "circle_20") return "eq. 20: outside the g<sub>m</sub>/Φ<sub>m</sub> circle";
  if (f == "gershgorin_21") return "eq. 21: Gershgorin band clear of −1";
  if (f.rfind("params_22", 0) == 0) return "eq. 22: " + esc(f.substr(10));
  return esc(f);
}

// Every filtered axis' sections (tab-cascade) and, where the design result has them, the stages
// that built each cascade with alpha after each (tab-stages).
std::string cascade_tables(const ReportInput& in) {
  if (in.cascades.empty()) return {};
  std::ostringstream o;
  o << "<table id=\"tab-cascade\"><caption>Filter cascades F<sub>l</sub> = Π<sub>k</sub> F<sub>lk</sub>, in series</caption>\n"
    << "<tr><th>axis</th><th>#</th><th>section</th><th>f [Hz]</th><th>ω or w<sub>z</sub>, w<sub>p</sub> [rad/s]</th>"
       "<th>ρ, η</th><th>gain</th><th>α of the axis [1/" << esc(in.error_unit) << "]</th></tr>\n";
  for (const AxisCascade& c : in.cascades)
    for (std::size_t k = 0; k < c.sections.size(); ++k) {
      const designer::FilterSection& sec = c.sections[k];
      o << "<tr data-axis=\"" << esc(axis_name(c.axis)) << "\"><td>" << esc(axis_name(c.axis)) << "</td><td>" << k + 1 << "</td>";
      if (sec.kind == designer::FilterSection::Kind::Peak) {
        o << "<td>peak (eq. 1)" << (sec.line_omega_rad_s > 0 ? ", line " + fixed(sec.line_omega_rad_s / (2.0 * M_PI), 3) + " Hz" : "")
          << "</td><td>" << fixed(sec.omega_rad_s / (2.0 * M_PI), 4) << "</td><td>ω = " << fixed(sec.omega_rad_s, 3)
          << "</td><td>" << num(sec.rho, 5) << ", " << num(sec.eta, 5) << "</td><td>ρ/η = "
          << (sec.eta > 0 ? fixed(db(sec.rho / sec.eta), 2) + " dB" : std::string("∞")) << "</td>";
      } else {
        o << "<td>" << lead_or_lag(sec) << " (1 + s/w<sub>z</sub>)/(1 + s/w<sub>p</sub>)</td><td>f<sub>z</sub> "
          << fixed(sec.w_z_rad_s / (2.0 * M_PI), 3) << ", f<sub>p</sub> " << fixed(sec.w_p_rad_s / (2.0 * M_PI), 3)
          << "</td><td>w<sub>z</sub> = " << fixed(sec.w_z_rad_s, 3) << ", w<sub>p</sub> = " << fixed(sec.w_p_rad_s, 3)
          << "</td><td>—</td><td>" << fixed(lead_max_phase_deg(sec), 1) << " deg at " << fixed(std::sqrt(sec.w_z_rad_s * sec.w_p_rad_s) / (2.0 * M_PI), 3)
          << " Hz; high-f " << fixed(db(sec.w_p_rad_s / sec.w_z_rad_s), 2) << " dB</td>";
      }
      o << "<td>" << (k == 0 && c.alpha > 0 ? num(c.alpha, 5) : std::string(k == 0 ? "n/a" : "")) << "</td></tr>\n";
    }
  o << "</table>\n";
  bool stages = false;
  for (const AxisCascade& c : in.cascades) stages = stages || !c.stages.empty();
  if (stages) {
    o << "<table id=\"tab-stages\"><caption>α per added section (how each cascade was reached)</caption>\n"
      << "<tr><th>axis</th><th>stage</th><th>sections</th><th>α [1/" << esc(in.error_unit) << "]</th><th>α / α of the paper's filter</th></tr>\n";
    for (const AxisCascade& c : in.cascades)
      for (const designer::CascadeStage& st : c.stages)
        o << "<tr data-axis=\"" << esc(axis_name(c.axis)) << "\"><td>" << esc(axis_name(c.axis)) << "</td><td>" << esc(st.what)
          << "</td><td>" << st.sections << "</td><td>" << num(st.alpha, 5) << "</td><td>"
          << (c.alpha_single > 0 ? num(st.alpha / c.alpha_single, 4) : std::string("n/a")) << "</td></tr>\n";
    o << "</table>\n";
  }
  return o.str();
}

std::string tables(const ReportInput& in) {
  std::ostringstream o;
  const double ff = filter_hz(in);
  o << "<section id=\"tables\"><div class=\"cols\">\n<table id=\"tab-filter\"><caption>Peak filter (eq. 1) and design</caption>\n";
  o << row("axis", esc(axis_name(in.axis)));
  o << row("status", esc(in.status) + (in.feasible ? "" : " — " + esc(in.reason)));
  o << row("ω", fixed(in.filter.omega_rad_s, 4) + " rad/s");
  o << row("f = ω/2π", fixed(ff, 4) + " Hz");
  if (in.has_filter) {
    o << row("ρ", num(in.filter.rho, 5));
    o << row("η", num(in.filter.eta, 5));
    o << row("peak gain ρ/η", num(in.filter.rho / in.filter.eta, 4) + " = " + fixed(db(in.filter.rho / in.filter.eta), 2) + " dB");
  } else {
    o << row("filter", "none (no feasible filter: the loop stays unchanged)");
  }
  o << row("α (eq. 18)", num(in.alpha, 5) + " 1/" + esc(in.error_unit));
  o << row("α_plain (no filter)", num(in.alpha_plain, 5) + " 1/" + esc(in.error_unit) +
                                      (in.alpha_plain > 0 && in.alpha > 0 ? " (α/α_plain = " + num(in.alpha / in.alpha_plain, 3) + ")" : ""));
  if (in.alpha_ng > 0) o << row("smallest infeasible α", num(in.alpha_ng, 5) + " 1/" + esc(in.error_unit));
  if (in.alpha_steps > 0) o << row("iterations", std::to_string(in.alpha_steps) + " α steps, " + std::to_string(in.socp_total) + " SOCPs");
  o << row("direct check eqs. 19-22", in.has_filter ? (in.constraints_hold ? "holds" : "<b>VIOLATED</b>") : "n/a");
  o << "</table>\n";

  o << cascade_tables(in);
  o << "<table id=\"tab-settings\"><caption>Settings</caption>\n";
  o << row("g<sub>m</sub>, Φ<sub>m</sub>", num(in.margins_required.gm_db, 3) + " dB, " + num(in.margins_required.pm_deg, 3) + " deg");
  o << row("circle (eqs. 14-15)", "centre −σ = " + num(-in.sigma, 5) + ", r<sub>m</sub> = " + num(in.r_m, 5));
  o << row("β (eq. 22)", num(in.beta, 4) + " (" + fixed(db(in.beta), 2) + " dB)");
  o << row("Gershgorin band", in.f_c_hz ? num(in.band_lo_hz, 4) + " – " + num(in.band_hi_hz, 4) + " Hz (f<sub>c</sub> = " +
                                             num(*in.f_c_hz, 4) + " Hz)"
                                       : std::string("not applied (no gain crossover)"));
  o << "</table>\n";

  o << "<table id=\"tab-margins\"><caption>Margins reached</caption>\n<tr><th></th><th>without filter</th><th>with filter</th></tr>\n";
  auto mrow = [&](const std::string& k, const std::string& a, const std::string& b) {
    o << "<tr><th>" << k << "</th><td>" << a << "</td><td>" << (in.has_filter ? b : "—") << "</td></tr>\n";
  };
  const auto& m0 = in.margins_without;
  const auto& m1 = in.margins_with;
  mrow("gain margin", opt_num(m0.gain_margin_db, 2, "dB"), opt_num(m1.gain_margin_db, 2, "dB"));
  mrow("phase margin", opt_num(m0.phase_margin_deg, 1, "deg"), opt_num(m1.phase_margin_deg, 1, "deg"));
  mrow("min distance to circle", num(m0.min_circle_distance, 3) + " at " + num(m0.min_circle_distance_f_hz, 4) + " Hz",
       num(m1.min_circle_distance, 3) + " at " + num(m1.min_circle_distance_f_hz, 4) + " Hz");
  mrow("min |1 + L|", num(m0.modulus_margin, 4), num(m1.modulus_margin, 4));
  o << "</table>\n";

  o << "<table id=\"tab-active\"><caption>Active constraints at the filter</caption>\n<tr><th>constraint</th><th>f [Hz]</th><th>g</th></tr>\n";
  if (in.active.empty()) o << "<tr><td colspan=\"3\">none</td></tr>\n";
  for (const auto& a : in.active)
    o << "<tr><td>" << family_name(a.family) << "</td><td>" << (a.f_hz > 0 ? fixed(a.f_hz, 3) : "—") << "</td><td>"
      << num(a.value, 3) << "</td></tr>\n";
  o << "</table>\n";

  if (in.rms_before) {
    o << "<table id=\"tab-rms\"><caption>RMS per axis [" << esc(in.error_unit) << "]</caption>\n<tr><th>axis</th><th>before</th><th>"
      << esc(after_name(in)) << "</th><th>change</th></tr>\n";
    for (int a = 0; a < kNumAxes; ++a) {
      const double b = (*in.rms_before)[a];
      o << "<tr><td>" << esc(axis_name(a)) << "</td><td>" << fixed(b, 3) << "</td>";
      if (in.rms_after) {
        const double v = (*in.rms_after)[a];
        o << "<td>" << fixed(v, 3) << "</td><td>" << percent_change(b, v) << "</td>";
      } else {
        o << "<td>—</td><td>—</td>";
      }
      o << "</tr>\n";
    }
    o << "</table>\n";
  }

  o << "<table id=\"tab-timings\"><caption>Timings</caption>\n";
  for (const auto& [k, v] : in.timings_s) o << row(esc(k), fixed(v * 1e3, 1) + " ms");
  o << "</table>\n";
  o << "<table id=\"tab-provenance\"><caption>Data provenance</caption>\n";
  for (const auto& [k, v] : in.provenance) o << row(esc(k), "<code>" + esc(v) + "</code>");
  o << row("\"after\" data", esc(after_label(in.after_kind)));
  o << "</table>\n";
  if (!in.warnings.empty()) {
    o << "<table id=\"tab-warnings\"><caption>Warnings</caption>\n";
    for (const auto& w : in.warnings) o << "<tr><td>" << esc(w) << "</td></tr>\n";
    o << "</table>\n";
  }
  o << "</div></section>\n";
  return o.str();
}

const char* kCss = R"(body{font-family:'DejaVu Sans','Liberation Sans',Arial,sans-serif;color:#1a1a1a;margin:0 auto;max-width:1000px;padding:16px 20px;background:#fafafa}
h1{font-size:21px;margin:4px 0 2px}h2{font-size:16px;margin:22px 0 6px;border-bottom:1px solid #ccc;padding-bottom:3px}
.sub{color:#555;font-size:13px;margin:0 0 10px}
.headline{display:flex;flex-wrap:wrap;gap:10px;margin:10px 0 6px}
.kpi{background:#fff;border:1px solid #ddd;border-radius:4px;padding:7px 12px;font-size:13px}.kpi b{font-size:17px;display:block}
.bad{border-color:#D55E00;background:#fff4ee}
figure{background:#fff;border:1px solid #ddd;border-radius:4px;margin:10px 0;padding:8px;overflow-x:auto}
figure svg{display:block;margin:0 auto;max-width:100%;height:auto}
figcaption{font-size:12.5px;color:#333;margin-top:6px;line-height:1.4}
.cols{display:flex;flex-wrap:wrap;gap:14px;align-items:flex-start}
table{border-collapse:collapse;background:#fff;font-size:12.5px;border:1px solid #ddd}
caption{font-weight:600;text-align:left;padding:4px 2px;font-size:13px}
th,td{padding:3px 8px;border-bottom:1px solid #eee;text-align:left;vertical-align:top}th{font-weight:600;color:#333}
code{font-size:11.5px;word-break:break-all}
nav a{margin-right:12px;font-size:13px;color:#0060a0}
)";

}  // namespace

const char* after_label(AfterKind kind) { return kind == AfterKind::Measured ? "measured" : "predicted (eq. 29)"; }

void ReportInput::validate() const {
  auto bad = [](const std::string& m) { throw std::invalid_argument("report: " + m); };
  if (axis < 0 || axis >= kNumAxes) bad("axis index out of range");
  const std::size_t n = frequency.freq_hz.size();
  if (n < 2) bad("the frequency data needs >= 2 points");
  if (frequency.loop_without.size() != n || frequency.disturbance.size() != n || frequency.lambda.size() != n)
    bad("frequency data: loop_without, disturbance and lambda need one value per frequency point");
  if (!frequency.loop_with.empty() && frequency.loop_with.size() != n) bad("frequency data: loop_with has the wrong size");
  if (has_filter && frequency.loop_with.empty()) bad("has_filter but no loop_with");
  for (std::size_t k = 0; k < n; ++k) {
    if (!(frequency.freq_hz[k] > 0) || (k > 0 && !(frequency.freq_hz[k] > frequency.freq_hz[k - 1])))
      bad("frequencies must be > 0 and increasing (point " + std::to_string(k + 1) + ")");
    if (!std::isfinite(std::abs(frequency.loop_without[k]))) bad("non-finite loop without filter at point " + std::to_string(k + 1));
  }
  if (!(std::isfinite(filter.omega_rad_s) && filter.omega_rad_s > 0)) bad("omega must be finite and > 0 rad/s");
  if (has_filter && !(std::isfinite(filter.rho) && std::isfinite(filter.eta) && filter.eta > 0 && filter.rho > filter.eta))
    bad("filter needs 0 < eta < rho");
  if (!(std::isfinite(sigma) && std::isfinite(r_m) && r_m > 0)) bad("circle condition (sigma, r_m) not set");
  if (regions.empty()) bad("no scan regions");
  for (const auto& r : regions) {
    if (r.before.empty() || r.t_before_s.size() != r.before.size())
      bad("region " + std::to_string(r.region) + ": time and error series differ in length or are empty");
    if (r.t_after_s.size() != r.after.size()) bad("region " + std::to_string(r.region) + ": after series sizes differ");
    if (r.spectrum_before.size() != r.spectrum_freq_hz.size() ||
        (!r.spectrum_after.empty() && r.spectrum_after.size() != r.spectrum_freq_hz.size()))
      bad("region " + std::to_string(r.region) + ": spectrum sizes differ");
  }
  if (!rms_before) bad("rms_before missing");
  if (has_filter && cascades.empty()) bad("has_filter but no cascade (a single filter is a cascade of one peak)");
  for (std::size_t i = 0; i < cascades.size(); ++i) {
    const AxisCascade& c = cascades[i];
    const std::string where = "cascade of axis " + axis_name(c.axis);
    if (c.axis < 0 || c.axis >= kNumAxes) bad("cascade axis index out of range");
    if (i == 0 && c.axis != axis) bad("the first cascade is not the designed axis'");
    if (c.sections.empty()) bad(where + ": no section");
    for (const auto& sec : c.sections) {
      if (sec.kind == designer::FilterSection::Kind::Peak
              ? !(std::isfinite(sec.omega_rad_s) && sec.omega_rad_s > 0 && std::isfinite(sec.rho) && sec.eta > 0 && sec.rho >= sec.eta)
              : !(std::isfinite(sec.w_z_rad_s) && sec.w_z_rad_s > 0 && std::isfinite(sec.w_p_rad_s) && sec.w_p_rad_s > 0))
        bad(where + ": a section with a non-finite or non-positive coefficient (peak: 0 < eta <= rho; lead: w_z, w_p > 0)");
    }
    const std::size_t m = c.frequency.freq_hz.size();
    if (m < 2 || c.frequency.loop_without.size() != m || c.frequency.loop_with.size() != m ||
        c.frequency.disturbance.size() != m || c.frequency.lambda.size() != m)
      bad(where + ": frequency data need one value per frequency point");
  }
}

std::string render_html_report(const ReportInput& in) {
  in.validate();
  std::ostringstream o;
  const double ff = filter_hz(in);
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << esc(in.title) << " — axis "
    << esc(axis_name(in.axis)) << "</title>\n<style>\n" << kCss << "</style>\n</head>\n<body>\n";
  o << "<h1>" << esc(in.title) << " — axis " << esc(axis_name(in.axis)) << "</h1>\n";
  o << "<p class=\"sub\">Data-based peak filter F(s) = (s² + 2ρωs + ω²)/(s² + 2ηωs + ω²) (eq. 1)"
    << (in.cascades.empty() || (in.cascades.size() == 1 && in.cascades.front().sections.size() == 1)
            ? std::string()
            : std::string(", in cascades F = Π F_k with an optional lead/lag (1 + s/w_z)/(1 + s/w_p) (beyond the paper)"))
    << "; "
    << (has_after(in) ? "\"after\" = " + esc(after_label(in.after_kind)) : std::string("no \"after\" data (no filter)")) << (in.generated_utc.empty() ? "" : "; generated " + esc(in.generated_utc)) << "</p>\n";
  // headline figures
  o << "<div class=\"headline\">\n";
  if (in.rms_before && in.rms_after) {
    const double b = (*in.rms_before)[in.axis], a = (*in.rms_after)[in.axis];
    o << "<div class=\"kpi\">RMS " << esc(axis_name(in.axis)) << ", " << esc(after_label(in.after_kind)) << "<b>" << num(b, 4)
      << " → " << num(a, 4) << " " << esc(in.error_unit) << " (" << percent_change(b, a) << ")</b></div>\n";
  }
  o << "<div class=\"kpi" << (in.feasible ? "" : " bad") << "\">status<b>" << esc(in.status) << "</b></div>\n";
  o << "<div class=\"kpi\">filter frequency<b>" << fixed(ff, 3) << " Hz (" << fixed(in.filter.omega_rad_s, 2) << " rad/s)</b></div>\n";
  if (in.has_filter)
    o << "<div class=\"kpi\">ρ, η, peak gain<b>" << num(in.filter.rho, 4) << ", " << num(in.filter.eta, 4) << ", " << fixed(db(in.filter.rho / in.filter.eta), 1)
      << " dB</b></div>\n";
  for (const AxisCascade& c : in.cascades)
    if (c.sections.size() > 1 || c.axis != in.axis)
      o << "<div class=\"kpi\">cascade " << esc(axis_name(c.axis)) << "<b>" << esc(cascade_words(c.sections)) << "</b></div>\n";
  if (in.alpha_plain > 0 && in.alpha > 0)
    o << "<div class=\"kpi\">α / α_plain<b>" << num(in.alpha / in.alpha_plain, 3) << "</b></div>\n";
  else
    o << "<div class=\"kpi\">α_plain (no filter)<b>" << num(in.alpha_plain, 4) << " 1/" << esc(in.error_unit) << "</b></div>\n";
  o << "</div>\n";
  if (!in.feasible)
    o << "<p class=\"kpi bad\"><b>No feasible peak filter.</b> " << esc(in.reason)
      << (in.reason.empty() || in.reason.back() == '.' ? "" : ".")
      << " The loop is left unchanged; the figures show the loop without filter.</p>\n";
  o << "<nav><a href=\"#fig-sensitivity\">sensitivity</a><a href=\"#fig-nyquist\">Nyquist</a>";
  for (const AxisCascade& c : in.cascades) o << "<a href=\"#fig-bode-" << esc(axis_name(c.axis)) << "\">Bode " << esc(axis_name(c.axis)) << "</a>";
  o << "<a href=\"#fig-error-time\">error "
       "time series</a><a href=\"#fig-spectrum\">spectra</a><a href=\"#fig-rms\">RMS</a><a href=\"#tables\">tables</a></nav>\n";
  o << "<h2>Loop shape</h2>\n" << fig_sensitivity(in, designed_view(in)) << fig_nyquist(in, designed_view(in));
  if (!in.cascades.empty()) {
    o << "<h2>Filter cascade" << (in.cascades.size() > 1 ? "s" : "") << "</h2>\n";
    for (const AxisCascade& c : in.cascades) o << fig_bode(in, c);
    for (std::size_t i = 1; i < in.cascades.size(); ++i) {
      o << "<h2>Loop shape, axis " << esc(axis_name(in.cascades[i].axis)) << "</h2>\n";
      o << fig_sensitivity(in, axis_view(in.cascades[i])) << fig_nyquist(in, axis_view(in.cascades[i]));
    }
  }
  o << "<h2>Scan error" << (has_after(in) ? ", before and " + esc(after_label(in.after_kind)) : std::string(" (no filter)"))
    << "</h2>\n"
    << fig_error_time(in) << fig_spectrum(in) << fig_rms(in);
  o << "<h2>Design data</h2>\n" << tables(in);
  o << "</body>\n</html>\n";
  return o.str();
}

void write_html_report(const ReportInput& input, const std::string& path) {
  const std::string html = render_html_report(input);
  io::write_file_atomically(path, html);
}

}  // namespace scantwin::report
