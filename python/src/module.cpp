// scantwin._scantwin: the C++ side of the Python module scantwin (python/scantwin/*.py wraps it).
//
// Arrays cross as numpy arrays in C order; shapes and finiteness are checked in python/scantwin
// (messages naming the array) and again here where a C++ type is filled (an internal mistake in the
// wrapper must not reach the core). Errors: a caller's mistake -> ValueError with one line (the
// message the CLI prints, with the array's name where the CLI names file and line); a numerical
// outcome (infeasible, solver status) is a result.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "designer/core/design.h"
#include "designer/core/version.h"
#include "designer/io/cbf.h"
#include "designer/io/design_yaml.h"
#include "designer/io/result_json.h"
#include "designer/socp/solver.h"
#include "stage_sim/scenario/scenario_yaml.h"
#include "twin/closed_loop.h"
#include "twin/controller.h"
#include "twin/identification.h"
#include "twin/io/data_files.h"
#include "twin/io/mat/design_mat.h"
#include "twin/io/mat/run_mat.h"

namespace py = pybind11;
namespace sd = scantwin::designer;
namespace io = scantwin::io;
namespace socp = scantwin::socp;
using scantwin::cdouble;
using scantwin::kNumAxes;

namespace {

using CArray = py::array_t<cdouble, py::array::c_style | py::array::forcecast>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IArray = py::array_t<long long, py::array::c_style | py::array::forcecast>;

void require(bool ok, const std::string& message) {
  if (!ok) throw py::value_error(message);
}

std::vector<double> vec(const DArray& a, const std::string& name) {
  require(a.ndim() == 1, name + ": expected a 1-D array");
  return std::vector<double>(a.data(), a.data() + a.shape(0));
}

scantwin::PlantFrf plant_from(const DArray& f, const CArray& P) {
  scantwin::PlantFrf p;
  p.freq_hz = vec(f, "freq_hz");
  require(P.ndim() == 3 && P.shape(0) == static_cast<py::ssize_t>(p.freq_hz.size()) && P.shape(1) == kNumAxes &&
              P.shape(2) == kNumAxes,
          "P: expected shape (N, 6, 6)");
  auto r = P.unchecked<3>();
  for (py::ssize_t k = 0; k < P.shape(0); ++k) {
    scantwin::Mat6c m;
    for (int o = 0; o < kNumAxes; ++o)
      for (int i = 0; i < kNumAxes; ++i) m(o, i) = r(k, o, i);
    p.P.push_back(m);
  }
  return p;
}

// (N, 6) rows -> one 6-vector per frequency point (controller C, disturbance |d|).
template <class Vec, class Arr>
std::vector<Vec> rows6_from(const Arr& A, std::size_t n, const std::string& name) {
  require(A.ndim() == 2 && A.shape(0) == static_cast<py::ssize_t>(n) && A.shape(1) == kNumAxes,
          name + ": expected shape (N, 6)");
  auto r = A.template unchecked<2>();
  std::vector<Vec> out;
  for (py::ssize_t k = 0; k < A.shape(0); ++k) {
    Vec v;
    for (int a = 0; a < kNumAxes; ++a) v(a) = r(k, a);
    out.push_back(v);
  }
  return out;
}

scantwin::ControllerFrf controller_from(const DArray& f, const CArray& C) {
  scantwin::ControllerFrf c;
  c.freq_hz = vec(f, "freq_hz");
  c.C = rows6_from<scantwin::Vec6c>(C, c.freq_hz.size(), "C");
  return c;
}

scantwin::DisturbanceSpectrum disturbance_from(const DArray& f, const DArray& D) {
  scantwin::DisturbanceSpectrum d;
  d.freq_hz = vec(f, "freq_hz");
  d.amplitude = rows6_from<scantwin::Vec6>(D, d.freq_hz.size(), "disturbance");
  return d;
}

// regions: list of (region id, sample period s, t_s (n), e (n, 6))
using Regions = std::vector<std::tuple<int, double, DArray, DArray>>;
scantwin::ScanRecord record_from(const Regions& regions) {
  scantwin::ScanRecord rec;
  for (const auto& [id, period_s, t, e] : regions) {
    scantwin::RegionRecord r;
    r.region = id;
    r.sample_period_s = period_s;
    r.t_s = vec(t, "t_s");
    require(e.ndim() == 2 && e.shape(1) == kNumAxes && e.shape(0) == static_cast<py::ssize_t>(r.t_s.size()),
            "errors: expected shape (n, 6)");
    r.error.resize(kNumAxes, e.shape(0));
    auto v = e.unchecked<2>();
    for (py::ssize_t i = 0; i < e.shape(0); ++i)
      for (int a = 0; a < kNumAxes; ++a) r.error(a, i) = v(i, a);
    rec.regions.push_back(std::move(r));
  }
  return rec;
}

py::tuple plant_to(const scantwin::PlantFrf& p) {
  const auto n = static_cast<py::ssize_t>(p.size());
  CArray P({n, py::ssize_t(kNumAxes), py::ssize_t(kNumAxes)});
  auto w = P.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < n; ++k)
    for (int o = 0; o < kNumAxes; ++o)
      for (int i = 0; i < kNumAxes; ++i) w(k, o, i) = p.P[k](o, i);
  return py::make_tuple(DArray(n, p.freq_hz.data()), P);
}

