// Scan-error prediction with the filter, paper eq. 29:
//   e^w(j w) = (I + P C F)^-1 (I + P C) e(j w)
// Per region: FFT (FFTW r2c) of the RAW errors (no window, mean kept), at every bin f_b = b / (N T)
// T(f_b) = (I + P C F)^-1 (I + P C) applied to the 6-vector of bins, inverse FFT (c2r, / N).
// P and C at a bin: linear interpolation in log f of the real and imaginary parts between the two
// neighbouring FRF points; F (eq. 1, only on the designed axis) is evaluated exactly at the bin.
// Bins outside the FRF grid [f_0, f_last] (including DC) use T = I: there is no FRF data there, and the
// peak filter is ~1 far from omega, so the loop is left unchanged.
// RMS: sqrt(mean of e^2) over all samples of all regions pooled, per axis.
// Accuracy (tests/designer/test_prediction_vs_twin.cpp): in steady state exact (second half of every
// region within 0.03 % of the twin). The FFT treats each region as periodic, so the first seconds of a
// predicted region carry the transient of the wrap from its end to its start, while on the stage the
// filter runs on through the turn-around before the region (not in the record): whole-region RMS
// predictions come out 4-21 % pessimistic, the more the stronger the suppressed line.
#pragma once

#include <fftw3.h>

#include <array>
#include <functional>
#include <limits>
#include <map>
#include <vector>

#include "designer/core/filter_section.h"
#include "designer/core/spectra.h"
#include "twin/frequency_response.h"
#include "twin/peak_filter.h"
#include "twin/scan_record.h"

namespace scantwin::designer {

// P and C interpolated at f_hz (linear in log f, re and im separately). Returns false outside the grid.
bool interpolate_loop(const PlantFrf& plant, const ControllerFrf& controller, double f_hz, Mat6c& P, Vec6c& C);

// Holds the FFTW plans (r2c and c2r per region length, created once, reused). Not thread-safe.
class Eq29Predictor {
 public:
  Eq29Predictor(const PlantFrf& plant, const ControllerFrf& controller);
  ~Eq29Predictor();
  Eq29Predictor(const Eq29Predictor&) = delete;
  Eq29Predictor& operator=(const Eq29Predictor&) = delete;

  // Errors with the filter `filter` on axis `axis` (the other axes' filters are 1).
  ScanRecord predict(const ScanRecord& record, int axis, const PeakFilter& filter);

  // Peak filters per axis, in series (F_l = product of eq. 1 over the list; empty: F_l = 1).
  using FilterBank = std::array<std::vector<PeakFilter>, kNumAxes>;
  // The general form of eq. 29 for a record measured with the filters `from` active:
  //   e_to = (I + P C F_to)^-1 (I + P C F_from) e
  // to = {} gives the errors as they would have been without any peak filter (the designer's
  // input condition), e.g. to design again while a filter is running.
  // max_gain: bins where the map T = (I + P C F_to)^-1 (I + P C F_from) has an infinity norm
  // above it are left as measured (T = I). Removing a running peak filter multiplies the
  // residual inside its band by up to |1 + L F| / |1 + L| (its peak gain rho / eta, 50-60 dB),
  // and that residual is mostly the filter's start transient and noise: the data hold too little
  // information there, so the reconstruction would be noise amplified ~1000x. With a cap, e_to
  // inside the running filter's band is the measured (filtered) error, a lower bound.
  ScanRecord transform(const ScanRecord& record, const FilterBank& from, const FilterBank& to,
                       double max_gain = std::numeric_limits<double>::infinity());

  // Eq. 29 with a cascade of sections per axis (filter_section.h; empty: F_l = 1), from errors measured
  // without any filter: e_to = (I + P C F)^-1 (I + P C) e.
  using CascadeBank = std::array<Cascade, kNumAxes>;
  ScanRecord predict_cascades(const ScanRecord& record, const CascadeBank& to);
  // transform() with cascades (issue 20): e_to = (I + P C F_to)^-1 (I + P C F_from) e, e measured with
  // the cascades `from` running (the running designer removes a running cascade with its lead/lag).
  ScanRecord transform_cascades(const ScanRecord& record, const CascadeBank& from, const CascadeBank& to,
                                double max_gain = std::numeric_limits<double>::infinity());

 private:
  // The transform with F_from(w), F_to(w) given per bin (w in rad/s).
  ScanRecord transform_with(const ScanRecord& record, const std::function<Vec6c(double)>& F_from,
                            const std::function<Vec6c(double)>& F_to, double max_gain);
  const PlantFrf& plant_;
  const ControllerFrf& controller_;
  FftwPlanCache plans_{true};
};

// Per-axis RMS over all samples of all regions.
Vec6 pooled_rms(const ScanRecord& record);

}  // namespace scantwin::designer
