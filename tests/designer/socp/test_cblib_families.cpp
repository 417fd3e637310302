// Public problems the solver was not tuned on, against references computed by others: NETLIB LPs
// (tests/data/socp/netlib, converted from SuiteSparse's LPnetlib form by bench/socp/netlib_mat_to_cbf.py)
// against NETLIB's published optima, and two CBLIB instances (tests/data/socp/cblib) against CBLIB's
// statistics file (MOSEK) and ECOS. Sources and references: tests/data/socp/SOURCES.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "designer/io/cbf.h"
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
