// CBF reader/writer: mapping of every supported cone kind against a hand-built Problem, write/read
// round trips, malformed files (one clear "FILE:LINE: problem" error), and the solve-cbf command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "designer/io/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin::socp;

namespace {
std::string tmp_path(const std::string& name) {
  return std::string(SCANTWIN_BINARY_DIR) + "/test_socp_" + name;
}
std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = tmp_path(name);
  std::ofstream(p) << text;
  return p;
}
Eigen::MatrixXd dense(const Eigen::SparseMatrix<double>& M) { return Eigen::MatrixXd(M); }

void expect_same(const Problem& a, const Problem& b) {
  ASSERT_EQ(a.c.size(), b.c.size());
  EXPECT_EQ(a.c, b.c);
  EXPECT_EQ(a.b, b.b);
  EXPECT_EQ(a.h, b.h);
  EXPECT_EQ(dense(a.A), dense(b.A));
  EXPECT_EQ(dense(a.G), dense(b.G));
  EXPECT_EQ(a.num_nonneg, b.num_nonneg);
  EXPECT_EQ(a.soc_dims, b.soc_dims);
}

const char* kAllKinds = R"(# every supported cone kind
VER
3
OBJSENSE
MAX
VAR
4 3
F 1
L+ 1
Q 2
CON
5 4
L+ 1
L- 1
L= 1
Q 2
OBJACOORD
2
0 1.5
3 -2
OBJBCOORD
7
ACOORD
6
0 0 1
1 1 2
2 0 1
2 1 1
3 2 1
4 3 1
BCOORD
3
0 -1
1 3
4 0.5
)";
}  // namespace

TEST(SocpCbf, MapsEveryConeKind) {
  const CbfProblem cp = read_cbf_full(write_text("kinds.cbf", kAllKinds));
  const Problem& P = cp.problem;
  EXPECT_TRUE(cp.maximize);
  EXPECT_DOUBLE_EQ(cp.objective_constant, -7.0);
  // Minimization form: c = -(1.5, 0, 0, -2).
  Eigen::VectorXd c(4);
  c << -1.5, 0, 0, 2;
  EXPECT_EQ(P.c, c);
  // L= row 2: x0 + x1 + 0 = 0 -> A = [1 1 0 0], b = 0.
  Eigen::MatrixXd A(1, 4);
  A << 1, 1, 0, 0;
  EXPECT_EQ(dense(P.A), A);
  EXPECT_EQ(P.b, Eigen::VectorXd::Zero(1));
  // Orthant rows: con row 0 (x0 - 1 >= 0 -> -x0 + s = -1), con row 1 (2 x1 + 3 <= 0 -> 2 x1 + s = -3),
  // var x1 >= 0 (-x1 + s = 0). SOC rows: con rows 3, 4 (x2, x3 + 0.5) in Q2 -> -x + s = (0, 0.5); then
  // var cone Q2 on (x2, x3): -x + s = 0.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(7, 4);
  G(0, 0) = -1;
  G(1, 1) = 2;
  G(2, 1) = -1;
  G(3, 2) = -1;
  G(4, 3) = -1;
  G(5, 2) = -1;
  G(6, 3) = -1;
  Eigen::VectorXd h(7);
  h << -1, -3, 0, 0, 0.5, 0, 0;
  EXPECT_EQ(dense(P.G), G);
  EXPECT_EQ(P.h, h);
  EXPECT_EQ(P.num_nonneg, 3);
  EXPECT_EQ(P.soc_dims, (std::vector<int>{2, 2}));
}

