// Self-contained HTML report of one peak-filter design on the designed axis:
// inline SVG only (no network, no script, no external fonts/CSS), with the paper's figures
//   fig-sensitivity  |S_ll| with and without the filter against 1/|W_S| = 1/(alpha |d_l|)  (Figs. 10, 13)
//   fig-nyquist      L = P_ll C_l F with/without the filter, circle condition (eqs. 14-15),
//                    generalized Gershgorin bands r_g = lambda |L| (eq. 17), the -1 point  (Figs. 11, 12, 14)
//   fig-error-time   error time series per scan region before/after                     (Fig. 16)
//   fig-spectrum     amplitude spectra per region before/after, filter frequency marked (Fig. 17)
//   fig-rms          RMS per axis before/after                                          (Fig. 18)
//   fig-bode-<axis>  Bode plot (magnitude dB, phase deg) of every filtered axis' cascade and its sections
//   fig-sensitivity-<axis>, fig-nyquist-<axis>  as above, for every other filtered axis (issue 20)
// plus tables: filter, alpha, status, active constraints, margins reached, timings, provenance.
//
// "after" is either the eq. 29 prediction (offline designer) or a measured scan with the filter
// (distributed twin); ReportInput::after_kind says which and every label follows it.
#pragma once

#include <array>
#include <complex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "designer/core/design.h"
#include "designer/core/options.h"
#include "twin/io/data_files.h"
#include "twin/peak_filter.h"
#include "twin/scan_record.h"

namespace scantwin::report {

enum class AfterKind { Predicted, Measured };
// "predicted (eq. 29)" or "measured".
const char* after_label(AfterKind kind);

// Frequency-domain data of the designed axis l on the FRF grid.
struct FrequencyData {
  std::vector<double> freq_hz;                      // FRF points, Hz, increasing
  std::vector<std::complex<double>> loop_without;   // L0 = P_ll C_l (dimensionless)
  std::vector<std::complex<double>> loop_with;      // L = P_ll C_l F_n / F_d (empty: no filter)
  std::vector<double> disturbance;                  // |d_l| of eq. 10, count
  std::vector<double> lambda;                       // interaction index applied (0 outside the band), eq. 16
};

// One scan region of the designed axis, before and after.
struct RegionData {
  int region = 0;
  std::vector<double> t_before_s, before;  // time s, error count
  std::vector<double> t_after_s, after;    // empty when there is no "after"
  std::vector<double> spectrum_freq_hz;    // FFT bins (Hann, mean removed, 2/sum(w): a sine of amplitude A reads A)
  std::vector<double> spectrum_before, spectrum_after;  // count; after may be empty
};

struct ConstraintPoint {
  std::string family;  // ws_19, circle_20, gershgorin_21, params_22
  double f_hz = 0.0;   // 0 for params_22
  double value = 0.0;  // normalized g (0 = exactly active)
};

struct MarginsData {
  std::optional<double> gain_margin_db, phase_margin_deg;
  double min_circle_distance = 0.0;       // min_k |L_k + sigma| - r_m
  double min_circle_distance_f_hz = 0.0;
  double modulus_margin = 0.0;            // min_k |1 + L_k|
};

// One axis' whole filter cascade F_l = prod_k F_lk (issue 20, beyond the paper): peak filters of
// eq. 1 and an optional lead/lag (1 + s/w_z)/(1 + s/w_p); a single filter is a cascade of one peak.
struct AxisCascade {
  int axis = 0;
  designer::Cascade sections;  // in series (designer/core/filter_section.h)
  double alpha = 0.0;          // the axis' alpha, 1/count (0: unknown)
  double alpha_single = 0.0;   // the paper's single filter it was grown from, 1/count (0: unknown)
  std::vector<designer::CascadeStage> stages;  // alpha after each added section (empty: not in the result)
  // The axis' loop on the FRF grid: L0 = P_ll C_l, L = L0 F_l (the designed axis': ReportInput::frequency).
  FrequencyData frequency;
  double alpha_plain = 0.0;    // eq. 19's bound of the loop without filter on this axis
  std::optional<double> f_c_hz;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
};

struct ReportInput {
  std::string title = "Peak-filter design report";
  std::string generated_utc;  // free text, e.g. "2026-12-13 04:30 UTC" (empty: omitted)
  int axis = 0;               // designed axis index (twin/axes.h)
  std::string error_unit = "count";

