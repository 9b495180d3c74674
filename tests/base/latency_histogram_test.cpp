// Quantile ranks of the log-linear histogram: nearest rank, ceil(q * n), in exact integers.
#include <gtest/gtest.h>

#include "latency_histogram.h"

namespace edgep4 {
namespace {

// n samples in which only rank `rank` has the value 2: ranks below are 1, ranks above 3.
// So the reported quantile is 1, 2 or 3 as its rank is too low, right or too high.
LogLinearHistogram marked_rank(std::uint64_t n, std::uint64_t rank) {
  LogLinearHistogram h;
  for (std::uint64_t r = 1; r <= n; ++r) h.record(r < rank ? 1 : r == rank ? 2 : 3);
  return h;
}

struct RankCase {
  std::uint64_t n;
  std::uint64_t p50, p99, p99_9;  // ceil(q * n), worked out by hand
};

TEST(LatencyHistogramQuantiles, NearestRankIsCeilOfQTimesNAroundAMultipleOfAThousand) {
  const RankCase cases[] = {
      {999, 500, 990, 999},    // 499.5, 989.01, 998.001
      {1000, 500, 990, 999},   // 500, 990, 999 exactly: no rounding up
      {1001, 501, 991, 1000},  // 500.5, 990.99, 999.999
  };
  for (const auto& c : cases) {
    EXPECT_EQ(summarize(marked_rank(c.n, c.p50)).p50, 2u) << c.n;
    EXPECT_EQ(summarize(marked_rank(c.n, c.p99)).p99, 2u) << c.n;
    EXPECT_EQ(summarize(marked_rank(c.n, c.p99_9)).p99_9, 2u) << c.n;
  }
}

// The case: 999 values of 1-3 us and one 1 ms outlier. Rank 999 of 1000 is the
// largest small value, 2 996 ns; reported is its bucket's lower bound, 2 992 ns ([2048, 4096)
// has 16 ns buckets), within the documented q^ <= q < q^ (1 + 1/128).
TEST(LatencyHistogramQuantiles, OneOutlierInAThousandIsNotTheP999) {
  LogLinearHistogram h;
  for (std::uint64_t i = 0; i < 999; ++i) h.record(1000 + 2 * i);  // 1 000, 1 002, ..., 2 996 ns
  h.record(1000000);
  const DistributionSummary s = summarize(h);
  EXPECT_EQ(s.p99_9, 2992u);
  EXPECT_EQ(s.max, 1000000u);
}

TEST(LatencyHistogramQuantiles, RankIsExactForHugeCountsAndClampedAtTheEnds) {
  EXPECT_EQ(nearest_rank(kP99_9, 1000), 999u);
  // 2^62 x 0.999 = 4 611 686 018 427 387 904 - 4 611 686 018 427 387.904 = ...516.096
  EXPECT_EQ(nearest_rank(kP99_9, std::uint64_t{1} << 62), 4607074332408960517u);
  EXPECT_EQ(nearest_rank(Quantile{0, 1}, 10), 1u);
  EXPECT_EQ(nearest_rank(Quantile{1, 1}, 10), 10u);
  EXPECT_EQ(nearest_rank(kP50, 1), 1u);
}

}  // namespace
}  // namespace edgep4
