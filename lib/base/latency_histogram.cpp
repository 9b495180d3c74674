#include "latency_histogram.h"

#include <cmath>
#include <limits>

namespace edgep4 {

LogLinearHistogram::LogLinearHistogram() : counts_(std::make_unique<std::array<std::uint64_t, kBuckets>>()) {}

LogLinearHistogram::LogLinearHistogram(const LogLinearHistogram& o)
    : counts_(std::make_unique<std::array<std::uint64_t, kBuckets>>(*o.counts_)),
      count_(o.count_), min_(o.min_), max_(o.max_), mean_(o.mean_), m2_(o.m2_) {}

LogLinearHistogram& LogLinearHistogram::operator=(const LogLinearHistogram& o) {
  if (this != &o) *this = LogLinearHistogram(o);
  return *this;
}

void LogLinearHistogram::merge(const LogLinearHistogram& o) {
  if (o.count_ == 0) return;
  for (std::size_t i = 0; i < kBuckets; ++i) (*counts_)[i] += (*o.counts_)[i];
  if (count_ == 0) {
    min_ = o.min_;
    max_ = o.max_;
    mean_ = o.mean_;
    m2_ = o.m2_;
    count_ = o.count_;
    return;
  }
  if (o.min_ < min_) min_ = o.min_;
  if (o.max_ > max_) max_ = o.max_;
  // Chan et al.: combine two Welford states.
  const double na = static_cast<double>(count_), nb = static_cast<double>(o.count_);
  const double delta = o.mean_ - mean_;
  mean_ += delta * nb / (na + nb);
  m2_ += o.m2_ + delta * delta * na * nb / (na + nb);
  count_ += o.count_;
}

double LogLinearHistogram::stddev() const {
  return count_ == 0 ? 0.0 : std::sqrt(m2_ / static_cast<double>(count_));
}

std::uint64_t LogLinearHistogram::bucket_lower(std::size_t b) {
  if (b < kExactBelow) return b;
  const std::size_t rel = b - kExactBelow;
  const unsigned e = static_cast<unsigned>(rel >> kSubBucketBits) + kSubBucketBits + 1;
  const std::uint64_t sub = rel & ((1u << kSubBucketBits) - 1);
  return ((std::uint64_t{1} << kSubBucketBits) + sub) << (e - kSubBucketBits);
}

std::uint64_t LogLinearHistogram::bucket_upper(std::size_t b) {
  if (b + 1 >= kBuckets) return std::numeric_limits<std::uint64_t>::max();
  return bucket_lower(b + 1);
}

std::uint64_t nearest_rank(Quantile q, std::uint64_t n) {
  if (q.numerator >= q.denominator) return n;
  // n * numerator could overflow; split n into whole denominators and a remainder, whose
  // product with the numerator stays below denominator^2 (denominators are small).
  const std::uint64_t whole = n / q.denominator, remainder = n % q.denominator;
  const std::uint64_t rank = whole * q.numerator + (remainder * q.numerator + q.denominator - 1) / q.denominator;
  return rank < 1 ? 1 : rank;
}

std::uint64_t LogLinearHistogram::quantile(Quantile q) const {
  if (count_ == 0) return 0;
  const std::uint64_t rank = nearest_rank(q, count_);
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += (*counts_)[b];
    if (seen >= rank) {
      const std::uint64_t v = bucket_lower(b);
      return v < min_ ? min_ : (v > max_ ? max_ : v);
    }
  }
  return max_;
}

std::vector<LogLinearHistogram::Bin> LogLinearHistogram::nonempty_bins() const {
  std::vector<Bin> bins;
  for (std::size_t b = 0; b < kBuckets; ++b)
    if ((*counts_)[b] != 0) bins.push_back({bucket_lower(b), bucket_upper(b), (*counts_)[b]});
  return bins;
}

DistributionSummary summarize(const LogLinearHistogram& h) {
  DistributionSummary s;
  s.count = h.count();
  s.exact = h.exact();
  if (s.count == 0) return s;
  s.min = h.min();
  s.max = h.max();
  s.p50 = h.quantile(kP50);
  s.p90 = h.quantile(kP90);
  s.p99 = h.quantile(kP99);
  s.p99_9 = h.quantile(kP99_9);
  s.mean = h.mean();
  s.stddev = h.stddev();
  s.bins = h.nonempty_bins();
  return s;
}

}  // namespace edgep4
