#include "designer/core/prediction.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace scantwin::designer {

bool interpolate_loop(const PlantFrf& plant, const ControllerFrf& controller, double f_hz, Mat6c& P, Vec6c& C) {
  const auto& f = plant.freq_hz;
  if (f.empty() || !(f_hz >= f.front()) || !(f_hz <= f.back())) return false;
  auto it = std::upper_bound(f.begin(), f.end(), f_hz);
  std::size_t k1 = static_cast<std::size_t>(it - f.begin());
  if (k1 >= f.size()) k1 = f.size() - 1;  // f_hz == f.back()
  const std::size_t k0 = k1 == 0 ? 0 : k1 - 1;
  if (k0 == k1) {
    P = plant.P[k0];
    C = controller.C[k0];
    return true;
  }
  const double t = (std::log(f_hz) - std::log(f[k0])) / (std::log(f[k1]) - std::log(f[k0]));
  // (1 - t) z0 + t z1 on complex values == separate linear interpolation of re and im.
  P = (1.0 - t) * plant.P[k0] + t * plant.P[k1];
  C = (1.0 - t) * controller.C[k0] + t * controller.C[k1];
  return true;
}

Eq29Predictor::Eq29Predictor(const PlantFrf& plant, const ControllerFrf& controller)
    : plant_(plant), controller_(controller) {
  if (plant.size() != controller.size() || plant.P.size() != plant.size() || controller.C.size() != controller.size())
    throw std::invalid_argument("Eq29Predictor: plant and controller need the same frequency points");
}

Eq29Predictor::~Eq29Predictor() = default;

ScanRecord Eq29Predictor::predict(const ScanRecord& record, int axis, const PeakFilter& filter) {
  if (axis < 0 || axis >= kNumAxes) throw std::invalid_argument("Eq29Predictor: axis index out of range");
  FilterBank to;
  to[static_cast<std::size_t>(axis)].push_back(filter);
  return transform(record, FilterBank{}, to);
}

namespace {
Vec6c bank_frf(const Eq29Predictor::FilterBank& bank, double omega_rad_s) {
  Vec6c F = Vec6c::Ones();
  for (int a = 0; a < kNumAxes; ++a)
    for (const auto& p : bank[static_cast<std::size_t>(a)]) F(a) *= peak_filter_frf(omega_rad_s, p);
  return F;
}
}  // namespace

ScanRecord Eq29Predictor::transform(const ScanRecord& record, const FilterBank& from, const FilterBank& to,
                                    double max_gain) {
  if (!(max_gain > 0.0)) throw std::invalid_argument("Eq29Predictor: max_gain must be > 0");
  for (const FilterBank* b : {&from, &to})
    for (const auto& list : *b)
      for (const auto& p : list)
        if (!(std::isfinite(p.omega_rad_s) && std::isfinite(p.rho) && std::isfinite(p.eta) && p.omega_rad_s > 0.0 &&
              p.eta > 0.0 && p.rho > 0.0))
          throw std::invalid_argument("Eq29Predictor: a peak filter needs finite omega, rho, eta > 0");
  return transform_with(
      record, [&](double w) { return bank_frf(from, w); }, [&](double w) { return bank_frf(to, w); }, max_gain);
}

namespace {
void require_finite_cascades(const Eq29Predictor::CascadeBank& bank) {
  for (const Cascade& c : bank)
    for (const FilterSection& s : c) {
      const bool ok = s.kind == FilterSection::Kind::Peak
                          ? std::isfinite(s.omega_rad_s) && std::isfinite(s.rho) && std::isfinite(s.eta) &&
                                s.omega_rad_s > 0.0 && s.eta >= 0.0 && s.rho >= 0.0
                          : std::isfinite(s.w_z_rad_s) && std::isfinite(s.w_p_rad_s) && s.w_z_rad_s > 0.0 &&
                                s.w_p_rad_s > 0.0;
      if (!ok) throw std::invalid_argument("Eq29Predictor: a cascade section needs finite coefficients (omega, w_z, w_p > 0; rho, eta >= 0)");
    }
}
Vec6c bank_cascade_frf(const Eq29Predictor::CascadeBank& bank, double w) {
  Vec6c F;
  for (int a = 0; a < kNumAxes; ++a) F(a) = cascade_frf(bank[static_cast<std::size_t>(a)], w);
  return F;
}
}  // namespace

