// Amplitude spectra of the scan error record (paper section 4.2: "the error spectrum and disturbance
// spectrum are averaged in four scan regions").
//
// Two evaluations, used consistently:
//  * region_spectra_at(): the DTFT evaluated EXACTLY at given frequencies (the FRF points), per region:
//      E_r(f) = (2 / sum_n w_n) * sum_n w_n (x_n - mean(x)) exp(-j 2 pi f n T_r),
//    w = symmetric Hann window w_n = 0.5 (1 - cos(2 pi n / (N - 1))), T_r the region's sample period,
//    n counted from the region's first sample. A sine of amplitude A at f reads |E_r(f)| = A (up to the
//    window's leakage). This is what the disturbance estimate (eq. 10) and the peak search use: no
//    interpolation between FFT bins and FRF points is needed. Evaluated term by term for fewer than 64
//    frequencies, else by a non-uniform FFT (FFTW; Gaussian gridding, Greengard & Lee 2004) whose
//    error is ~1e-13 of the largest amplitude (tests/designer/test_spectra.cpp, against brute force):
//    O(n log n) per region instead of O(n x frequencies), 311 -> 13 ms on a twin scan (bench_design).
//    Its FFTW plans are made once per length and kept; thread-safe (planning is serialized).
//  * FftSpectrumAnalyzer: the same windowed, mean-removed, 2/sum(w)-scaled spectrum on the FFT bins
//    f_k = k / (N T_r), k = 0..N/2, computed with FFTW (plans created once per length and reused);
//    for plots and a cross-check of the peak on bins.
#pragma once

#include <fftw3.h>

#include <map>
#include <memory>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/scan_record.h"

namespace scantwin::designer {

// Symmetric Hann window of length n (n >= 2).
std::vector<double> hann_window(std::size_t n);

// Complex spectra per region (outer index: region in record order), per frequency, 6 axes.
using RegionSpectra = std::vector<std::vector<Vec6c>>;

// Exact DTFT at freq_hz (Hz) for every region of the record, as described above.
RegionSpectra region_spectra_at(const ScanRecord& record, const std::vector<double>& freq_hz);

// Region-averaged amplitude, equal weight per region: mean_r |X_r(f_k)| per axis.
std::vector<Vec6> average_amplitude(const RegionSpectra& spectra);

// average_amplitude(region_spectra_at(record, freq_hz)) where only `axis` is read: only that axis is
// evaluated (the other entries 0). The direct sum (fewer than 64 frequencies) gives bit for bit that
// axis' value of the six-axis evaluation; the NUFFT one transform instead of six (equal to rounding,
// its error bound is the same).
std::vector<Vec6> average_amplitude_at(const ScanRecord& record, const std::vector<double>& freq_hz, int axis);

// Amplitude spectrum of one region on its FFT bins (FFTW r2c).
struct BinSpectrum {
  std::vector<double> freq_hz;     // k / (N T), k = 0..N/2
  std::vector<Vec6> amplitude;     // per bin, 6 axes, scaled as above
};

// Holds FFTW plans (one per signal length, created on first use with FFTW_ESTIMATE and reused).
// FFTW buffers and plans by signal length n (FFTW_ESTIMATE), kept for reuse: `real` (n samples),
// `spec` (its n / 2 + 1 bins), the r2c plan real -> spec and, where asked for, the c2r plan
// spec -> real (it overwrites spec). One cache per thread; plans are made and destroyed under one
// mutex shared with every FFTW plan of designer/core (FFTW's planner is not thread-safe).
class FftwPlanCache {
 public:
  struct Plan {
    std::size_t n = 0;
    double* real = nullptr;
    fftw_complex* spec = nullptr;
    fftw_plan forward = nullptr, backward = nullptr;
  };
  explicit FftwPlanCache(bool with_backward) : with_backward_(with_backward) {}
  ~FftwPlanCache();
  FftwPlanCache(const FftwPlanCache&) = delete;
  FftwPlanCache& operator=(const FftwPlanCache&) = delete;
  Plan& get(std::size_t n);

 private:
  bool with_backward_;
  std::map<std::size_t, Plan> plans_;
};

// One analyzer per thread (its plans are its own; their creation is serialized with every other plan
// made in designer/core).
class FftSpectrumAnalyzer {
 public:
  // only_axis >= 0: only that axis' amplitude (the others 0), bit for bit the same as in the full call.
  BinSpectrum region_spectrum(const RegionRecord& region, int only_axis = -1);

 private:
  FftwPlanCache plans_{false};
};

}  // namespace scantwin::designer
