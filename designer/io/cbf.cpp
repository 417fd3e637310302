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
#include "twin/io/input_file.h"

namespace scantwin::socp {

namespace {

// RotQuad is CBF's QR: 2 x1 x2 >= ||x3..||^2, x1, x2 >= 0. It is mapped exactly onto Q by the
// orthogonal map (x1, x2, x3..) -> ((x1 + x2)/sqrt2, (x1 - x2)/sqrt2, x3..): u^2 - v^2 = 2 x1 x2 for
// u = (x1 + x2)/sqrt2, v = (x1 - x2)/sqrt2, so u >= ||(v, x3..)|| says 2 x1 x2 >= ||x3..||^2 with
// x1 + x2 >= 0, which with x1 x2 >= 0 is x1, x2 >= 0.
enum class ConeKind { Free, Plus, Minus, Zero, Quad, RotQuad };
constexpr double kInvSqrt2 = 0.70710678118654752440;
// Most variables, and most constraint rows, a CBF file may declare (the designer's subproblems have a
// few thousand; a million free variables are 8 MB per vector of the solver).
constexpr long kMaxCbfDimension = 1000000;

struct ConeEntry {
  ConeKind kind;
  int dim;
};

class Reader {
 public:
  // The file is read once, whole (io::read_input_file: no device, no FIFO without writer, at most
  // io::kMaxCbfBytes), so a pipe such as `<(cat p.cbf)` works.
  Reader(const std::string& path, std::string text) : path_(path), text_(std::move(text)), in_(text_) {}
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
  std::string text_;
  io::MemoryStream in_;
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
  if (s == "QR") return ConeKind::RotQuad;
  rd.fail("unsupported cone '" + s + "' (supported: F, L+, L-, L=, Q, QR)");
}

std::vector<ConeEntry> parse_cone_list(Reader& rd, const std::string& header, bool variable, long& total) {
  const auto t = rd.tokens(header, 2, variable ? "VAR: count, number of cones" : "CON: count, number of cones");
  // Bounded before anything is allocated: a 90-byte file may declare 1e8 variables (3 GB of vectors).
  total = rd.to_int(t[0], "dimension", 0, kMaxCbfDimension);
  const long k = rd.to_int(t[1], "number of cones", 0, total);
  std::vector<ConeEntry> cones;
  long sum = 0;
  for (long i = 0; i < k; ++i) {
    const auto c = rd.tokens(rd.must_next("cone"), 2, "cone name, dimension");
    const ConeKind kind = parse_cone(rd, c[0], variable);
    const long d = rd.to_int(c[1], "cone dimension", 1, total);
    if (kind == ConeKind::Quad && d < 1) rd.fail("Q cone needs dimension >= 1");
    if (kind == ConeKind::RotQuad && d < 2) rd.fail("QR cone needs dimension >= 2");
    sum += d;
    if (sum > total) rd.fail("cone dimensions exceed the declared total " + std::to_string(total));
    cones.push_back({kind, static_cast<int>(d)});
  }
  if (sum != total)
    rd.fail("cone dimensions sum to " + std::to_string(sum) + ", declared " + std::to_string(total));
  return cones;
}

// What the sections of a CBF file say, before the rows are mapped to a Problem.
struct CbfSections {
  bool have_ver = false, have_var = false, have_con = false;
  bool maximize = false;
  long n = 0, mrows = 0;  // variables, constraint rows
  std::vector<ConeEntry> var_cones, con_cones;
  std::vector<Eigen::Triplet<double>> acoord;  // (row, variable, value)
  std::map<long, double> bcoord;               // row -> value
  std::map<long, double> obja;                 // variable -> value
  double objb = 0.0;
};

// ---- One parser per section; each starts after the section's keyword line.

void read_version(Reader& rd, CbfSections& cbf) {
  rd.to_int(rd.tokens(rd.must_next("version"), 1, "version")[0], "version", 1, 3);
  cbf.have_ver = true;
}

void read_objective_sense(Reader& rd, CbfSections& cbf) {
  const std::string s = rd.tokens(rd.must_next("MIN or MAX"), 1, "objective sense")[0];
  if (s == "MIN")
    cbf.maximize = false;
  else if (s == "MAX")
    cbf.maximize = true;
  else
    rd.fail("OBJSENSE must be MIN or MAX, got '" + s + "'");
}

void read_variables(Reader& rd, CbfSections& cbf) {
  if (cbf.have_var) rd.fail("duplicate VAR section");
  cbf.var_cones = parse_cone_list(rd, rd.must_next("VAR header"), true, cbf.n);
  if (cbf.n < 1) rd.fail("VAR: at least one variable required");
  cbf.have_var = true;
}

void read_constraints(Reader& rd, CbfSections& cbf) {
  if (cbf.have_con) rd.fail("duplicate CON section");
  cbf.con_cones = parse_cone_list(rd, rd.must_next("CON header"), false, cbf.mrows);
  cbf.have_con = true;
}

// A coordinate section's entry count, then each entry line to read_entry.
template <class ReadEntry>
void read_entries(Reader& rd, ReadEntry read_entry) {
  const long cnt = rd.to_int(rd.tokens(rd.must_next("count"), 1, "number of entries")[0], "entry count", 0,
                             std::numeric_limits<int>::max());
  for (long k = 0; k < cnt; ++k) read_entry(rd.must_next("entry"));
}

// OBJACOORD, OBJBCOORD, ACOORD, BCOORD: indices are checked against VAR and CON, so those come first.
void read_coordinates(Reader& rd, const std::string& section, CbfSections& cbf) {
  if (!cbf.have_var) rd.fail(section + " before VAR");
  if ((section == "ACOORD" || section == "BCOORD") && !cbf.have_con) rd.fail(section + " before CON");
  if (section == "OBJBCOORD") {
    cbf.objb = rd.to_double(rd.tokens(rd.must_next("constant"), 1, "objective constant")[0], "objective constant");
  } else if (section == "OBJACOORD") {
    read_entries(rd, [&](const std::string& e) {
      const auto t = rd.tokens(e, 2, "variable index, value");
      cbf.obja[rd.to_int(t[0], "variable index", 0, cbf.n - 1)] += rd.to_double(t[1], "value");
    });
  } else if (section == "ACOORD") {
    read_entries(rd, [&](const std::string& e) {
      const auto t = rd.tokens(e, 3, "row index, variable index, value");
      const long i = rd.to_int(t[0], "row index", 0, cbf.mrows - 1);
      const long j = rd.to_int(t[1], "variable index", 0, cbf.n - 1);
      cbf.acoord.emplace_back(static_cast<int>(i), static_cast<int>(j), rd.to_double(t[2], "value"));
    });
  } else {
    read_entries(rd, [&](const std::string& e) {
      const auto t = rd.tokens(e, 2, "row index, value");
      cbf.bcoord[rd.to_int(t[0], "row index", 0, cbf.mrows - 1)] += rd.to_double(t[1], "value");
    });
  }
}

// The keyword loop: each section to its parser. Each section at most once (VAR and CON in their
// parsers, the others here): a repeated ACOORD, BCOORD or OBJACOORD would otherwise be summed into the
// first and a second OBJSENSE override it.
CbfSections read_sections(Reader& rd) {
  CbfSections cbf;
  std::set<std::string> seen;
  std::string line;
  while (rd.next(line)) {
    const bool coordinates = line == "OBJACOORD" || line == "OBJBCOORD" || line == "ACOORD" || line == "BCOORD";
    if ((coordinates || line == "VER" || line == "OBJSENSE") && !seen.insert(line).second)
      rd.fail("duplicate " + line + " section");
    if (line == "VER") {
      read_version(rd, cbf);
    } else if (line == "OBJSENSE") {
      read_objective_sense(rd, cbf);
    } else if (line == "VAR") {
      read_variables(rd, cbf);
    } else if (line == "CON") {
      read_constraints(rd, cbf);
    } else if (coordinates) {
      read_coordinates(rd, line, cbf);
    } else if (line == "INT") {
      rd.fail("section INT (integer variables) is not supported: this is a continuous SOCP solver");
    } else if (line == "PSDVAR" || line == "PSDCON" || line == "FCOORD" || line == "HCOORD" || line == "DCOORD") {
      rd.fail("section " + line + " (semidefinite cones) is not supported: this is an SOCP solver");
    } else if (line == "POWCONES" || line == "POW*CONES") {
      rd.fail("section " + line + " (power cones) is not supported: this is an SOCP solver");
    } else {
      rd.fail("unknown keyword '" + line + "'");
    }
  }
  if (!cbf.have_ver) rd.fail("missing VER section");
  if (!cbf.have_var) rd.fail("missing VAR section");
  return cbf;
}

// ---- Row mapping: every CBF row r (a'x + b in K) becomes an equality row, an orthant row or a SOC
// row. Orthant rows come first in G, then Q blocks in file order (constraints first, then variable
// cones).

// Where one CBF constraint row goes: row index of A (kind 0) or G (kind 1), and the factor of a' there
// (G = sign a', h = -sign b). The first two rows of a QR cone go to two G rows each (index2, sign2).
struct RowMap {
  int kind;
  int index;
  double sign;
  int index2 = -1;
  double sign2 = 0.0;
};

// Triplets and right-hand sides of the Problem as the rows are mapped, with the next free row of each
// kind (A rows p, orthant rows orth, SOC rows socrow from l on).
struct ProblemRows {
  int p = 0, orth = 0, socrow = 0;
  std::vector<int> soc_dims;
  std::vector<Eigen::Triplet<double>> Atr, Gtr;
  std::vector<std::pair<int, double>> bvals, hvals;
};

int count_orthant_rows(const CbfSections& cbf) {
  int l = 0;
  for (const auto& c : cbf.con_cones)
    if (c.kind == ConeKind::Plus || c.kind == ConeKind::Minus) l += c.dim;
  for (const auto& c : cbf.var_cones)
    if (c.kind == ConeKind::Plus || c.kind == ConeKind::Minus) l += c.dim;
  return l;
}

std::vector<RowMap> map_constraint_rows(const CbfSections& cbf, ProblemRows& rows) {
  std::vector<RowMap> conmap(cbf.mrows);
  long r = 0;
  for (const auto& c : cbf.con_cones) {
    for (int k = 0; k < c.dim; ++k, ++r) {
      switch (c.kind) {
        case ConeKind::Zero: conmap[r] = {0, rows.p++, 1.0}; break;            // a'x + b = 0: A = a, b_eq = -b
        case ConeKind::Plus: conmap[r] = {1, rows.orth++, -1.0}; break;        // a'x + b >= 0: G = -a, h = b
        case ConeKind::Minus: conmap[r] = {1, rows.orth++, 1.0}; break;        // a'x + b <= 0: G = a, h = -b
        case ConeKind::Quad: conmap[r] = {1, rows.socrow++, -1.0}; break;      // (a'x + b) in Q: G = -a, h = b
        case ConeKind::RotQuad: {  // rows u = (r1 + r2)/sqrt2, v = (r1 - r2)/sqrt2, then r3.. as Q
          const int base = rows.socrow - k;
          if (k == 0)
            conmap[r] = {1, base, -kInvSqrt2, base + 1, -kInvSqrt2};
          else if (k == 1)
            conmap[r] = {1, base, -kInvSqrt2, base + 1, kInvSqrt2};
          else
            conmap[r] = {1, base + k, -1.0};
          ++rows.socrow;
          break;
        }
        case ConeKind::Free: throw std::logic_error("free constraint cone");
      }
    }
    if (c.kind == ConeKind::Quad || c.kind == ConeKind::RotQuad) rows.soc_dims.push_back(c.dim);
  }
  return conmap;
}

void add_constraint_coordinates(const CbfSections& cbf, const std::vector<RowMap>& conmap, ProblemRows& rows) {
  for (const auto& t : cbf.acoord) {
    const RowMap& rm = conmap[t.row()];
    (rm.kind == 0 ? rows.Atr : rows.Gtr).emplace_back(rm.index, t.col(), rm.sign * t.value());
    if (rm.index2 >= 0) rows.Gtr.emplace_back(rm.index2, t.col(), rm.sign2 * t.value());
  }
  for (const auto& [row, v] : cbf.bcoord) {
    const RowMap& rm = conmap[row];
    if (rm.kind == 0)
      rows.bvals.emplace_back(rm.index, -v);
    else
      rows.hvals.emplace_back(rm.index, -rm.sign * v);
    if (rm.index2 >= 0) rows.hvals.emplace_back(rm.index2, -rm.sign2 * v);
  }
}

// Variable cones: x_j >= 0 -> -x_j + s = 0; x_j <= 0 -> x_j + s = 0; x_j = 0 -> A row; Q -> -x + s = 0;
// QR -> -M x + s = 0 with M the map onto Q (ConeKind).
void add_variable_cones(const CbfSections& cbf, ProblemRows& rows) {
  int j = 0;
  for (const auto& c : cbf.var_cones) {
    if (c.kind == ConeKind::RotQuad) {
      const int base = rows.socrow;
      rows.Gtr.emplace_back(base, j, -kInvSqrt2);
      rows.Gtr.emplace_back(base + 1, j, -kInvSqrt2);
      rows.Gtr.emplace_back(base, j + 1, -kInvSqrt2);
      rows.Gtr.emplace_back(base + 1, j + 1, kInvSqrt2);
      for (int k = 2; k < c.dim; ++k) rows.Gtr.emplace_back(base + k, j + k, -1.0);
      rows.socrow += c.dim;
      j += c.dim;
      rows.soc_dims.push_back(c.dim);
      continue;
    }
    for (int k = 0; k < c.dim; ++k, ++j) {
      switch (c.kind) {
        case ConeKind::Free: break;
        case ConeKind::Zero: rows.Atr.emplace_back(rows.p++, j, 1.0); break;
        case ConeKind::Plus: rows.Gtr.emplace_back(rows.orth++, j, -1.0); break;
        case ConeKind::Minus: rows.Gtr.emplace_back(rows.orth++, j, 1.0); break;
        case ConeKind::Quad: rows.Gtr.emplace_back(rows.socrow++, j, -1.0); break;
        case ConeKind::RotQuad: throw std::logic_error("QR handled above");
      }
    }
    if (c.kind == ConeKind::Quad) rows.soc_dims.push_back(c.dim);
  }
}

CbfProblem assemble(const CbfSections& cbf, const ProblemRows& rows, int l) {
  CbfProblem out;
  Problem& P = out.problem;
  const int n = static_cast<int>(cbf.n), p = rows.p, m = rows.socrow;
  P.c = Eigen::VectorXd::Zero(n);
  for (const auto& [j, v] : cbf.obja) P.c[j] = v;
  P.A.resize(p, n);
  P.A.setFromTriplets(rows.Atr.begin(), rows.Atr.end());
  P.A.prune(0.0);
  P.b = Eigen::VectorXd::Zero(p);
  for (const auto& [i, v] : rows.bvals) P.b[i] = v;
  P.G.resize(m, n);
  P.G.setFromTriplets(rows.Gtr.begin(), rows.Gtr.end());
  P.G.prune(0.0);
  P.h = Eigen::VectorXd::Zero(m);
  for (const auto& [i, v] : rows.hvals) P.h[i] += v;  // a QR cone's first two rows get two terms each
  P.num_nonneg = l;
  P.soc_dims = rows.soc_dims;
  out.maximize = cbf.maximize;
  out.objective_constant = cbf.maximize ? -cbf.objb : cbf.objb;
  if (cbf.maximize) P.c = -P.c;
  return out;
}

}  // namespace

CbfProblem read_cbf_full(const std::string& path) { return parse_cbf_text(io::read_input_file(path, io::kMaxCbfBytes), path); }

CbfProblem parse_cbf_text(std::string text, const std::string& path) {
  Reader rd(path, std::move(text));
  const CbfSections cbf = read_sections(rd);
  ProblemRows rows;
  const int l = count_orthant_rows(cbf);
  rows.socrow = l;
  const std::vector<RowMap> conmap = map_constraint_rows(cbf, rows);
  add_constraint_coordinates(cbf, conmap, rows);
  add_variable_cones(cbf, rows);
  CbfProblem out = assemble(cbf, rows, l);
  try {
    out.problem.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ":0: " + e.what());
  }
  return out;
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
