// Public problems the solver was not tuned on, against references computed by others: NETLIB LPs
// (tests/data/socp/netlib, converted from SuiteSparse's LPnetlib form by bench/socp/netlib_mat_to_cbf.py)
// against NETLIB's published optima, and two CBLIB instances (tests/data/socp/cblib) against CBLIB's
// statistics file (MOSEK) and ECOS. Sources and references: tests/data/socp/SOURCES.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "designer/io/cbf.h"
#include "designer/socp/problem.h"
#include "designer/socp/solver.h"

using namespace scantwin::socp;

namespace {
std::string data(const std::string& f) { return std::string(SCANTWIN_TEST_DATA) + "/socp/" + f; }

struct Case {
  const char* file;
  double ref;
};

// Solved at the default tolerances (1e-8), residuals within them, objective within tol relative.
void expect_solved_to(const Case& c, double tol = 1e-8) {
  const Result r = solve(read_cbf(data(c.file)));
  ASSERT_EQ(r.status, Status::Solved) << c.file << "\n" << r.full_report();
  EXPECT_LE(r.primal_residual, 1e-8) << c.file;
  EXPECT_LE(r.dual_residual, 1e-8) << c.file;
  EXPECT_LE(std::abs(r.primal_objective - c.ref), tol * std::max(1.0, std::abs(c.ref)))
      << c.file << "\n" << r.full_report();
}
}  // namespace

// NETLIB's optima (netlib lp/data readme, 11 digits). sc50b ended "inaccurate" in issue 23's survey.
TEST(SocpCblibFamilies, NetlibLpsReachTheirPublishedOptima) {
  for (const Case& c : {Case{"netlib/sc50a.cbf", -64.575077059}, Case{"netlib/sc50b.cbf", -70.0},
                        Case{"netlib/sc105.cbf", -52.202061212}, Case{"netlib/afiro.cbf", -464.75314286}})
    expect_solved_to(c);
}

// sambal: ECOS 2.0 at 1e-9 (no CBLIB record); sched_50_50_scaled: CBLIB's primal objective (its dual
// objective agrees to 2e-13), the scaled sibling of the case set's sched_50_50_orig (one cone of
// dimension 2,475).
TEST(SocpCblibFamilies, CblibInstancesNotTunedOnAreSolved) {
  for (const Case& c : {Case{"cblib/sambal.cbf", 3.9682203640239897}, Case{"cblib/sched_50_50_scaled.cbf", 7.852038439653469}})
    expect_solved_to(c);
}

// Two more of the case set's families. sched_100_50_orig (a 4,741-dim cone, the 3-dim cone that keeps
// sched_50_50_orig at reduced accuracy, 35 iterations) had no answer in 400 s in issue 23's survey;
// reference: CBLIB's dual objective (its primal point violates its constraints by 9.3e-6, the dual
// certificate's error is 1.7e-9). chainsing_1000_2 (rotated cones, QR): CBLIB's primal and dual objectives
// differ by 2.1e-8 relative (30.18015799426896, 30.18015736543826), so 1e-7 (the bar) around the
// primal one.
TEST(SocpCblibFamilies, SchedAndChainsingSiblingsAreSolved) {
  expect_solved_to(Case{"cblib/sched_100_50_orig.cbf", 181889.9391258411});
  expect_solved_to(Case{"cblib/chainsing_1000_2.cbf", 30.18015799426896}, 1e-7);
}

namespace {
// ||A x - b||_inf, ||G x + s - h||_inf, ||A'y + G'z + c||_inf of a result, from the file's problem (sparse:
// sched's G is 18,240 square), and the cone margins min(s0 - ||s1||), min(z0 - ||z1||) over its cones.
struct SparseKkt {
  double pe = 0, pc = 0, d = 0, s_margin = 0, z_margin = 0;
};
SparseKkt sparse_kkt(const Problem& P, const Result& r) {
  SparseKkt e;
  e.pe = (P.A * r.x - P.b).lpNorm<Eigen::Infinity>();
  e.pc = (P.G * r.x + r.s - P.h).lpNorm<Eigen::Infinity>();
  e.d = (P.A.transpose() * r.y + P.G.transpose() * r.z + P.c).lpNorm<Eigen::Infinity>();
  e.s_margin = e.z_margin = INFINITY;
  int o = P.num_nonneg;
  for (int i = 0; i < o; ++i) {
    e.s_margin = std::min(e.s_margin, r.s[i]);
    e.z_margin = std::min(e.z_margin, r.z[i]);
  }
  for (int q : P.soc_dims) {
    e.s_margin = std::min(e.s_margin, r.s[o] - r.s.segment(o + 1, q - 1).norm());
    e.z_margin = std::min(e.z_margin, r.z[o] - r.z.segment(o + 1, q - 1).norm());
    o += q;
  }
  return e;
}
}  // namespace

// The two sched_*_orig instances that ended "inaccurate" (objective right to 4e-8 / 6e-8, the 1e-8 stop
// not met): their 3-dim cone is a rotated cone written as Q^3 with x0 + x1 = 1, x0 ~ -x1 ~ 2.5e4 (unscaled),
// whose relative margin fell to the rounding of its head (1e-15) before the gap closed; re-centered
// by a boost (designer/socp/rebalance.h) they are solved. References: sched_50_50_orig the case set's
// README (CBLIB's primal objective; CBLIB's dual objective is 26673.00093445195, so the optimum is
// within 3e-8 of it either way), sched_100_100_orig CBLIB's dual objective (bench/socp/cblib_extra/README.md).
// Besides the status: the point meets the file's constraints (checked here from the file's data, not
// from the solver's residuals) and the dual objective is within 1e-7 too.
TEST(SocpCblibFamilies, SchedOrigInstancesWithAHiddenRotatedConeAreSolved) {
  for (const Case& c : {Case{"cblib/sched_50_50_orig.cbf", 26673.00176078967},
                        Case{"cblib/sched_100_100_orig.cbf", 717367.7852953183}}) {
    const Problem P = read_cbf(data(c.file));
    const Result r = solve(P);
    ASSERT_EQ(r.status, Status::Solved) << c.file << "\n" << r.full_report();
    EXPECT_LT(r.iterations, 60) << c.file;  // the bound of the test this one replaced (measured 32 and 41)
    EXPECT_LE(r.primal_residual, 1e-8) << c.file;
    EXPECT_LE(r.dual_residual, 1e-8) << c.file;
    EXPECT_LE(std::abs(r.primal_objective - c.ref), 1e-7 * std::abs(c.ref)) << c.file << "\n" << r.full_report();
    EXPECT_LE(std::abs(r.dual_objective - c.ref), 1e-7 * std::abs(c.ref)) << c.file;
    const SparseKkt e = sparse_kkt(P, r);
    const double scale = 1.0 + r.x.lpNorm<Eigen::Infinity>();
    EXPECT_LE(e.pe, 1e-8 * scale) << c.file;
    EXPECT_LE(e.pc, 1e-8 * scale) << c.file;
    EXPECT_LE(e.d, 1e-8 * (1.0 + r.z.lpNorm<Eigen::Infinity>() + r.y.lpNorm<Eigen::Infinity>())) << c.file;
    EXPECT_GE(e.s_margin, -1e-9 * scale) << c.file;
    EXPECT_GE(e.z_margin, -1e-9 * (1.0 + r.z.lpNorm<Eigen::Infinity>())) << c.file;
    EXPECT_LT(r.iterations, 60) << c.file;
  }
}

