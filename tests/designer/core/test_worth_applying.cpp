// designer::require_worth_applying: a result that does no better than no filter, or holds a
// non-finite number, is not Feasible (issue 19: "nothing worth applying is infeasible").
#include <gtest/gtest.h>

#include <cmath>

#include "designer/core/design.h"

namespace sd = scantwin::designer;

namespace {
sd::DesignResult feasible(double alpha, double plain) {
  sd::DesignResult r;
  r.status = sd::DesignStatus::Feasible;
  r.filter = {40.0, 0.5, 0.05};
  r.alpha.value = alpha;
  r.alpha.plain = plain;
  r.rms_without = scantwin::Vec6::Constant(10.0);
  r.rms_with = scantwin::Vec6::Constant(5.0);
  return r;
}
}  // namespace

TEST(WorthApplying, AlphaNotAboveTheLoopWithoutFilterIsInfeasible) {
  const sd::Options o;  // alpha_stop_ratio 1.01
  sd::DesignResult same = feasible(0.1, 0.1);
  sd::require_worth_applying(o, same);
  EXPECT_EQ(same.status, sd::DesignStatus::Infeasible);
  EXPECT_NE(same.reason.find("not more than the loop without filter"), std::string::npos) << same.reason;
  EXPECT_FALSE(same.rms_with.has_value());
  sd::DesignResult within = feasible(0.1 * 1.009, 0.1);  // inside the bisection's resolution
  sd::require_worth_applying(o, within);
  EXPECT_FALSE(within.feasible());
  sd::DesignResult better = feasible(0.1 * 1.02, 0.1);
  sd::require_worth_applying(o, better);
  EXPECT_TRUE(better.feasible()) << better.reason;
}

TEST(WorthApplying, NonFinitePredictionOrParameterIsInfeasible) {
  const sd::Options o;
  sd::DesignResult r = feasible(1.0, 0.1);
  (*r.rms_with)(2) = NAN;
  sd::require_worth_applying(o, r);
  EXPECT_FALSE(r.feasible());
  EXPECT_NE(r.reason.find("eq. 29 prediction is not finite"), std::string::npos) << r.reason;
  sd::DesignResult p = feasible(1.0, 0.1);
  p.filter.rho = INFINITY;
  sd::require_worth_applying(o, p);
  EXPECT_FALSE(p.feasible());
  sd::DesignResult infeasible;  // untouched
  infeasible.reason = "kept";
  sd::require_worth_applying(o, infeasible);
  EXPECT_EQ(infeasible.reason, "kept");
}
