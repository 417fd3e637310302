// Dependent equality rows (presolve.h) and the objective-agreement part of the stopping rule
// (termination.h): a problem whose equality row is written several times gets its true status.
// Files: tests/data/socp/general/dup_rows_*.cbf (hand-made, optima in their headers).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "designer/io/cbf.h"
#include "designer/socp/presolve.h"
#include "designer/socp/solver.h"
#include "designer/socp/termination.h"

using namespace scantwin::socp;

namespace {
std::string general(const std::string& f) { return std::string(SCANTWIN_TEST_DATA) + "/socp/general/" + f; }

// minimize x1 s.t. x1 - x2 = rhs written `copies` times, x free: unbounded below for every rhs.
Problem repeated_row(int copies, double rhs) {
  Problem P;
  P.c = Eigen::Vector2d(1.0, 0.0);
  Eigen::MatrixXd A(copies, 2);
  for (int i = 0; i < copies; ++i) A.row(i) << 1.0, -1.0;
  P.A = A.sparseView();
  P.b = Eigen::VectorXd::Constant(copies, rhs);
  P.G.resize(0, 2);
  P.h.resize(0);
  return P;
}

void expect_dual_certificate(const Problem& P, const Result& r) {
  const double cx = P.c.dot(r.x);
  EXPECT_LT(cx, 0.0);
  EXPECT_LE((Eigen::MatrixXd(P.A) * r.x).norm(), 1e-7 * std::abs(cx));
}
}  // namespace

// With 3 copies and rhs 1 this was "solved" at iteration 0 with primal objective 1 and dual objective 2
// (y ~ 1/regularization along null(A'), the relative dual residual divided by ||y||, s'z = 0 without
// cones); with rhs 0 and 3 copies it ran to the iteration limit.
TEST(SocpDependentRows, RepeatedRowOfAnUnboundedProblemIsDualInfeasible) {
  for (double rhs : {0.0, 1.0}) {
    for (int copies = 1; copies <= 4; ++copies) {
      const Problem P = repeated_row(copies, rhs);
      const Result r = solve(P, Settings{});
      ASSERT_EQ(r.status, Status::DualInfeasible) << "rhs " << rhs << ", " << copies << " copies\n" << r.full_report();
      expect_dual_certificate(P, r);
    }
  }
  for (int copies = 1; copies <= 3; ++copies) {
    const std::string f = general("dup_rows_unbounded_" + std::to_string(copies) + ".cbf");
    const Problem P = read_cbf(f);
    ASSERT_EQ(P.num_equalities(), copies);
    const Result r = solve(P, Settings{});
    ASSERT_EQ(r.status, Status::DualInfeasible) << f << "\n" << r.full_report();
    expect_dual_certificate(P, r);
  }
}

// minimize x1 + 2 x2 s.t. x1 + x2 = 1 twice, x >= 0: optimum 1 at x = (1, 0); y has both rows' entries
// and satisfies the original problem's dual residual.
TEST(SocpDependentRows, ConsistentDuplicateRowIsSolved) {
  const Problem P = read_cbf(general("dup_rows_consistent.cbf"));
  ASSERT_EQ(P.num_equalities(), 2);
  const Result r = solve(P, Settings{});
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 1.0, 1e-7);
  EXPECT_NEAR(r.dual_objective, 1.0, 1e-7);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 0.0, 1e-6);
  ASSERT_EQ(r.y.size(), 2);
  const Eigen::VectorXd rd = Eigen::MatrixXd(P.A).transpose() * r.y + Eigen::MatrixXd(P.G).transpose() * r.z + P.c;
  EXPECT_LE(rd.norm(), 1e-7);
  EXPECT_NEAR(-P.b.dot(r.y) - P.h.dot(r.z), 1.0, 1e-7);
}

// x1 + x2 = 1 and 2 x1 + 2 x2 = 3: inconsistent, certified by y with A'y = 0, b'y < 0.
TEST(SocpDependentRows, InconsistentDependentRowsArePrimalInfeasible) {
  Problem P;
  P.c = Eigen::Vector2d(1.0, 1.0);
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, 2, 2;
  P.A = A.sparseView();
  P.b = Eigen::Vector2d(1.0, 3.0);
  P.G.resize(0, 2);
  P.h.resize(0);
  const Result r = solve(P, Settings{});
  ASSERT_EQ(r.status, Status::PrimalInfeasible) << r.full_report();
  EXPECT_LE((A.transpose() * r.y).norm(), 1e-12);
  EXPECT_NEAR(P.b.dot(r.y), -1.0, 1e-12);
  // The presolve's certificate has its residual reported (was 0 whatever the vectors).
  EXPECT_NEAR(r.certificate_residual, (A.transpose() * r.y).lpNorm<Eigen::Infinity>() / -P.b.dot(r.y), 1e-15);
  EXPECT_LE(r.certificate_residual, 1e-12);
}

