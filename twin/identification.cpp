#include "twin/identification.h"

#include <fftw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "twin/closed_loop.h"
#include "twin/scenario.h"

namespace scantwin::twin {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Spectra of whole periods at the excited bins, accumulated per period (FFTW r2c, length n).
class LineAnalyzer {
 public:
  LineAnalyzer(int n, const std::vector<int>& bins) : n_(n), bins_(bins) {
    if (n < 4) throw std::invalid_argument("identification: period too short");
    for (int k : bins_)
      if (k < 1 || k >= n / 2) throw std::invalid_argument("identification: excited bin outside (0, n/2)");
    in_ = static_cast<double*>(fftw_malloc(sizeof(double) * static_cast<std::size_t>(n)));
    out_ = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * static_cast<std::size_t>(n / 2 + 1)));
    if (!in_ || !out_) throw std::runtime_error("identification: fftw_malloc failed");
    plan_ = fftw_plan_dft_r2c_1d(n, in_, out_, FFTW_ESTIMATE);
    if (!plan_) throw std::runtime_error("identification: fftw plan failed");
  }
  ~LineAnalyzer() {
    fftw_destroy_plan(plan_);
    fftw_free(in_);
    fftw_free(out_);
  }
  LineAnalyzer(const LineAnalyzer&) = delete;
  LineAnalyzer& operator=(const LineAnalyzer&) = delete;

  // Spectrum (6 x lines) of one period of a 6-channel signal (columns = samples).
  Eigen::MatrixXcd spectrum(const Eigen::Ref<const Eigen::MatrixXd>& x) {
    if (x.cols() != n_ || x.rows() != kNumAxes) throw std::logic_error("LineAnalyzer: bad period block");
    Eigen::MatrixXcd S(kNumAxes, static_cast<Eigen::Index>(bins_.size()));
    for (int c = 0; c < kNumAxes; ++c) {
      for (int i = 0; i < n_; ++i) in_[i] = x(c, i);
      fftw_execute(plan_);
      for (std::size_t b = 0; b < bins_.size(); ++b)
        S(c, static_cast<Eigen::Index>(b)) = cdouble(out_[bins_[b]][0], out_[bins_[b]][1]);
    }
    return S;
  }

 private:
  int n_;
  std::vector<int> bins_;
  double* in_ = nullptr;
  fftw_complex* out_ = nullptr;
  fftw_plan plan_ = nullptr;
};

// spectra[j][p]: experiment j, period p, (6 x lines) for u and y.
LineFrf estimate_from_spectra(const std::vector<std::vector<Eigen::MatrixXcd>>& Us,
                              const std::vector<std::vector<Eigen::MatrixXcd>>& Ys, double period_s,
                              const std::vector<int>& bins) {
  const std::size_t M = Us.at(0).size();
  if (Us.size() != kNumAxes || Ys.size() != kNumAxes || M < 2)
    throw std::invalid_argument("identification: need 6 experiments with >= 2 periods each");
  LineFrf r;
  const std::size_t L = bins.size();
  r.freq_hz.resize(L);
  r.P.resize(L);
  r.coherence.resize(L);
  r.cond_U.resize(L);
  for (std::size_t b = 0; b < L; ++b) {
    const Eigen::Index bi = static_cast<Eigen::Index>(b);
    r.freq_hz[b] = bins[b] / period_s;
    Mat6c Um = Mat6c::Zero(), Ym = Mat6c::Zero();
    std::vector<Mat6c> Pp(M);
    for (std::size_t p = 0; p < M; ++p) {
      Mat6c Up, Yp;
      for (int j = 0; j < kNumAxes; ++j) {
        Up.col(j) = Us[static_cast<std::size_t>(j)][p].col(bi);
        Yp.col(j) = Ys[static_cast<std::size_t>(j)][p].col(bi);
      }
      Um += Up;
      Ym += Yp;
      // P_p = Y_p U_p^-1  <=>  U_p^T P_p^T = Y_p^T
      Pp[p] = Up.transpose().fullPivLu().solve(Yp.transpose()).transpose();
    }
    Um /= static_cast<double>(M);
    Ym /= static_cast<double>(M);
    const Mat6c P = Um.transpose().fullPivLu().solve(Ym.transpose()).transpose();
    Mat6 var = Mat6::Zero();
    Mat6c meanPp = Mat6c::Zero();
    for (const auto& q : Pp) meanPp += q;
    meanPp /= static_cast<double>(M);
    for (const auto& q : Pp) var += (q - meanPp).cwiseAbs2();
    var /= static_cast<double>(M - 1) * static_cast<double>(M);  // variance of the mean
    Mat6 coh;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const double s = std::norm(P(i, j));
        coh(i, j) = s + var(i, j) > 0.0 ? s / (s + var(i, j)) : 0.0;
      }
    Eigen::JacobiSVD<Mat6c> svd(Um);
    const auto& sv = svd.singularValues();
    r.cond_U[b] = sv(5) > 0.0 ? sv(0) / sv(5) : INFINITY;
    r.P[b] = P;
    r.coherence[b] = coh;
  }
  return r;
}
}  // namespace

