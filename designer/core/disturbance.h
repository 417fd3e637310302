// Output disturbance estimate, paper eq. 10: d_r(j w_k) = S^-1 e_r = (I + P C) e_r at each FRF point,
// per region r (loop without the filter being designed); amplitudes |d_l| averaged over the regions
// with equal weight (section 4.2). e_r is the exact DTFT of region r at the FRF points (spectra.h).
#pragma once

#include "designer/core/spectra.h"
#include "twin/frequency_response.h"
#include "twin/scan_record.h"

namespace scantwin::designer {

// Throws std::invalid_argument if plant and controller grids differ in size or the record is empty.
DisturbanceSpectrum estimate_disturbance(const PlantFrf& plant, const ControllerFrf& controller,
                                         const RegionSpectra& error_spectra);
DisturbanceSpectrum estimate_disturbance(const PlantFrf& plant, const ControllerFrf& controller,
                                         const ScanRecord& record);

}  // namespace scantwin::designer
