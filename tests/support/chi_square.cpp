#include "support/chi_square.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <numeric>

namespace swell::test {

ChiSquareResult chi_square_test(const std::vector<double>& observed,
                                const std::vector<double>& expected, double min_expected) {
  ChiSquareResult r;
  std::vector<size_t> order(expected.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return expected[a] < expected[b]; });
  // Ascending order: small bins accumulate into a pool that is emitted once it is large enough;
  // from then on each bin is large enough on its own.
  double pool_obs = 0.0, pool_exp = 0.0;
  int bins = 0;
  for (size_t i : order) {
    if (expected[i] == 0.0) {
      if (observed[i] > 0.0) {
        r.p_value = 0.0;
        r.statistic = INFINITY;
        return r;
      }
      continue;
    }
    pool_obs += observed[i];
    pool_exp += expected[i];
    if (pool_exp < min_expected) continue;
    double d = pool_obs - pool_exp;
    r.statistic += d * d / pool_exp;
    ++bins;
    pool_obs = pool_exp = 0.0;
  }
  if (pool_exp > 0.0) {  // only if the expected counts sum to less than min_expected
    double d = pool_obs - pool_exp;
    r.statistic += d * d / pool_exp;
    ++bins;
  }
  r.degrees_of_freedom = bins - 1;
  if (r.degrees_of_freedom < 1) return r;
  boost::math::chi_squared dist(r.degrees_of_freedom);
  r.p_value = boost::math::cdf(boost::math::complement(dist, r.statistic));
  return r;
}

}  // namespace swell::test