// one 6-vector per frequency point -> (freq_hz, (N, 6) array)
template <class Scalar, class Vec>
py::tuple rows6_to(const std::vector<double>& freq_hz, const std::vector<Vec>& rows) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<Scalar> A({n, py::ssize_t(kNumAxes)});
  auto w = A.template mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k)
    for (int a = 0; a < kNumAxes; ++a) w(k, a) = rows[k](a);
  return py::make_tuple(DArray(n, freq_hz.data()), A);
}

py::tuple controller_to(const scantwin::ControllerFrf& c) { return rows6_to<cdouble>(c.freq_hz, c.C); }

py::tuple disturbance_to(const scantwin::DisturbanceSpectrum& d) { return rows6_to<double>(d.freq_hz, d.amplitude); }

// list of (region id, sample period s, t_s (n), e (n, 6))
py::list record_to(const scantwin::ScanRecord& rec) {
  py::list out;
  for (const auto& r : rec.regions) {
    const auto n = static_cast<py::ssize_t>(r.samples());
    DArray e({n, py::ssize_t(kNumAxes)});
    auto w = e.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i)
      for (int a = 0; a < kNumAxes; ++a) w(i, a) = r.error(a, i);
    out.append(py::make_tuple(r.region, r.sample_period_s, DArray(n, r.t_s.data()), e));
  }
  return out;
}

py::dict metadata_to(const io::Metadata& m) {
  py::dict d;
  for (const auto& [k, v] : m) d[py::str(k)] = v;
  return d;
}

io::Metadata metadata_from(const std::vector<std::pair<std::string, std::string>>& m) { return m; }

