// CBF v3 reader/writer (Conic Benchmark Format, Friberg 2016) for socp::Problem, and solve-cbf.
#include "designer/io/cbf.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "designer/socp/solver.h"

namespace scantwin::socp {

namespace {

enum class ConeKind { Free, Plus, Minus, Zero, Quad };

struct ConeEntry {
  ConeKind kind;
  int dim;
};

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ":0: cannot open file");
  }
  // Next non-empty, non-comment line (trimmed); false at end of file.
  bool next(std::string& line) {
    while (std::getline(in_, line)) {
      ++lineno_;
      if (line.find('\0') != std::string::npos) fail("NUL byte in the line (not a text file?)");
      const auto hash = line.find('#');
      if (hash == 0) continue;
      const auto b = line.find_first_not_of(" \t\r");
      if (b == std::string::npos) continue;
      const auto e = line.find_last_not_of(" \t\r");
      line = line.substr(b, e - b + 1);
      return true;
    }
    return false;
  }
  std::string must_next(const char* what) {
    std::string line;
    if (!next(line)) fail(std::string("unexpected end of file, expected ") + what);
    return line;
  }
  [[noreturn]] void fail(const std::string& msg) const {
    throw std::runtime_error(path_ + ":" + std::to_string(lineno_) + ": " + msg);
  }
  std::vector<std::string> tokens(const std::string& line, size_t expected, const char* what) const {
    std::istringstream is(line);
    std::vector<std::string> t;
    std::string w;
    while (is >> w) t.push_back(w);
    if (t.size() != expected)
      fail(std::string("expected ") + std::to_string(expected) + " fields (" + what + "), got " +
           std::to_string(t.size()));
    return t;
  }
  long to_int(const std::string& s, const char* what, long lo, long hi) const {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0' || errno != 0) fail(std::string("invalid integer for ") + what + ": '" + s + "'");
    if (v < lo || v > hi)
      fail(std::string(what) + " " + s + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  double to_double(const std::string& s, const char* what) const {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') fail(std::string("invalid number for ") + what + ": '" + s + "'");
    if (!std::isfinite(v)) fail(std::string("non-finite number for ") + what + ": '" + s + "'");
    return v;
  }

 private:
  std::string path_;
  std::ifstream in_;
  int lineno_ = 0;
};

ConeKind parse_cone(const Reader& rd, const std::string& s, bool variable) {
  if (s == "F") {
    if (!variable) rd.fail("cone F (free) is only allowed for variables");
    return ConeKind::Free;
  }
  if (s == "L+") return ConeKind::Plus;
  if (s == "L-") return ConeKind::Minus;
  if (s == "L=") return ConeKind::Zero;
  if (s == "Q") return ConeKind::Quad;
  rd.fail("unsupported cone '" + s + "' (supported: F, L+, L-, L=, Q)");
}

std::vector<ConeEntry> parse_cone_list(Reader& rd, const std::string& header, bool variable, long& total) {
  const auto t = rd.tokens(header, 2, variable ? "VAR: count, number of cones" : "CON: count, number of cones");
  total = rd.to_int(t[0], "dimension", 0, 100000000);
  const long k = rd.to_int(t[1], "number of cones", 0, total);
  std::vector<ConeEntry> cones;
  long sum = 0;
  for (long i = 0; i < k; ++i) {
    const auto c = rd.tokens(rd.must_next("cone"), 2, "cone name, dimension");
    const ConeKind kind = parse_cone(rd, c[0], variable);
    const long d = rd.to_int(c[1], "cone dimension", 1, total);
    if (kind == ConeKind::Quad && d < 1) rd.fail("Q cone needs dimension >= 1");
    sum += d;
    if (sum > total) rd.fail("cone dimensions exceed the declared total " + std::to_string(total));
    cones.push_back({kind, static_cast<int>(d)});
  }
  if (sum != total)
    rd.fail("cone dimensions sum to " + std::to_string(sum) + ", declared " + std::to_string(total));
  return cones;
}

// The sections of a CBF file as read, before the rows are mapped to Problem's form.
struct CbfSections {
  bool maximize = false;
  long n = 0, mrows = 0;  // variables, constraint rows
  std::vector<ConeEntry> var_cones, con_cones;
  std::vector<Eigen::Triplet<double>> acoord;
  std::map<long, double> bcoord;
  std::map<long, double> obja;
  double objb = 0.0;
};

// The entries of an OBJACOORD, ACOORD or BCOORD section (`section`), after its header line.
void read_coord_section(Reader& rd, const std::string& section, CbfSections& s) {
  const long cnt = rd.to_int(rd.tokens(rd.must_next("count"), 1, "number of entries")[0], "entry count", 0,
                             std::numeric_limits<int>::max());
  for (long k = 0; k < cnt; ++k) {
    const std::string e = rd.must_next("entry");
    if (section == "OBJACOORD") {
      const auto t = rd.tokens(e, 2, "variable index, value");
      s.obja[rd.to_int(t[0], "variable index", 0, s.n - 1)] += rd.to_double(t[1], "value");
    } else if (section == "ACOORD") {
      const auto t = rd.tokens(e, 3, "row index, variable index, value");
      const long i = rd.to_int(t[0], "row index", 0, s.mrows - 1);
      const long j = rd.to_int(t[1], "variable index", 0, s.n - 1);
      s.acoord.emplace_back(static_cast<int>(i), static_cast<int>(j), rd.to_double(t[2], "value"));
    } else {
      const auto t = rd.tokens(e, 2, "row index, value");
      s.bcoord[rd.to_int(t[0], "row index", 0, s.mrows - 1)] += rd.to_double(t[1], "value");
    }
  }
}

CbfSections read_sections(Reader& rd) {
  CbfSections s;
  std::string line;
  bool have_ver = false, have_var = false, have_con = false;
  // Each section at most once (VAR and CON below, the others here): a repeated ACOORD, BCOORD or
  // OBJACOORD would otherwise be summed into the first and a second OBJSENSE override it.
  std::set<std::string> seen;
  while (rd.next(line)) {
    if ((line == "VER" || line == "OBJSENSE" || line == "OBJACOORD" || line == "OBJBCOORD" || line == "ACOORD" ||
         line == "BCOORD") &&
        !seen.insert(line).second)
      rd.fail("duplicate " + line + " section");
    if (line == "VER") {
      rd.to_int(rd.tokens(rd.must_next("version"), 1, "version")[0], "version", 1, 3);
      have_ver = true;
    } else if (line == "OBJSENSE") {
      const std::string sense = rd.tokens(rd.must_next("MIN or MAX"), 1, "objective sense")[0];
      if (sense != "MIN" && sense != "MAX") rd.fail("OBJSENSE must be MIN or MAX, got '" + sense + "'");
      s.maximize = sense == "MAX";
    } else if (line == "VAR") {
      if (have_var) rd.fail("duplicate VAR section");
      s.var_cones = parse_cone_list(rd, rd.must_next("VAR header"), true, s.n);
      if (s.n < 1) rd.fail("VAR: at least one variable required");
      have_var = true;
    } else if (line == "CON") {
      if (have_con) rd.fail("duplicate CON section");
      s.con_cones = parse_cone_list(rd, rd.must_next("CON header"), false, s.mrows);
      have_con = true;
    } else if (line == "OBJACOORD" || line == "OBJBCOORD" || line == "ACOORD" || line == "BCOORD") {
      if (!have_var) rd.fail(line + " before VAR");
      if ((line == "ACOORD" || line == "BCOORD") && !have_con) rd.fail(line + " before CON");
      if (line == "OBJBCOORD")
        s.objb = rd.to_double(rd.tokens(rd.must_next("constant"), 1, "objective constant")[0], "objective constant");
      else
        read_coord_section(rd, line, s);
    } else if (line == "INT") {
      rd.fail("integer variables (INT) are not supported by a continuous SOCP solver");
    } else if (line == "PSDVAR" || line == "PSDCON" || line == "FCOORD" || line == "HCOORD" || line == "DCOORD" ||
               line == "POWCONES" || line == "POW*CONES") {
      rd.fail("section " + line + " (semidefinite/power cones) is not supported");
    } else {
      rd.fail("unknown keyword '" + line + "'");
    }
  }
  if (!have_ver) rd.fail("missing VER section");
  if (!have_var) rd.fail("missing VAR section");
  return s;
}

// Maps the CBF rows and variable cones to Problem's equality, orthant and SOC rows.
CbfProblem to_problem(const CbfSections& s, const std::string& path) {
  const long n = s.n, mrows = s.mrows;
  const auto& var_cones = s.var_cones;
  const auto& con_cones = s.con_cones;
  const auto& acoord = s.acoord;
  const auto& bcoord = s.bcoord;
  // Row mapping: every CBF row r (a'x + b in K) becomes an equality row, an orthant row or a SOC row.
  // Orthant rows come first in G, then Q blocks in file order (constraints first, then variable cones).
  struct RowMap {
    int kind;  // 0: A row, 1: G row
    int index;
    double sign;  // G row = sign * a', h = -sign * b ... see below
  };
  std::vector<RowMap> conmap(mrows);
  int p = 0, l = 0;
  for (const auto& c : con_cones)
    if (c.kind == ConeKind::Plus || c.kind == ConeKind::Minus) l += c.dim;
  for (const auto& c : var_cones)
    if (c.kind == ConeKind::Plus || c.kind == ConeKind::Minus) l += c.dim;
  int orth = 0, socrow = l;
  std::vector<int> soc_dims;
  std::vector<Eigen::Triplet<double>> Atr, Gtr;
  std::vector<std::pair<int, double>> bvals, hvals;
  {
    long r = 0;
    for (const auto& c : con_cones) {
      for (int k = 0; k < c.dim; ++k, ++r) {
        switch (c.kind) {
          case ConeKind::Zero: conmap[r] = {0, p++, 1.0}; break;       // a'x + b = 0: A = a, b_eq = -b
          case ConeKind::Plus: conmap[r] = {1, orth++, -1.0}; break;   // a'x + b >= 0: G = -a, h = b
          case ConeKind::Minus: conmap[r] = {1, orth++, 1.0}; break;   // a'x + b <= 0: G = a, h = -b
          case ConeKind::Quad: conmap[r] = {1, socrow++, -1.0}; break;  // (a'x + b) in Q: G = -a, h = b
          case ConeKind::Free: throw std::logic_error("free constraint cone");
        }
      }
      if (c.kind == ConeKind::Quad) soc_dims.push_back(c.dim);
    }
  }
  for (const auto& t : acoord) {
    const RowMap& rm = conmap[t.row()];
    (rm.kind == 0 ? Atr : Gtr).emplace_back(rm.index, t.col(), rm.sign * t.value());
  }
  for (const auto& [row, v] : bcoord) {
    const RowMap& rm = conmap[row];
    if (rm.kind == 0)
      bvals.emplace_back(rm.index, -v);
    else
      hvals.emplace_back(rm.index, -rm.sign * v);
  }
  // Variable cones: x_j >= 0 -> -x_j + s = 0; x_j <= 0 -> x_j + s = 0; x_j = 0 -> A row; Q -> -x + s = 0.
  {
    int j = 0;
    for (const auto& c : var_cones) {
      for (int k = 0; k < c.dim; ++k, ++j) {
        switch (c.kind) {
          case ConeKind::Free: break;
          case ConeKind::Zero: Atr.emplace_back(p++, j, 1.0); break;
          case ConeKind::Plus: Gtr.emplace_back(orth++, j, -1.0); break;
          case ConeKind::Minus: Gtr.emplace_back(orth++, j, 1.0); break;
          case ConeKind::Quad: Gtr.emplace_back(socrow++, j, -1.0); break;
        }
      }
      if (c.kind == ConeKind::Quad) soc_dims.push_back(c.dim);
    }
  }
  CbfProblem out;
  Problem& P = out.problem;
  const int m = socrow;
  P.c = Eigen::VectorXd::Zero(n);
  for (const auto& [j, v] : s.obja) P.c[j] = v;
  P.A.resize(p, n);
  P.A.setFromTriplets(Atr.begin(), Atr.end());
  P.A.prune(0.0);
  P.b = Eigen::VectorXd::Zero(p);
  for (const auto& [i, v] : bvals) P.b[i] = v;
  P.G.resize(m, n);
  P.G.setFromTriplets(Gtr.begin(), Gtr.end());
  P.G.prune(0.0);
  P.h = Eigen::VectorXd::Zero(m);
  for (const auto& [i, v] : hvals) P.h[i] = v;
  P.num_nonneg = l;
  P.soc_dims = soc_dims;
  out.maximize = s.maximize;
  out.objective_constant = s.maximize ? -s.objb : s.objb;
  if (s.maximize) P.c = -P.c;
  try {
    P.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ":0: " + e.what());
  }
  return out;
}

}  // namespace

