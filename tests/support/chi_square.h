// Pearson's chi-square goodness-of-fit test of binned samples against expected counts.
#pragma once

#include <vector>

namespace swell::test {

struct ChiSquareResult {
  double statistic = 0.0;
  int degrees_of_freedom = 0;
  double p_value = 1.0;  // P(chi2 >= statistic) if the samples follow the expected distribution
};

// Bins whose expected count is below `min_expected` are pooled (smallest first) until the pool
// reaches it, as in pbrt-v4's chi2 tests: Pearson's statistic is only chi-square distributed
// when every expected count is large enough (the usual rule of thumb is 5). An observed count in
// a bin with zero expectation fails the test outright (p = 0).
ChiSquareResult chi_square_test(const std::vector<double>& observed,
                                const std::vector<double>& expected, double min_expected = 5.0);

}  // namespace swell::test
