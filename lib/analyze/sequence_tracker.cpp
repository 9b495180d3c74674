#include "sequence_tracker.h"

#include <cmath>

#include "sid_unwrap.h"

namespace edgep4 {


SequenceTracker::SequenceTracker(std::uint64_t nominal_period_ns)
    : period_ns_(nominal_period_ns), seen_(std::make_unique<std::bitset<65536>>()) {}

SidArrival SequenceTracker::observe(std::uint16_t sid, std::uint64_t capture_ns) {
  std::uint64_t extended;
  SidArrival arrival = SidArrival::in_order;
  if (frames_ == 0) {
    first_sid_ = sid;
    extended = kExtendedSidOrigin + sid;
    first_extended_ = highest_extended_ = extended;
    first_ns_ = capture_ns;
    seen_->set(sid);
  } else {
    extended = extend_sid(highest_extended_, sid);
    const auto delta = static_cast<std::int64_t>(extended - highest_extended_);
    if (delta > 0) {
      // Forget SIDs skipped over, so that an old bit from the previous wrap cannot pass for a new arrival.
      for (std::uint64_t e = highest_extended_ + 1; e < extended; ++e) seen_->reset(e % kSidSpace);
      missing_ += static_cast<std::uint64_t>(delta - 1);
      highest_extended_ = extended;
      seen_->set(sid);
    } else if (delta == 0 || seen_->test(sid)) {
      ++duplicates_;
      arrival = SidArrival::duplicate;
    } else if (extended < first_extended_) {
      // Late packet from before the first one seen: the stream starts earlier than we thought.
      arrival = SidArrival::late;
      ++reordered_;
      missing_ += first_extended_ - extended - 1;
      first_extended_ = extended;
      first_sid_ = sid;
      seen_->set(sid);
    } else {
      arrival = SidArrival::late;
      ++reordered_;
      --missing_;
      seen_->set(sid);
    }
  }
  ++frames_;
  if (have_previous_) record_timing(extended, capture_ns);
  have_previous_ = true;
  previous_extended_ = extended;
  previous_ns_ = capture_ns;
  if (capture_ns > last_ns_) last_ns_ = capture_ns;
  return arrival;
}

void SequenceTracker::record_timing(std::uint64_t extended, std::uint64_t capture_ns) {
  // Capture times are epoch nanoseconds (61 bits), finer than a double resolves there (256 ns):
  // the differences are taken in integers, and only the change in transit delay, a small
  // number, becomes a double.
  const auto delta_r = static_cast<std::int64_t>(capture_ns - previous_ns_);
  const auto delta_sids = static_cast<std::int64_t>(extended - previous_extended_);
  const std::int64_t delta_s = delta_sids * static_cast<std::int64_t>(period_ns_);
  interarrival_.record(delta_r > 0 ? static_cast<std::uint64_t>(delta_r) : 0);
  const std::int64_t transit_change = delta_r - delta_s;
  jitter_ns_ += (std::fabs(static_cast<double>(transit_change)) - jitter_ns_) / 16.0;
  // The stream's own period from in-order steps over a few SIDs: a jump (a sender restart, a
  // stray frame with a SID far ahead) says nothing about the rate.
  constexpr std::int64_t kLongestStep = 16;
  if (delta_sids > 0 && delta_sids <= kLongestStep && delta_r > 0) {
    step_ns_ += static_cast<std::uint64_t>(delta_r);
    step_sids_ += static_cast<std::uint64_t>(delta_sids);
  }
  if (const double period = measured_period_ns(); period > 0) {
    const double own_change = static_cast<double>(delta_r) - static_cast<double>(delta_sids) * period;
    own_jitter_ns_ += (std::fabs(own_change) - own_jitter_ns_) / 16.0;
  }
}

double SequenceTracker::measured_period_ns() const {
  return step_sids_ == 0 ? 0 : static_cast<double>(step_ns_) / static_cast<double>(step_sids_);
}

bool SequenceTracker::period_fits() const {
  // A slope over a few SIDs says little: a short stream keeps the nominal period.
  constexpr std::uint64_t kSidsForASlope = 64;
  if (step_sids_ < kSidsForASlope) return true;
  const double measured = measured_period_ns();
  return std::fabs(measured - static_cast<double>(period_ns_)) <= 0.01 * static_cast<double>(period_ns_);
}

}  // namespace edgep4