// Runs f; a reader's DataError / a loader's invalid_argument becomes ValueError with its one line.
template <class F>
auto as_value_error(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const io::DataError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

py::dict design(const DArray& f, const CArray& P, const CArray& C, const Regions& errors,
                const std::string& axis, std::optional<DArray> disturbance, std::optional<double> omega_rad_s,
                const std::string& options_path, const std::string& options_label, const std::string& mat_path,
                const std::string& export_cbf) {
  sd::DesignInput in;
  const auto ax = scantwin::axis_index(axis);
  require(ax.has_value(), "axis: unknown axis '" + axis + "' (expected one of x y tz z tx ty)");
  in.axis = *ax;
  in.plant = plant_from(f, P);
  in.controller = controller_from(f, C);
  in.errors = record_from(errors);
  if (disturbance) in.disturbance = disturbance_from(f, *disturbance);
  in.omega_rad_s = omega_rad_s;
  sd::Options options;
  if (!options_path.empty()) {
    try {
      options = sd::load_design_yaml(options_path);
    } catch (const io::DataError& e) {
      // The options came from a dict (written to a temporary file by the wrapper): name the dict.
      throw py::value_error(options_label.empty() ? std::string(e.what()) : options_label + ": " + e.problem());
    }
  }
  sd::DesignHooks hooks;
  if (!export_cbf.empty())  // as `designer design --export-cbf DIR` (the directory exists: the wrapper made it)
    hooks.on_subproblem = [export_cbf](const sd::Subproblem& sp, int step, int it) {
      char name[64];
      std::snprintf(name, sizeof name, "step%03d_ccp%03d.cbf", step, it);
      socp::write_cbf(sp.problem, export_cbf + "/" + name);
    };
  sd::DesignResult result;
  std::string bad_input;
  {
    py::gil_scoped_release unlock;  // a design takes ~0.1-10 s: other Python threads run meanwhile
    try {
      result = sd::design_peak_filter(in, options, hooks);
    } catch (const std::invalid_argument& e) {  // inconsistent input data (the CLI: exit 2)
      bad_input = e.what();
    }
  }
  if (!bad_input.empty()) throw py::value_error(bad_input);
  const nlohmann::json j = sd::result_to_json(result);
  if (!mat_path.empty()) {
    io::mat::DesignMatInput m{&in.plant, &in.controller, &in.errors, in.disturbance ? &*in.disturbance : nullptr,
                              axis, omega_rad_s, nlohmann::json{{"from", "python scantwin.design"}}};
    try {
      io::mat::write_design_mat(mat_path, m, j);
    } catch (const std::runtime_error& e) {  // an unwritable path is the caller's mistake (the CLI: exit 2)
      throw py::value_error(std::string("mat: ") + e.what());
    }
  }
  py::dict d;
  d["json"] = j.dump(2) + "\n";
  d["brief"] = result.brief_report();
  d["full"] = result.full_report();
  d["feasible"] = result.feasible();
  d["status"] = sd::to_string(result.status);
  d["reason"] = result.reason;
  d["warnings"] = result.warnings;
  return d;
}

socp::Settings settings_from(const py::dict& s) {
  socp::Settings st;
  for (const auto& [k, v] : s) {
    const std::string key = py::str(k);
    if (key == "feastol") st.feastol = v.cast<double>();
    else if (key == "abstol") st.abstol = v.cast<double>();
    else if (key == "reltol") st.reltol = v.cast<double>();
    else if (key == "feastol_inacc") st.feastol_inacc = v.cast<double>();
    else if (key == "abstol_inacc") st.abstol_inacc = v.cast<double>();
    else if (key == "reltol_inacc") st.reltol_inacc = v.cast<double>();
    else if (key == "max_iterations") st.max_iterations = v.cast<int>();
    else if (key == "refinement_steps") st.refinement_steps = v.cast<int>();
    else if (key == "equilibrate") st.equilibrate = v.cast<bool>();
    else if (key == "static_regularization") st.static_regularization = v.cast<double>();
    else if (key == "verbose") st.verbose = v.cast<bool>();
    else throw py::value_error("socp.solve: unknown setting '" + key + "'");
  }
  return st;
}

Eigen::SparseMatrix<double> csc_from(py::ssize_t rows, py::ssize_t cols, const IArray& indptr, const IArray& indices,
                                     const DArray& data, const std::string& name) {
  require(indptr.ndim() == 1 && indptr.shape(0) == cols + 1, name + ": CSC indptr must have cols + 1 entries");
  require(indices.ndim() == 1 && data.ndim() == 1 && indices.shape(0) == data.shape(0), name + ": CSC indices and data differ in length");
  std::vector<Eigen::Triplet<double>> t;
  auto p = indptr.unchecked<1>();
  auto ix = indices.unchecked<1>();
  auto v = data.unchecked<1>();
  require(p(0) == 0 && p(cols) == indices.shape(0), name + ": CSC indptr does not span the data");
  for (py::ssize_t c = 0; c < cols; ++c) {
    require(p(c) <= p(c + 1), name + ": CSC indptr is not nondecreasing");
    for (auto k = p(c); k < p(c + 1); ++k) {
      require(ix(k) >= 0 && ix(k) < rows, name + ": row index out of range");
      t.emplace_back(static_cast<int>(ix(k)), static_cast<int>(c), v(k));
    }
  }
  Eigen::SparseMatrix<double> m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());  // duplicates are summed, as scipy.sparse does
  return m;
}