// QR (2 x1 x2 >= ||x3..||^2, x1, x2 >= 0) on rows and on variables becomes Q on
// ((x1 + x2)/sqrt2, (x1 - x2)/sqrt2, x3..).
TEST(SocpCbf, MapsRotatedConesOntoQ) {
  const char* text = R"(VER
3
OBJSENSE
MIN
VAR
5 2
F 2
QR 3
CON
3 1
QR 3
ACOORD
4
0 0 2
1 1 3
1 0 1
2 0 -1
BCOORD
3
0 1
1 -4
2 5
)";
  const Problem P = read_cbf(write_text("qr.cbf", text));
  const double r = std::sqrt(0.5);
  // Constraint rows u1 = 2 x0 + 1, u2 = x0 + 3 x1 - 4, u3 = -x0 + 5 in QR -> h - G x =
  // ((u1 + u2) r, (u1 - u2) r, u3); variable cone (x2, x3, x4) in QR -> G x = -((x2 + x3) r, (x2 - x3) r, x4).
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6, 5);
  G(0, 0) = -(2 * r + 1 * r);
  G(0, 1) = -3 * r;
  G(1, 0) = -(2 * r - 1 * r);
  G(1, 1) = 3 * r;
  G(2, 0) = 1;
  G(3, 2) = -r;
  G(3, 3) = -r;
  G(4, 2) = -r;
  G(4, 3) = r;
  G(5, 4) = -1;
  Eigen::VectorXd h(6);
  h << (1 - 4) * r, (1 + 4) * r, 5, 0, 0, 0;
  EXPECT_LE((dense(P.G) - G).cwiseAbs().maxCoeff(), 1e-15) << dense(P.G);
  EXPECT_LE((P.h - h).cwiseAbs().maxCoeff(), 1e-15) << P.h;
  EXPECT_EQ(P.num_nonneg, 0);
  EXPECT_EQ(P.soc_dims, (std::vector<int>{3, 3}));
  EXPECT_EQ(P.A.rows(), 0);
}

// Hand-made QR problems with closed-form optima (tests/data/socp/general, headers give the derivation).
// The objective is first order in the gap, x only to about its square root (the optima are strictly
// convex in x: an error e in x costs e^2 in the objective), hence the looser bound on x.
TEST(SocpCbf, SolvesRotatedConeProblemsToTheirClosedFormOptima) {
  const std::string dir = std::string(SCANTWIN_TEST_DATA) + "/socp/general/";
  {
    const Result res = solve(read_cbf(dir + "qr_var_amgm.cbf"), Settings{});
    ASSERT_EQ(res.status, Status::Solved) << res.full_report();
    EXPECT_NEAR(res.primal_objective, 2.0, 1e-7);
    EXPECT_NEAR(res.x[0], 1.0, 2e-3);
    EXPECT_NEAR(res.x[1], 0.5, 2e-3);
  }
  {
    const Result res = solve(read_cbf(dir + "qr_con_parabola.cbf"), Settings{});
    ASSERT_EQ(res.status, Status::Solved) << res.full_report();
    EXPECT_NEAR(res.primal_objective, -7.0, 1e-7);
    EXPECT_NEAR(res.x[0], 1.0, 2e-3);
    EXPECT_NEAR(res.x[1], 4.0, 2e-3);
  }
}

