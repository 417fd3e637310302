// A scan's tracking-error record, split by scan region (errors.csv).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "twin/axes.h"

namespace scantwin {

struct RegionRecord {
  int region = 0;                  // 1..R
  double sample_period_s = 0.0;    // uniform within the region
  std::vector<double> t_s;         // sample times, s
  Eigen::Matrix<double, kNumAxes, Eigen::Dynamic> error;  // count, one column per sample
  std::size_t samples() const { return t_s.size(); }
};

struct ScanRecord {
  std::vector<RegionRecord> regions;  // in order of appearance, region ids 1..R
};

}  // namespace scantwin
