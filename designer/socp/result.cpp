#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include "designer/socp/result.h"
#include "designer/socp/settings.h"

namespace scantwin::socp {

const char* to_string(Status status) {
  switch (status) {
    case Status::Solved: return "solved";
    case Status::PrimalInfeasible: return "primal_infeasible";
    case Status::DualInfeasible: return "dual_infeasible";
    case Status::MaxIterations: return "max_iterations";
    case Status::NumericalError: return "numerical_error";
    case Status::Inaccurate: return "inaccurate";
  }
  return "unknown";
}

void Settings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("socp::Settings: ") + name + " must be a positive finite number");
  };
  positive(feastol, "feastol");
  positive(abstol, "abstol");
  positive(reltol, "reltol");
  positive(feastol_inacc, "feastol_inacc");
  positive(abstol_inacc, "abstol_inacc");
  positive(reltol_inacc, "reltol_inacc");
  if (feastol_inacc < feastol || abstol_inacc < abstol || reltol_inacc < reltol)
    throw std::invalid_argument("socp::Settings: reduced-accuracy tolerances (*_inacc) must not be tighter than the full ones");
  if (max_iterations < 0) throw std::invalid_argument("socp::Settings: max_iterations must be >= 0");
  if (refinement_steps < 0) throw std::invalid_argument("socp::Settings: refinement_steps must be >= 0");
  if (!(static_regularization >= 0.0) || static_regularization > 1e-2)
    throw std::invalid_argument("socp::Settings: static_regularization must be in [0, 1e-2]");
  if (!(kkt_static_regularization >= 0.0) || kkt_static_regularization > 1e-2)
    throw std::invalid_argument("socp::Settings: kkt_static_regularization must be in [0, 1e-2]");
  if (kkt_path != KktPath::Auto && kkt_path != KktPath::NormalEquations && kkt_path != KktPath::FullKkt)
    throw std::invalid_argument("socp::Settings: kkt_path must be Auto, NormalEquations or FullKkt");
}

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

std::string Result::brief_report() const {
  std::ostringstream o;
  o << "status " << to_string(status) << ", objective " << fmt("%.10g", primal_objective) << ", iterations "
    << iterations << ", time " << fmt("%.3g", solve_time_s) << " s";
  return o.str();
}

std::string Result::full_report() const {
  std::ostringstream o;
  o << "status           " << to_string(status) << "\n"
    << "primal objective " << fmt("%.12g", primal_objective) << "\n"
    << "dual objective   " << fmt("%.12g", dual_objective) << "\n"
    << "iterations       " << iterations << "\n"
    << "primal residual  " << fmt("%.3e", primal_residual) << "\n"
    << "dual residual    " << fmt("%.3e", dual_residual) << "\n"
    << "gap s'z          " << fmt("%.3e", gap) << "\n"
    << "relative gap     " << fmt("%.3e", relative_gap) << "\n"
    << (status == Status::PrimalInfeasible || status == Status::DualInfeasible
            ? "certificate res. " + fmt("%.3e", certificate_residual) + "\n"
            : std::string())
    << "solve time       " << fmt("%.4g", solve_time_s) << " s\n"
    << "variables        " << x.size() << ", equalities " << y.size() << ", cone rows " << z.size() << "\n";
  return o.str();
}

}  // namespace scantwin::socp