DArray to_array(const Eigen::VectorXd& v) { return DArray(v.size(), v.data()); }

py::dict solve(const DArray& c, py::tuple G, const DArray& h, int l, const std::vector<int>& q, py::tuple A,
               const DArray& b, const py::dict& settings) {
  socp::Problem p;
  p.c = Eigen::Map<const Eigen::VectorXd>(c.data(), c.shape(0));
  const auto n = c.shape(0);
  p.G = csc_from(h.shape(0), n, G[0].cast<IArray>(), G[1].cast<IArray>(), G[2].cast<DArray>(), "G");
  p.h = Eigen::Map<const Eigen::VectorXd>(h.data(), h.shape(0));
  p.A = csc_from(b.shape(0), n, A[0].cast<IArray>(), A[1].cast<IArray>(), A[2].cast<DArray>(), "A");
  p.b = Eigen::Map<const Eigen::VectorXd>(b.data(), b.shape(0));
  p.num_nonneg = l;
  p.soc_dims = q;
  const socp::Settings st = settings_from(settings);
  socp::Result r;
  try {
    p.validate();
    st.validate();
    py::gil_scoped_release unlock;
    r = socp::solve(p, st);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("socp.solve: ") + e.what());
  }
  py::dict d;
  d["x"] = to_array(r.x);
  d["y"] = to_array(r.y);
  d["z"] = to_array(r.z);
  d["s"] = to_array(r.s);
  d["status"] = socp::to_string(r.status);
  d["primal_objective"] = r.primal_objective;
  d["dual_objective"] = r.dual_objective;
  d["iterations"] = r.iterations;
  d["primal_residual"] = r.primal_residual;
  d["dual_residual"] = r.dual_residual;
  d["gap"] = r.gap;
  d["relative_gap"] = r.relative_gap;
  d["solve_time_s"] = r.solve_time_s;
  d["linear_solves"] = r.linear_solves;
  d["refinement_steps"] = r.refinement_steps;
  return d;
}

py::tuple csc_to(const Eigen::SparseMatrix<double>& m0) {
  Eigen::SparseMatrix<double> m = m0;
  m.makeCompressed();
  const auto nnz = static_cast<py::ssize_t>(m.nonZeros());
  IArray indptr(m.cols() + 1), indices(nnz);
  for (py::ssize_t i = 0; i <= m.cols(); ++i) indptr.mutable_at(i) = m.outerIndexPtr()[i];
  for (py::ssize_t i = 0; i < nnz; ++i) indices.mutable_at(i) = m.innerIndexPtr()[i];
  return py::make_tuple(m.rows(), m.cols(), indptr, indices, DArray(nnz, m.valuePtr()));
}

py::dict read_cbf(const std::string& path) {
  const socp::CbfProblem cp = as_value_error([&] {
    io::require_text_file(path);
    try {
      return socp::read_cbf_full(path);
    } catch (const std::runtime_error& e) {  // "FILE:LINE: problem"
      throw py::value_error(e.what());
    }
  });
  py::dict d;
  d["c"] = to_array(cp.problem.c);
  d["G"] = csc_to(cp.problem.G);
  d["h"] = to_array(cp.problem.h);
  d["A"] = csc_to(cp.problem.A);
  d["b"] = to_array(cp.problem.b);
  d["l"] = cp.problem.num_nonneg;
  d["q"] = cp.problem.soc_dims;
  d["maximize"] = cp.maximize;
  d["objective_constant"] = cp.objective_constant;
  return d;
}