TEST(SocpDependentRows, PresolveKeepsFullRankAndDropsCopies) {
  const EqualityPresolve full = presolve_equalities(repeated_row(1, 1.0));
  EXPECT_FALSE(full.reduced);
  EXPECT_FALSE(full.inconsistent);
  const EqualityPresolve three = presolve_equalities(repeated_row(3, 1.0));
  EXPECT_TRUE(three.reduced);
  EXPECT_FALSE(three.inconsistent);
  EXPECT_EQ(three.kept.size(), 1u);
  Problem none = repeated_row(1, 0.0);
  none.A.resize(0, 2);
  none.b.resize(0);
  EXPECT_FALSE(presolve_equalities(none).reduced);
}

// The stopping rule: small relative residuals and s'z are not enough when the objectives disagree.
TEST(SocpDependentRows, OptimalityNeedsAgreeingObjectives) {
  IterateMetrics m;
  m.pres = m.dres = 0.0;
  m.gap = 0.0;
  m.relgap = 0.0;
  m.pcost = 1.0;
  m.dcost = 2.0;
  EXPECT_FALSE(meets_optimality(m, 1e-8, 1e-8, 1e-8));
  EXPECT_EQ(check_termination(m, 1e-8, 1e-8, 1e-8), Verdict::Continue);
  m.dcost = 1.0 + 5e-9;
  EXPECT_TRUE(meets_optimality(m, 1e-8, 1e-8, 1e-8));
  m.pcost = 1e3;
  m.dcost = 1e3 * (1 + 5e-9);  // relative agreement
  EXPECT_TRUE(meets_optimality(m, 1e-8, 1e-8, 1e-8));
}

// A dependent row that is a combination, not a copy: x1 + x2 = 1, x2 + x3 = 2, x1 + 2 x2 + x3 = 3
// (the sum), x >= 0, minimize x1 + x2 + x3 = 3 - x2 with x2 <= 1: optimum 2 at x = (0, 1, 1). With the
// third right-hand side 4 instead, inconsistent: primal infeasible.
TEST(SocpDependentRows, CombinationOfRowsIsRemovedOrCertified) {
  Problem P;
  P.c = Eigen::Vector3d(1.0, 1.0, 1.0);
  Eigen::MatrixXd A(3, 3);
  A << 1, 1, 0, 0, 1, 1, 1, 2, 1;
  P.A = A.sparseView();
  P.b = Eigen::Vector3d(1.0, 2.0, 3.0);
  P.G = (-Eigen::MatrixXd::Identity(3, 3)).sparseView();
  P.h = Eigen::VectorXd::Zero(3);
  P.num_nonneg = 3;
  const EqualityPresolve pre = presolve_equalities(P);
  EXPECT_TRUE(pre.reduced);
  EXPECT_EQ(pre.kept.size(), 2u);
  const Result r = solve(P, Settings{});
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 2.0, 1e-7);
  EXPECT_NEAR(r.dual_objective, 2.0, 1e-7);
  EXPECT_LE((A * r.x - P.b).norm(), 1e-7);
  EXPECT_LE((A.transpose() * r.y + Eigen::MatrixXd(P.G).transpose() * r.z + P.c).norm(), 1e-7);
  P.b[2] = 4.0;
  const Result q = solve(P, Settings{});
  ASSERT_EQ(q.status, Status::PrimalInfeasible) << q.full_report();
  EXPECT_LE((A.transpose() * q.y).norm(), 1e-12);
  EXPECT_NEAR(P.b.dot(q.y), -1.0, 1e-12);
}

// All-zero rows of A (rank 0): dropped when b is 0 there (minimize x s.t. x >= 0: optimum 0), else the
// problem is primal infeasible (0 = 1).
TEST(SocpDependentRows, ZeroRowsAreDroppedOrCertified) {
  Problem P;
  P.c = Eigen::VectorXd::Ones(1);
  P.A.resize(2, 1);
  P.b = Eigen::VectorXd::Zero(2);
  P.G = (-Eigen::MatrixXd::Identity(1, 1)).sparseView();
  P.h = Eigen::VectorXd::Zero(1);
  P.num_nonneg = 1;
  const EqualityPresolve pre = presolve_equalities(P);
  EXPECT_TRUE(pre.reduced);
  EXPECT_TRUE(pre.kept.empty());
  const Result r = solve(P, Settings{});
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  EXPECT_NEAR(r.primal_objective, 0.0, 1e-7);
  ASSERT_EQ(r.y.size(), 2);
  P.b[1] = 1.0;
  const Result q = solve(P, Settings{});
  ASSERT_EQ(q.status, Status::PrimalInfeasible) << q.full_report();
  EXPECT_NEAR(P.b.dot(q.y), -1.0, 1e-12);
}
