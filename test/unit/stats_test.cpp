// Quantiles in bounded memory (zenith/stats/log_histogram.hpp) against exact ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "zenith/stats/log_histogram.hpp"

namespace zenith::stats {
namespace {

TEST(LogHistogram, QuantilesWithinOnePercentOfTheExactOnes) {
  std::mt19937 random(7);
  std::lognormal_distribution<double> error_m(std::log(3e-4), 1.0);  // like pose errors
  LogHistogram histogram;
  std::vector<double> all;
  for (int i = 0; i < 200000; ++i) {
    const double e = error_m(random);
    histogram.Add(e);
    all.push_back(e);
  }
  histogram.Add(NAN);  // ignored
  EXPECT_EQ(histogram.count(), all.size());
  std::sort(all.begin(), all.end());
  for (double q : {0.0, 0.01, 0.5, 0.95, 0.99, 1.0}) {
    const double exact = all[static_cast<std::size_t>(q * (all.size() - 1))];
    EXPECT_NEAR(histogram.Quantile(q), exact, 0.01 * exact) << "q " << q;
  }
  EXPECT_EQ(histogram.max(), all.back());
  EXPECT_TRUE(std::isnan(LogHistogram().Quantile(0.5)));
  LogHistogram tiny;  // values at or below the lowest bin, and one
  tiny.Add(0.0);
  tiny.Add(5.0);
  EXPECT_DOUBLE_EQ(tiny.Quantile(0.0), 1e-7);
  EXPECT_DOUBLE_EQ(tiny.Quantile(1.0), 5.0);
}

}  // namespace
}  // namespace zenith::stats
