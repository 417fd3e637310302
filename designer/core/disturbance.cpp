#include "designer/core/disturbance.h"

#include <stdexcept>

namespace scantwin::designer {

DisturbanceSpectrum estimate_disturbance(const PlantFrf& plant, const ControllerFrf& controller,
                                         const RegionSpectra& error_spectra) {
  const std::size_t nf = plant.size();
  if (controller.size() != nf || plant.P.size() != nf)
    throw std::invalid_argument("estimate_disturbance: plant and controller have different frequency counts");
  if (error_spectra.empty()) throw std::invalid_argument("estimate_disturbance: no regions");
  DisturbanceSpectrum d;
  d.freq_hz = plant.freq_hz;
  d.amplitude.assign(nf, Vec6::Zero());
  for (const auto& region : error_spectra) {
    if (region.size() != nf) throw std::invalid_argument("estimate_disturbance: error spectra not on the FRF grid");
    for (std::size_t k = 0; k < nf; ++k) {
      // (I + P C) e with C diagonal: (P C)(o, i) = P(o, i) C_i.
      const Mat6c PC = plant.P[k] * controller.C[k].asDiagonal();
      const Vec6c dk = region[k] + PC * region[k];  // eq. 10
      d.amplitude[k] += dk.cwiseAbs();
    }
  }
  for (auto& v : d.amplitude) v /= static_cast<double>(error_spectra.size());
  return d;
}

DisturbanceSpectrum estimate_disturbance(const PlantFrf& plant, const ControllerFrf& controller,
                                         const ScanRecord& record) {
  return estimate_disturbance(plant, controller, region_spectra_at(record, plant.freq_hz));
}

}  // namespace scantwin::designer
