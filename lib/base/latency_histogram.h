#pragma once
// Bounded-memory distribution of non-negative integer samples (nanoseconds in practice):
// a log-linear histogram for percentiles plus exact running moments.
//
// Quantiles are nearest rank: the q-quantile of n samples is the rank-th smallest, with
// rank = ceil(q * n) (at least 1), computed exactly in integers from q as a fraction
// (99.9 % is 999/1000; in floating point 0.999 * 1000 is 999.0000000000001, one rank too high).
//
// Error bound: values below 256 have a bucket each (exact). Above, every power of two is
// split into 128 equal buckets, so a bucket [L, L + w) has w <= L / 128. A quantile reports
// the lower bound L of the bucket holding its rank, clamped to the exact min/max: the true
// quantile q satisfies L <= q < L * (1 + 1/128), a relative error below 0.79 %. count, min,
// max, mean and stddev are exact. Memory: 7 424 counters (58 KiB) per histogram, whatever
// the number of samples.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace edgep4 {

// A quantile as an exact fraction of the samples (denominator at most 2^32).
struct Quantile {
  std::uint64_t numerator = 1, denominator = 2;
};
inline constexpr Quantile kP50{1, 2}, kP90{9, 10}, kP99{99, 100}, kP99_9{999, 1000};

// ceil(q * n), at least 1 and at most n (n > 0).
std::uint64_t nearest_rank(Quantile q, std::uint64_t n);

class LogLinearHistogram {
 public:
  static constexpr unsigned kSubBucketBits = 7;
  static constexpr std::uint64_t kExactBelow = std::uint64_t{1} << (kSubBucketBits + 1);  // 256
  static constexpr std::size_t kBuckets = kExactBelow + (64 - (kSubBucketBits + 1)) * (1u << kSubBucketBits);
  static constexpr double kRelativeErrorBound = 1.0 / (1u << kSubBucketBits);

  LogLinearHistogram();
  LogLinearHistogram(const LogLinearHistogram& other);
  LogLinearHistogram& operator=(const LogLinearHistogram& other);
  LogLinearHistogram(LogLinearHistogram&&) noexcept = default;
  LogLinearHistogram& operator=(LogLinearHistogram&&) noexcept = default;

  void record(std::uint64_t value) {
    ++(*counts_)[bucket_of(value)];
    if (count_ == 0 || value < min_) min_ = value;
    if (value > max_) max_ = value;
    ++count_;
    // Welford: numerically stable mean and variance in one pass.
    const double x = static_cast<double>(value);
    const double delta = x - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (x - mean_);
  }
  void merge(const LogLinearHistogram& other);

  std::uint64_t count() const { return count_; }
  std::uint64_t min() const { return min_; }
  std::uint64_t max() const { return max_; }
  double mean() const { return mean_; }
  double stddev() const;  // population standard deviation
  // Nearest rank (see the bound above); 0 when empty.
  std::uint64_t quantile(Quantile q) const;
  // True when every sample is below kExactBelow, so percentiles carry no error at all.
  bool exact() const { return count_ == 0 || max_ < kExactBelow; }

  static std::size_t bucket_of(std::uint64_t value) {
    if (value < kExactBelow) return static_cast<std::size_t>(value);
    const unsigned e = 63u - static_cast<unsigned>(__builtin_clzll(value));  // >= 8
    const std::size_t sub = static_cast<std::size_t>(value >> (e - kSubBucketBits)) & ((1u << kSubBucketBits) - 1);
    return kExactBelow + (e - (kSubBucketBits + 1)) * (std::size_t{1} << kSubBucketBits) + sub;
  }
  static std::uint64_t bucket_lower(std::size_t bucket);
  // Exclusive upper bound; saturates at UINT64_MAX for the last bucket.
  static std::uint64_t bucket_upper(std::size_t bucket);

  struct Bin {
    std::uint64_t lower = 0;  // inclusive
    std::uint64_t upper = 0;  // exclusive
    std::uint64_t count = 0;
  };
  std::vector<Bin> nonempty_bins() const;

 private:
  std::unique_ptr<std::array<std::uint64_t, kBuckets>> counts_;
  std::uint64_t count_ = 0;
  std::uint64_t min_ = 0;
  std::uint64_t max_ = 0;
  double mean_ = 0;
  double m2_ = 0;
};

// The figures every report prints for one distribution (all in the samples' unit).
struct DistributionSummary {
  std::uint64_t count = 0;
  std::uint64_t min = 0, p50 = 0, p90 = 0, p99 = 0, p99_9 = 0, max = 0;
  double mean = 0, stddev = 0;
  bool exact = true;  // percentiles exact (else within LogLinearHistogram::kRelativeErrorBound)
  std::vector<LogLinearHistogram::Bin> bins;
};
DistributionSummary summarize(const LogLinearHistogram& h);

}  // namespace edgep4