void IdentificationParams::validate() const {
  auto fail = [](const std::string& f, const char* w) {
    throw std::invalid_argument("identification." + f + ": " + w);
  };
  if (!(std::isfinite(f_lo_hz) && f_lo_hz > 0.0)) fail("f_lo_hz", "must be > 0 Hz");
  if (!(std::isfinite(f_hi_hz) && f_hi_hz > f_lo_hz)) fail("f_hi_hz", "must be > f_lo_hz");
  if (grid_points < 2 || grid_points > 100000) fail("grid_points", "must be in 2..100000");
  if (!(std::isfinite(period_s) && period_s * f_lo_hz >= 1.0 && period_s <= 600.0))
    fail("period_s", "must be <= 600 s and resolve f_lo_hz (period_s * f_lo_hz >= 1)");
  if (skip_periods < 0 || skip_periods > 100) fail("skip_periods", "must be in 0..100");
  if (measure_periods < 2 || measure_periods > 1000) fail("measure_periods", "must be in 2..1000");
  if (!(excitation_rms.allFinite() && (excitation_rms.array() > 0.0).all()))
    fail("excitation_rms", "must be finite and > 0 for every input");
  if (!(std::isfinite(boost_corner_hz) && boost_corner_hz >= 0.0 && boost_corner_hz <= f_hi_hz))
    fail("boost_corner_hz", "must be in [0, f_hi_hz]");
}

std::vector<int> multisine_bins(const std::vector<double>& f_hz, double period_s) {
  if (f_hz.empty() || !(period_s > 0.0)) throw std::invalid_argument("multisine_bins: empty grid or period <= 0");
  std::set<int> s;
  s.insert(std::max(1, static_cast<int>(std::floor(f_hz.front() * period_s + 1e-9))));
  s.insert(static_cast<int>(std::ceil(f_hz.back() * period_s - 1e-9)));
  for (double f : f_hz) s.insert(std::max(1, static_cast<int>(std::lround(f * period_s))));
  return {s.begin(), s.end()};
}

std::vector<double> multisine_period(const std::vector<int>& bins, int n, double rms, std::mt19937_64& rng,
                                     double period_s, double boost_corner_hz) {
  if (bins.empty() || n < 4) throw std::invalid_argument("multisine_period: no bins or n < 4");
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  const double amp = rms * std::sqrt(2.0 / static_cast<double>(bins.size()));  // equal line amplitudes
  std::vector<double> x(static_cast<std::size_t>(n), 0.0);
  for (int k : bins) {
    if (k < 1 || k >= n / 2) throw std::invalid_argument("multisine_period: bin outside (0, n/2)");
    const double ph = phase(rng);
    const double f = k / period_s;
    const double a = amp * (boost_corner_hz > f ? (boost_corner_hz / f) * (boost_corner_hz / f) : 1.0);
    // argument 2 pi (k i mod n) / n: exactly periodic, small arguments
    for (int i = 0; i < n; ++i)
      x[static_cast<std::size_t>(i)] +=
          a * std::cos(2.0 * kPi * static_cast<double>((static_cast<long>(k) * i) % n) / n + ph);
  }
  return x;
}

LineFrf estimate_frf_on_lines(const std::vector<Eigen::MatrixXd>& u, const std::vector<Eigen::MatrixXd>& y,
                              int n, double fs, const std::vector<int>& bins) {
  if (u.size() != kNumAxes || y.size() != kNumAxes)
    throw std::invalid_argument("estimate_frf_on_lines: need six experiments");
  LineAnalyzer an(n, bins);
  std::vector<std::vector<Eigen::MatrixXcd>> Us(6), Ys(6);
  for (std::size_t j = 0; j < 6; ++j) {
    if (u[j].rows() != 6 || y[j].rows() != 6 || u[j].cols() != y[j].cols() || u[j].cols() % n != 0)
      throw std::invalid_argument("estimate_frf_on_lines: records must be 6 x (M n)");
    const Eigen::Index M = u[j].cols() / n;
    for (Eigen::Index p = 0; p < M; ++p) {
      Us[j].push_back(an.spectrum(u[j].middleCols(p * n, n)));
      Ys[j].push_back(an.spectrum(y[j].middleCols(p * n, n)));
    }
  }
  return estimate_from_spectra(Us, Ys, n / fs, bins);
}