CbfProblem read_cbf_full(const std::string& path) {
  Reader rd(path);
  return to_problem(read_sections(rd), path);
}

Problem read_cbf(const std::string& path) { return read_cbf_full(path).problem; }

void write_cbf(const Problem& P, const std::string& path) {
  P.validate();
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot open for writing");
  o << std::setprecision(17);
  const int n = P.num_variables(), p = P.num_equalities(), l = P.num_nonneg;
  const int m = P.num_cone_rows();
  o << "# written by scantwin::socp::write_cbf\nVER\n3\n\nOBJSENSE\nMIN\n\nVAR\n" << n << " 1\nF " << n << "\n\n";
  // CBF rows: first p equality rows (A x - b in L=), then the m rows of h - G x in K.
  const int ncones = (p > 0) + (l > 0) + static_cast<int>(P.soc_dims.size());
  o << "CON\n" << (p + m) << " " << ncones << "\n";
  if (p > 0) o << "L= " << p << "\n";
  if (l > 0) o << "L+ " << l << "\n";
  for (int q : P.soc_dims) o << "Q " << q << "\n";
  o << "\n";
  std::vector<std::pair<int, double>> obj;
  for (int j = 0; j < n; ++j)
    if (P.c[j] != 0.0) obj.emplace_back(j, P.c[j]);
  o << "OBJACOORD\n" << obj.size() << "\n";
  for (const auto& [j, v] : obj) o << j << " " << v << "\n";
  std::ostringstream a;
  a << std::setprecision(17);
  long na = 0;
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator e(P.A, j); e; ++e)
      if (e.value() != 0.0) {
        a << e.row() << " " << j << " " << e.value() << "\n";
        ++na;
      }
    for (Eigen::SparseMatrix<double>::InnerIterator e(P.G, j); e; ++e)
      if (e.value() != 0.0) {
        a << (p + e.row()) << " " << j << " " << -e.value() << "\n";
        ++na;
      }
  }
  o << "\nACOORD\n" << na << "\n" << a.str();
  std::vector<std::pair<int, double>> bb;
  for (int i = 0; i < p; ++i)
    if (P.b[i] != 0.0) bb.emplace_back(i, -P.b[i]);
  for (int i = 0; i < m; ++i)
    if (P.h[i] != 0.0) bb.emplace_back(p + i, P.h[i]);
  o << "\nBCOORD\n" << bb.size() << "\n";
  for (const auto& [i, v] : bb) o << i << " " << v << "\n";
  if (!o) throw std::runtime_error(path + ": write failed");
}

