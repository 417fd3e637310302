// Peak frequency omega of the filter (paper section 4.2: "the frequency in which the power spectra of
// the scanning error is the maximum"): the FRF point with the largest region-averaged |e_axis| inside
// the band, refined by the vertex of a parabola through (log f, log|e|) at that point and its two
// neighbours (no refinement at a band edge or if the three points are not a strict local maximum).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "twin/frequency_response.h"
#include "twin/scan_record.h"

namespace scantwin::designer {

struct PeakEstimate {
  double f_hz = 0.0;        // refined peak frequency
  double omega_rad_s = 0.0; // 2 pi f_hz
  std::size_t index = 0;    // FRF point with the largest amplitude
  double amplitude = 0.0;   // averaged |e| at that point
  bool refined = false;
};

// freq_hz: FRF grid; amplitude[k](axis): averaged |e|. band_hz absent = the whole grid.
// Throws std::invalid_argument if no grid point lies in the band.
PeakEstimate find_peak(const std::vector<double>& freq_hz, const std::vector<Vec6>& amplitude, int axis,
                       const std::optional<std::array<double, 2>>& band_hz = std::nullopt);

// Cross-check on FFT bins (FFTW, spectra.h): per region, the bin f_b = b / (N T) inside the band (and inside
// [f_lo, f_hi] of the FRF grid when given) with the largest Hann-windowed amplitude of `axis`. The bin
// spacing is 1 / (N T) (0.3-0.5 Hz for 2-3 s regions), so this is coarser than find_peak.
std::vector<double> region_bin_peaks_hz(const ScanRecord& record, int axis,
                                        const std::optional<std::array<double, 2>>& band_hz);

// Between-points check of the peak search (find_peak sees the spectrum only at the FRF points): the
// averaged |e_axis| evaluated exactly (region_spectra_at) at `sub` points inside each FRF interval next to
// the `top` largest local maxima of amplitude in the band. A coarse FRF grid can step over the largest
// line of the error spectrum; this finds it when it lies next to one of those maxima.
struct BetweenPointsCheck {
  double f_hz = 0.0;       // where the largest value between FRF points was found
  double amplitude = 0.0;  // that value (0 if no interval was checked)
};
BetweenPointsCheck check_between_points(const ScanRecord& record, const std::vector<double>& freq_hz,
                                        const std::vector<Vec6>& amplitude, int axis,
                                        const std::optional<std::array<double, 2>>& band_hz, int top = 5,
                                        int sub = 8);

// Vertex abscissa of the parabola through (x0,y0), (x1,y1), (x2,y2) (x0 < x1 < x2).
double parabola_vertex(double x0, double y0, double x1, double y1, double x2, double y2);

}  // namespace scantwin::designer