ScanRecord Eq29Predictor::predict_cascades(const ScanRecord& record, const CascadeBank& to) {
  require_finite_cascades(to);
  return transform_with(
      record, [](double) { return Vec6c(Vec6c::Ones()); }, [&](double w) { return bank_cascade_frf(to, w); },
      std::numeric_limits<double>::infinity());
}

ScanRecord Eq29Predictor::transform_cascades(const ScanRecord& record, const CascadeBank& from, const CascadeBank& to,
                                             double max_gain) {
  if (!(max_gain > 0.0)) throw std::invalid_argument("Eq29Predictor: max_gain must be > 0");
  require_finite_cascades(from);
  require_finite_cascades(to);
  return transform_with(
      record, [&](double w) { return bank_cascade_frf(from, w); }, [&](double w) { return bank_cascade_frf(to, w); },
      max_gain);
}

ScanRecord Eq29Predictor::transform_with(const ScanRecord& record, const std::function<Vec6c(double)>& F_from_of,
                                         const std::function<Vec6c(double)>& F_to_of, double max_gain) {
  ScanRecord out = record;
  for (std::size_t r = 0; r < record.regions.size(); ++r) {
    const RegionRecord& reg = record.regions[r];
    const std::size_t n = static_cast<std::size_t>(reg.error.cols());
    if (n < 2 || !(reg.sample_period_s > 0.0))
      throw std::invalid_argument("Eq29Predictor: region needs >= 2 samples and a positive sample period");
    FftwPlanCache::Plan& p = plans_.get(n);
    const std::size_t nb = n / 2 + 1;
    Eigen::Matrix<cdouble, kNumAxes, Eigen::Dynamic> bins(kNumAxes, static_cast<Eigen::Index>(nb));
    for (int a = 0; a < kNumAxes; ++a) {
      for (std::size_t i = 0; i < n; ++i) p.real[i] = reg.error(a, static_cast<Eigen::Index>(i));
      fftw_execute(p.forward);
      for (std::size_t b = 0; b < nb; ++b) bins(a, static_cast<Eigen::Index>(b)) = cdouble(p.spec[b][0], p.spec[b][1]);
    }
    Mat6c P;
    Vec6c C;
    for (std::size_t b = 0; b < nb; ++b) {
      const double f_hz = static_cast<double>(b) / (static_cast<double>(n) * reg.sample_period_s);
      if (!interpolate_loop(plant_, controller_, f_hz, P, C)) continue;  // T = I outside the grid
      const Vec6c F_to = F_to_of(2.0 * M_PI * f_hz), F_from = F_from_of(2.0 * M_PI * f_hz);
      const Mat6c PC = P * C.asDiagonal();
      const Mat6c A = Mat6c::Identity() + PC * F_to.asDiagonal();  // I + P C F_to
      const Vec6c e = bins.col(static_cast<Eigen::Index>(b));
      if (std::isinf(max_gain)) {
        const Vec6c rhs = e + PC * F_from.asDiagonal() * e;  // (I + P C F_from) e
        bins.col(static_cast<Eigen::Index>(b)) = A.partialPivLu().solve(rhs);  // eq. 29
      } else {
        const Mat6c T = A.partialPivLu().solve(Mat6c::Identity() + PC * F_from.asDiagonal());
        if (T.cwiseAbs().rowwise().sum().maxCoeff() <= max_gain) bins.col(static_cast<Eigen::Index>(b)) = T * e;
      }
    }
    for (int a = 0; a < kNumAxes; ++a) {
      for (std::size_t b = 0; b < nb; ++b) {
        p.spec[b][0] = bins(a, static_cast<Eigen::Index>(b)).real();
        p.spec[b][1] = bins(a, static_cast<Eigen::Index>(b)).imag();
      }
      fftw_execute(p.backward);
      for (std::size_t i = 0; i < n; ++i)
        out.regions[r].error(a, static_cast<Eigen::Index>(i)) = p.real[i] / static_cast<double>(n);
    }
  }
  return out;
}

Vec6 pooled_rms(const ScanRecord& record) {
  Vec6 sum = Vec6::Zero();
  double count = 0.0;
  for (const auto& reg : record.regions) {
    sum += reg.error.array().square().rowwise().sum().matrix();
    count += static_cast<double>(reg.error.cols());
  }
  if (count == 0.0) throw std::invalid_argument("pooled_rms: no samples");
  return (sum / count).cwiseSqrt();
}

}  // namespace scantwin::designer