namespace {
void json_number(std::ostream& out, double v) {
  if (!std::isfinite(v)) {
    out << "null";
    return;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out << buf;
}
}  // namespace

int solve_cbf_command(const std::string& path, bool json, const Settings& settings, std::ostream& out,
                      std::ostream& err) {
  CbfProblem cp;
  try {
    cp = read_cbf_full(path);
  } catch (const std::exception& e) {
    err << e.what() << "\n";
    return 2;
  }
  // With --json the iteration log goes to stderr, so that stdout stays one JSON object.
  Settings st = settings;
  if (json && st.verbose && st.log_file == nullptr) st.log_file = stderr;
  const Result r = solve(cp.problem, st);
  // Objectives in the file's sense, with its constant (the solver minimizes c'x, OBJSENSE MAX negated c).
  const double sign = cp.maximize ? -1.0 : 1.0;
  const double objective = sign * (r.primal_objective + cp.objective_constant);
  const double dual_objective = sign * (r.dual_objective + cp.objective_constant);
  const int soc = static_cast<int>(cp.problem.soc_dims.size());
  if (json) {
    out << "{\"status\": \"" << to_string(r.status) << "\", \"objective\": ";
    json_number(out, objective);
    out << ", \"dual_objective\": ";
    json_number(out, dual_objective);
    out << ", \"iterations\": " << r.iterations << ", \"solve_time_s\": ";
    json_number(out, r.solve_time_s);
    const std::pair<const char*, double> nums[] = {{"primal_residual", r.primal_residual},
                                                   {"dual_residual", r.dual_residual},
                                                   {"gap", r.gap},
                                                   {"relative_gap", r.relative_gap},
                                                   {"feastol", st.feastol},
                                                   {"abstol", st.abstol},
                                                   {"reltol", st.reltol}};
    for (const auto& [key, v] : nums) {
      out << ", \"" << key << "\": ";
      json_number(out, v);
    }
    out << ", \"linear_solves\": " << r.linear_solves << ", \"refinement_steps\": " << r.refinement_steps;
    out << ", \"x\": [";
    for (int i = 0; i < r.x.size(); ++i) {
      if (i) out << ", ";
      json_number(out, r.x[i]);
    }
    out << "]}\n";
  } else {
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "status           %s\n"
                  "objective        %.12g (%s)\n"
                  "dual objective   %.12g\n"
                  "iterations       %d\n"
                  "primal residual  %.3e   (relative, as ECOS; stop at feastol %.3g)\n"
                  "dual residual    %.3e\n"
                  "gap s'z          %.3e   (abstol %.3g)\n"
                  "relative gap     %.3e   (reltol %.3g)\n"
                  "linear solves    %d (+ %d refinement steps)\n"
                  "solve time       %.4g s\n"
                  "size             %d variables, %d equalities, %d cone rows (%d orthant, %d second-order cones)\n",
                  to_string(r.status), objective, cp.maximize ? "MAX" : "MIN", dual_objective, r.iterations,
                  r.primal_residual, st.feastol, r.dual_residual, r.gap, st.abstol, r.relative_gap, st.reltol,
                  r.linear_solves, r.refinement_steps, r.solve_time_s, cp.problem.num_variables(),
                  cp.problem.num_equalities(), cp.problem.num_cone_rows(), cp.problem.num_nonneg, soc);
    out << buf;
  }
  return r.status == Status::Solved ? 0 : 3;
}

}  // namespace scantwin::socp