py::dict simulate(const std::string& scenario_path) {
  namespace tw = scantwin::twin;
  const tw::Scenario s = as_value_error([&] {
    tw::Scenario sc = scantwin::stage_sim::load_scenario_file(scenario_path);
    sc.validate();
    return sc;
  });
  tw::IdentificationResult id;
  tw::ScanResult scan;
  scantwin::PlantFrf model;
  scantwin::ControllerFrf cfrf;
  {
    py::gil_scoped_release unlock;
    id = tw::identify_plant(s);
    model = tw::analytic_discrete_frf(s, id.measured.freq_hz);
    tw::DiagonalController ctrl(s.controller);
    cfrf.freq_hz = id.measured.freq_hz;
    for (double f : cfrf.freq_hz) cfrf.C.push_back(ctrl.discrete_frf(f));
    tw::ScanSimOptions so;
    so.record_control = false;
    scan = tw::simulate_scan(s, so);
  }
  py::dict d;
  d["name"] = s.name;
  d["plant"] = plant_to(id.measured);
  d["plant_model"] = plant_to(model);
  d["controller"] = controller_to(cfrf);
  d["errors"] = record_to(scan.errors);
  d["rms_count"] = to_array(scan.rms_count);
  d["record_rate_hz"] = s.record_rate_hz;
  d["seed"] = s.seed;
  return d;
}

}  // namespace

PYBIND11_MODULE(_scantwin, m) {
  m.doc() = "ScanTwin's C++ core (use the package scantwin, not this module)";
  m.def("version", [] { return std::string(sd::version()); });
  m.def("design", &design);
  m.def("solve", &solve);
  m.def("read_cbf", &read_cbf);
  m.def("simulate", &simulate);
  m.def("read_plant_csv", [](const std::string& p) {
    io::Metadata md;
    auto r = plant_to(as_value_error([&] { return io::read_plant_csv(p, &md); }));
    return py::make_tuple(r[0], r[1], metadata_to(md));
  });
  m.def("read_controller_csv", [](const std::string& p) {
    io::Metadata md;
    auto r = controller_to(as_value_error([&] { return io::read_controller_csv(p, {}, &md); }));
    return py::make_tuple(r[0], r[1], metadata_to(md));
  });
  m.def("read_disturbance_csv", [](const std::string& p) {
    io::Metadata md;
    auto r = disturbance_to(as_value_error([&] { return io::read_disturbance_csv(p, {}, &md); }));
    return py::make_tuple(r[0], r[1], metadata_to(md));
  });
  m.def("read_errors_csv", [](const std::string& p) {
    io::Metadata md;
    auto r = record_to(as_value_error([&] { return io::read_errors_csv(p, &md); }));
    return py::make_tuple(r, metadata_to(md));
  });
  m.def("write_plant_csv", [](const std::string& p, const DArray& f, const CArray& P,
                              const std::vector<std::pair<std::string, std::string>>& meta) {
    auto plant = plant_from(f, P);
    as_value_error([&] { io::write_plant_csv(p, plant, metadata_from(meta)); return 0; });
  });
  m.def("write_controller_csv", [](const std::string& p, const DArray& f, const CArray& C,
                                   const std::vector<std::pair<std::string, std::string>>& meta) {
    auto c = controller_from(f, C);
    as_value_error([&] { io::write_controller_csv(p, c, metadata_from(meta)); return 0; });
  });
  m.def("write_disturbance_csv", [](const std::string& p, const DArray& f, const DArray& D,
                                    const std::vector<std::pair<std::string, std::string>>& meta) {
    auto d = disturbance_from(f, D);
    as_value_error([&] { io::write_disturbance_csv(p, d, metadata_from(meta)); return 0; });
  });
  m.def("write_errors_csv", [](const std::string& p, const Regions& regions,
                               const std::vector<std::pair<std::string, std::string>>& meta) {
    auto rec = record_from(regions);
    as_value_error([&] { io::write_errors_csv(p, rec, metadata_from(meta)); return 0; });
  });
  m.def("write_run_mat", [](const std::string& report_dir, const std::string& out, const std::string& title) {
    const auto r = io::mat::write_run_mat(report_dir, out, title);
    if (!r.written) throw py::value_error(r.message);
    return r.message;
  });
}