  // Filter of eq. 1 (has_filter false: no feasible filter, the loop stays unchanged).
  bool has_filter = false;
  PeakFilter filter;
  // Design outcome.
  bool feasible = false;
  std::string status;   // Feasible / Infeasible / SolverFailure, or the filter file's status
  std::string reason;   // one line when not feasible
  std::vector<std::string> warnings;
  double alpha = 0.0;        // 1/count, eq. 12 scaling reached
  double alpha_plain = 0.0;  // supported by the loop without the filter
  double alpha_ng = 0.0;     // smallest alpha found infeasible (0: unknown)
  int alpha_steps = 0, socp_total = 0;
  // Settings (eqs. 14-15, 22) and the Gershgorin band.
  twin::MarginSpec margins_required;
  double beta = 2.0;
  double sigma = 0.0, r_m = 0.0;
  std::optional<double> f_c_hz;
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  std::vector<ConstraintPoint> active;
  MarginsData margins_without, margins_with;
  bool constraints_hold = false;  // direct evaluation of eqs. 19-22 at the filter
  std::vector<std::pair<std::string, double>> timings_s;      // label, seconds
  std::vector<std::pair<std::string, std::string>> provenance;  // role, file / description

  FrequencyData frequency;
  // Every filtered axis' cascade, the designed axis first (its loop_with = frequency.loop_with, with
  // the whole cascade); empty without a filter. Sensitivity, Nyquist and Bode show all of them.
  std::vector<AxisCascade> cascades;
  AfterKind after_kind = AfterKind::Predicted;
  std::vector<RegionData> regions;
  std::optional<std::array<double, 6>> rms_before, rms_after;  // pooled over regions, count, per axis

  // Throws std::invalid_argument naming the first inconsistency (sizes, axis, non-finite filter).
  void validate() const;
};

// Where the data came from (shown in the provenance table; empty entries omitted).
struct ReportSources {
  std::string plant, controller, errors, disturbance, filter, config, measured;
};

// From a design run (designer::design_peak_filter). Recomputes the frequency data with the designer's
// public functions (make_design_grid, loop_with_filter, estimate_disturbance when the input has no
// disturbance), the eq. 29 prediction per region (Eq29Predictor) unless `measured_after` is given,
// spectra with FftSpectrumAnalyzer and RMS with pooled_rms. Throws std::invalid_argument for
// inconsistent input (e.g. measured regions that do not match the errors' regions).
ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const designer::DesignResult& result, const ReportSources& sources = {},
                              const ScanRecord* measured_after = nullptr);

// From a filter.json written earlier (designer design --out) and the same data files: margins,
// active constraints and alpha_plain recomputed directly (check_constraints / check_cascade,
// loop_margins, alpha_limit) with the whole cascade of its "cascade" key when it has one
// (designer/io/filter_cascade.h, read strictly: a bad cascade is std::invalid_argument naming it);
// timings/status/alpha_ng and the stages taken from the file's extra keys when present.
ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const io::FilterResultFile& filter, const ReportSources& sources = {},
                              const ScanRecord* measured_after = nullptr);

// From several axes' design (designer design --axis x,y or a cascade: design_axes): the first axis'
// report (as above) with every feasible axis' cascade, the stages that raised alpha, and the eq. 29
// prediction with all of them at once.
ReportInput make_report_input(const designer::DesignInput& input, const designer::Options& options,
                              const designer::MultiAxisResult& result, const ReportSources& sources = {});

// The HTML page (UTF-8). Calls input.validate().
std::string render_html_report(const ReportInput& input);
// Renders and writes atomically; throws std::runtime_error naming the path when it cannot be written.
void write_html_report(const ReportInput& input, const std::string& path);

}  // namespace scantwin::report