PlantFrf interpolate_frf(const LineFrf& lines, const std::vector<double>& f_hz) {
  const auto& fl = lines.freq_hz;
  if (fl.size() < 2) throw std::invalid_argument("interpolate_frf: need >= 2 lines");
  PlantFrf out;
  out.freq_hz = f_hz;
  out.P.resize(f_hz.size());
  out.coherence.resize(f_hz.size());
  for (std::size_t g = 0; g < f_hz.size(); ++g) {
    const double f = f_hz[g];
    if (f < fl.front() * (1 - 1e-12) || f > fl.back() * (1 + 1e-12))
      throw std::invalid_argument("interpolate_frf: " + std::to_string(f) + " Hz outside the excited lines");
    std::size_t b = static_cast<std::size_t>(std::upper_bound(fl.begin(), fl.end(), f) - fl.begin());
    b = std::clamp<std::size_t>(b, 1, fl.size() - 1);
    const std::size_t a = b - 1;
    const double t = std::clamp((std::log(f) - std::log(fl[a])) / (std::log(fl[b]) - std::log(fl[a])), 0.0, 1.0);
    Mat6c P;
    Mat6 C;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const cdouble pa = lines.P[a](i, j), pb = lines.P[b](i, j);
        const double la = std::log(std::max(std::abs(pa), 1e-300)), lb = std::log(std::max(std::abs(pb), 1e-300));
        const double dphi = std::arg(pb / pa);  // wrapped phase step between neighbouring lines
        const double mag = std::exp(la + t * (lb - la));
        const double phi = std::arg(pa) + t * (std::isfinite(dphi) ? dphi : 0.0);
        P(i, j) = std::polar(mag, phi);
        C(i, j) = (1 - t) * lines.coherence[a](i, j) + t * lines.coherence[b](i, j);
      }
    out.P[g] = P;
    out.coherence[g] = C;
  }
  return out;
}

IdentificationResult identify_plant(const Scenario& s) {
  s.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const auto& ip = s.identification;
  const double fs = s.control_rate_hz;
  const int n = static_cast<int>(std::lround(ip.period_s * fs));
  const std::vector<double> grid = log_frequency_grid_hz(ip.f_lo_hz, ip.f_hi_hz, ip.grid_points);
  const std::vector<int> bins = multisine_bins(grid, ip.period_s);
  if (bins.back() >= n / 2) throw std::invalid_argument("identification: f_hi_hz above Nyquist");
  std::mt19937_64 rng = make_stream(s.seed, RandomSource::identification);

  ClosedLoop loop(s);  // no peak filter
  DisturbanceInterpolator dist(s.disturbances, fs, s.seed);
  // Stage at rest at the start of region 1.
  const double x_rest = 0.0, y_rest = s.scan.y_start_m;
  auto at_rest = [&](double, double& x, double& y) {
    x = x_rest;
    y = y_rest;
  };
  LineAnalyzer an(n, bins);
  std::vector<std::vector<Eigen::MatrixXcd>> Us(6), Ys(6);
  Eigen::MatrixXd ub(6, n), yb(6, n);
  ClosedLoop::Sample out;
  const Vec6 zero = Vec6::Zero();
  long k = 0;
  for (int j = 0; j < kNumAxes; ++j) {
    const std::vector<double> exc = multisine_period(bins, n, ip.excitation_rms[j], rng, ip.period_s, ip.boost_corner_hz);
    Vec6 fe = Vec6::Zero();
    for (int p = 0; p < ip.skip_periods + ip.measure_periods; ++p) {
      const bool keep = p >= ip.skip_periods;
      for (int i = 0; i < n; ++i, ++k) {
        fe[j] = exc[static_cast<std::size_t>(i)];
        loop.step(zero, fe, dist.at(k, at_rest), out);
        if (keep) {
          ub.col(i) = out.u;
          yb.col(i) = out.y_meas;
        }
      }
      if (keep) {
        Us[static_cast<std::size_t>(j)].push_back(an.spectrum(ub));
        Ys[static_cast<std::size_t>(j)].push_back(an.spectrum(yb));
      }
    }
  }
  IdentificationResult r;
  r.lines = estimate_from_spectra(Us, Ys, ip.period_s, bins);
  r.measured = interpolate_frf(r.lines, grid);
  r.simulated_s = static_cast<double>(k) / fs;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

PlantFrf analytic_discrete_frf(const Scenario& s, const std::vector<double>& f_hz) {
  const DiscreteStateSpace d = StagePlant(s.plant).discrete(s.control_period_s());
  PlantFrf out;
  out.freq_hz = f_hz;
  out.P.reserve(f_hz.size());
  for (double f : f_hz) out.P.push_back(frequency_response(d, 2.0 * kPi * f));
  return out;
}

}  // namespace scantwin::twin
