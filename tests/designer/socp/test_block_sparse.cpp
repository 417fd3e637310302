// Several independent problems stacked into one (block-diagonal G, variables of each block disjoint): the
// normal matrix is block sparse (a cone touches only its own block's variables), the CHOLMOD pattern has
// several cliques, and the optimum is the sum of the known optima of the parts (case README values).
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "designer/io/cbf.h"
#include "designer/socp/solver.h"

using namespace scantwin::socp;

namespace {
Problem stack(const std::vector<Problem>& parts) {
  int n = 0, l = 0, mq = 0;
  for (const Problem& p : parts) {
    n += p.num_variables();
    l += p.num_nonneg;
    mq += p.num_cone_rows() - p.num_nonneg;
  }
  Problem S;
  S.c = Eigen::VectorXd::Zero(n);
  S.h = Eigen::VectorXd::Zero(l + mq);
  S.A.resize(0, n);
  S.b.resize(0);
  S.num_nonneg = l;
  std::vector<Eigen::Triplet<double>> T;
  int col = 0, orow = 0, qrow = l;
  for (const Problem& p : parts) {
    S.c.segment(col, p.num_variables()) = p.c;
    for (int j = 0; j < p.G.outerSize(); ++j)
      for (Eigen::SparseMatrix<double>::InnerIterator e(p.G, j); e; ++e) {
        const int r = static_cast<int>(e.row());
        const int row = r < p.num_nonneg ? orow + r : qrow + (r - p.num_nonneg);
        T.emplace_back(row, col + j, e.value());
      }
    S.h.segment(orow, p.num_nonneg) = p.h.head(p.num_nonneg);
    S.h.segment(qrow, p.num_cone_rows() - p.num_nonneg) = p.h.tail(p.num_cone_rows() - p.num_nonneg);
    S.soc_dims.insert(S.soc_dims.end(), p.soc_dims.begin(), p.soc_dims.end());
    col += p.num_variables();
    orow += p.num_nonneg;
    qrow += p.num_cone_rows() - p.num_nonneg;
  }
  S.G.resize(l + mq, n);
  S.G.setFromTriplets(T.begin(), T.end());
  return S;
}
std::string data(const std::string& f) { return std::string(SCANTWIN_TEST_DATA) + "/socp/" + f; }
}  // namespace

TEST(SocpBlockSparse, StackedCcpAndCvxoptCasesSumOfOptima) {
  const Problem n100 = read_cbf(data("ccp_notch_N100.cbf")), n3 = read_cbf(data("ccp_notch_N3.cbf"));
  const Problem cvx = read_cbf(data("cvxopt_socp_example.cbf"));
  const Problem S = stack({n100, n3, n100, cvx, n3});
  ASSERT_EQ(S.num_variables(), 2 + 2 + 2 + 3 + 2);
  const Result r = solve(S);
  ASSERT_EQ(r.status, Status::Solved) << r.full_report();
  const double opt = 2 * -0.377042423342088 + 2 * -0.754477230 + -38.346368;
  EXPECT_NEAR(r.primal_objective, opt, 2e-6);  // cvxopt reference given to 1e-6
  // Each CCP block individually at its optimum.
  EXPECT_NEAR(r.x[0], 0.377042423, 1e-8);
  EXPECT_NEAR(r.x[2], 0.7544772, 1e-7);
  EXPECT_NEAR(r.x[4], 0.377042423, 1e-8);
  EXPECT_NEAR(r.x[9], 0.7544772, 1e-7);
  EXPECT_NEAR(r.x[10], 0.3772386, 1e-7);
}

// The solver's large work blocks (huge_alloc.h) are reused across solves in one thread with their old
// contents (not zeroed): a solve must write every entry before it reads it. A problem large enough for
// those blocks (>= 512 KiB), solved fresh, then after another problem, then again: the three results
// must be bit for bit the same (a read of stale memory would make them differ from the fresh solve).
TEST(SocpBlockSparse, ReusedWorkMemoryGivesBitIdenticalResults) {
  const Problem n100 = read_cbf(data("ccp_notch_N100.cbf")), n3 = read_cbf(data("ccp_notch_N3.cbf"));
  const Problem cvx = read_cbf(data("cvxopt_socp_example.cbf"));
  const Problem big = stack(std::vector<Problem>(24, n100));  // 7,200 cones, 21,600 rows
  ASSERT_GE(big.num_cone_rows() * 8 * 7, 512 << 10);     // the work arena alone (>= 7 m-vectors)
  const Result first = solve(big);
  ASSERT_EQ(first.status, Status::Solved) << first.full_report();
  const Result other = solve(stack({n3, cvx, n100}));
  ASSERT_EQ(other.status, Status::Solved) << other.full_report();
  const Result again = solve(big);
  const Result third = solve(big);
  for (const Result* r : {&again, &third}) {
    EXPECT_EQ(r->status, first.status);
    EXPECT_EQ(r->iterations, first.iterations);
    EXPECT_EQ(r->refinement_steps, first.refinement_steps);
    EXPECT_EQ(r->primal_objective, first.primal_objective);
    EXPECT_TRUE(r->x == first.x);
    EXPECT_TRUE(r->s == first.s);
    EXPECT_TRUE(r->z == first.z);
  }
  // And each block at the known optimum of its part.
  for (int b = 0; b < 24; ++b) EXPECT_NEAR(first.x[2 * b], 0.377042423, 1e-8) << "block " << b;
}

// Solves with m-vectors of >= 512 KiB carve their arrays from one huge-page arena per solve
// (HugeArenaScope, huge_alloc.h), kept per thread and reused, old contents and all, by the next solve
// that fits in it. A smaller problem solved in the arena of a larger one, and the larger one again,
// must give the bits of solves in fresh memory (a fresh thread has no arena yet).
TEST(SocpBlockSparse, SolveArenaReusedAcrossShapesGivesBitIdenticalResults) {
  const Problem n100 = read_cbf(data("ccp_notch_N100.cbf"));
  const Problem big = stack(std::vector<Problem>(80, n100));  // 24,000 cones, 72,000 rows
  const Problem mid = stack(std::vector<Problem>(74, n100));  // 66,600 rows
  ASSERT_GE(mid.num_cone_rows() * 8, 512 << 10);              // both solves use the arena
  Result mid_fresh, big_fresh;
  std::thread([&]() { mid_fresh = solve(mid); }).join();
  std::thread([&]() { big_fresh = solve(big); }).join();
  ASSERT_EQ(big_fresh.status, Status::Solved) << big_fresh.full_report();
  ASSERT_EQ(mid_fresh.status, Status::Solved) << mid_fresh.full_report();
  const Result big1 = solve(big);
  const Result mid1 = solve(mid);  // in big1's arena
  const Result big2 = solve(big);  // in the same arena again
  for (const auto& [r, ref] : {std::pair{&big1, &big_fresh}, std::pair{&mid1, &mid_fresh}, std::pair{&big2, &big_fresh}}) {
    EXPECT_EQ(r->status, ref->status);
    EXPECT_EQ(r->iterations, ref->iterations);
    EXPECT_EQ(r->primal_objective, ref->primal_objective);
    EXPECT_TRUE(r->x == ref->x);
    EXPECT_TRUE(r->s == ref->s);
    EXPECT_TRUE(r->z == ref->z);
  }
  for (int b = 0; b < 74; ++b) EXPECT_NEAR(mid1.x[2 * b], 0.377042423, 1e-8) << "block " << b;
}