TEST(SocpCbf, RoundTripOfTheCcpCaseAndOfRandomData) {
  const Problem a = read_cbf(std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N100.cbf");
  write_cbf(a, tmp_path("roundtrip.cbf"));
  expect_same(a, read_cbf(tmp_path("roundtrip.cbf")));

  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  Problem r;
  r.c = Eigen::VectorXd(4);
  for (int i = 0; i < 4; ++i) r.c[i] = N(rng) * 1e-3;
  Eigen::MatrixXd A(2, 4), G(9, 4);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = (i % 3) ? N(rng) : 0.0;
  for (int i = 0; i < G.size(); ++i) G.data()[i] = (i % 2) ? N(rng) * 1e7 : 0.0;
  r.A = A.sparseView();
  r.G = G.sparseView();
  r.b = Eigen::VectorXd(2);
  r.b << N(rng), 0.0;
  r.h = Eigen::VectorXd(9);
  for (int i = 0; i < 9; ++i) r.h[i] = N(rng) / 3.0;
  r.num_nonneg = 2;
  r.soc_dims = {3, 1, 3};
  write_cbf(r, tmp_path("roundtrip2.cbf"));
  expect_same(r, read_cbf(tmp_path("roundtrip2.cbf")));
}

TEST(SocpCbf, MalformedFilesGiveOneLineWithFileAndLine) {
  struct Bad {
    std::string name;
    std::string text;
    long line;
    std::string needle;
  };
  const std::string head = "VER\n3\nOBJSENSE\nMIN\nVAR\n2 1\nF 2\n";  // lines 1..7
  const std::string con1 = head + "CON\n1 1\nL+ 1\n";                 // lines 1..10: one L+ row
  std::vector<Bad> cases = {
      {"unknown_keyword", head + "FOO\n", 8, "unknown keyword"},
      {"bad_cone", head + "CON\n3 1\nX+ 3\n", 10, "unsupported cone"},
      {"cone_sum", head + "CON\n3 2\nL+ 1\nQ 3\n", 11, "exceed"},
      {"row_range", con1 + "ACOORD\n1\n5 0 1.0\n", 13, "row index"},
      {"var_range", head + "OBJACOORD\n1\n2 1.0\n", 10, "variable index"},
      {"bad_number", con1 + "BCOORD\n1\n0 abc\n", 13, "invalid number"},
      {"truncated", head + "CON\n2 1\nL+ 2\nACOORD\n3\n0 0 1\n", 13, "unexpected end of file"},
      {"psd", head + "PSDCON\n1\n2\n", 8, "not supported"},
      // Unsupported sections: the message names the section, at the section keyword's line.
      {"int", head + "INT\n1\n0\n", 8, "section INT (integer variables)"},
      {"psdcon", head + "PSDCON\n1\n2\n", 8, "section PSDCON (semidefinite"},
      {"psdvar", "VER\n3\nPSDVAR\n1\n2\n", 3, "section PSDVAR (semidefinite"},
      {"hcoord", head + "CON\n1 1\nL+ 1\nHCOORD\n0\n", 11, "section HCOORD (semidefinite"},
      {"dcoord", head + "CON\n1 1\nL+ 1\nDCOORD\n0\n", 11, "section DCOORD (semidefinite"},
      {"qr_dim1", head + "CON\n1 1\nQR 1\n", 10, "QR cone needs dimension >= 2"},
      {"sense", "VER\n3\nOBJSENSE\nSIDEWAYS\n", 4, "MIN or MAX"},
      {"free_con", head + "CON\n1 1\nF 1\n", 10, "only allowed for variables"},
      {"fields", con1 + "ACOORD\n1\n0 0\n", 13, "expected 3 fields"},
      {"nul", con1 + "BCOORD\n1\n0 1" + std::string(1, '\0') + "junk\n", 13, "NUL byte"},
  };
  // A repeated section: if accepted, its entries would be summed into the first one's (or the second
  // OBJSENSE would override the first). The error stands at the second keyword's line.
  struct Repeated {
    std::string section, before, first_body, second_body;
  };
  const Repeated repeated[] = {
      {"ACOORD", con1, "1\n0 0 1\n", "1\n0 0 1\n"}, {"BCOORD", con1, "1\n0 -2\n", "1\n0 -2\n"},
      {"OBJACOORD", head, "1\n0 1\n", "1\n0 1\n"},   {"OBJBCOORD", head, "1\n", "1\n"},
      {"OBJSENSE", "VER\n3\n", "MIN\n", "MAX\n"},     {"VER", "", "3\n", "3\n"},
  };
  for (const Repeated& r : repeated) {
    const std::string first = r.before + r.section + "\n" + r.first_body;
    const long second_line = 1 + std::count(first.begin(), first.end(), '\n');
    const std::string text = first + r.section + "\n" + r.second_body;
    cases.push_back({"dup_" + r.section, text, second_line, "duplicate " + r.section});
  }
  for (const Bad& b : cases) {
    const std::string path = write_text("bad_" + b.name + ".cbf", b.text);
    try {
      read_cbf(path);
      ADD_FAILURE() << b.name << ": no error";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << b.name;
      EXPECT_EQ(msg.rfind(path + ":" + std::to_string(b.line) + ": ", 0), 0u) << b.name << ": " << msg;
      EXPECT_NE(msg.find(b.needle), std::string::npos) << b.name << ": " << msg;
    }
  }
  EXPECT_THROW(read_cbf(tmp_path("does_not_exist.cbf")), std::runtime_error);
}

TEST(SocpCbf, SolveCommandExitCodesAndJson) {
  const std::string good = std::string(SCANTWIN_TEST_DATA) + "/socp/ccp_notch_N3.cbf";
  {
    std::ostringstream out, err;
    EXPECT_EQ(solve_cbf_command(good, false, Settings{}, out, err), 0);
    EXPECT_NE(out.str().find("solved"), std::string::npos);
    EXPECT_NE(out.str().find("-0.75447723"), std::string::npos) << out.str();
    EXPECT_TRUE(err.str().empty());
  }
  {
    std::ostringstream out, err;
    EXPECT_EQ(solve_cbf_command(good, true, Settings{}, out, err), 0);
    const auto j = nlohmann::json::parse(out.str());
    EXPECT_EQ(j.at("status"), "solved");
    EXPECT_NEAR(j.at("objective").get<double>(), -0.754477230, 1e-8);
    EXPECT_GT(j.at("iterations").get<int>(), 0);
    EXPECT_GE(j.at("solve_time_s").get<double>(), 0.0);
    ASSERT_EQ(j.at("x").size(), 2u);
    EXPECT_NEAR(j.at("x")[0].get<double>(), 0.7544772, 1e-6);
  }
  {
    // MAX sense: maximize x s.t. x <= 2 (written as 2 - x in L+) with constant 1 -> objective 3 in file sense.
    const std::string p = write_text("max.cbf",
                                     "VER\n3\nOBJSENSE\nMAX\nVAR\n1 1\nF 1\nCON\n1 1\nL+ 1\nOBJACOORD\n1\n0 1\n"
                                     "OBJBCOORD\n1\nACOORD\n1\n0 0 -1\nBCOORD\n1\n0 2\n");
    std::ostringstream out, err;
    EXPECT_EQ(solve_cbf_command(p, true, Settings{}, out, err), 0) << err.str();
    EXPECT_NEAR(nlohmann::json::parse(out.str()).at("objective").get<double>(), 3.0, 1e-7);
  }
  {
    const std::string bad = write_text("bad_cmd.cbf", "VER\n3\nNONSENSE\n");
    std::ostringstream out, err;
    EXPECT_EQ(solve_cbf_command(bad, false, Settings{}, out, err), 2);
    EXPECT_TRUE(out.str().empty());
    const std::string e = err.str();
    ASSERT_FALSE(e.empty());
    EXPECT_EQ(e.find('\n'), e.size() - 1);  // exactly one line
    EXPECT_NE(e.find(bad + ":3:"), std::string::npos) << e;
  }
  {
    // Infeasible: x >= 1 and x <= 0 -> not solved, exit 3.
    const std::string p = write_text("infeas.cbf",
                                     "VER\n3\nOBJSENSE\nMIN\nVAR\n1 1\nF 1\nCON\n2 1\nL+ 2\nOBJACOORD\n1\n0 1\n"
                                     "ACOORD\n2\n0 0 1\n1 0 -1\nBCOORD\n1\n0 -1\n");
    std::ostringstream out, err;
    EXPECT_EQ(solve_cbf_command(p, false, Settings{}, out, err), 3);
    EXPECT_NE(out.str().find("primal_infeasible"), std::string::npos) << out.str();
  }
}
