#include "loop_matcher.h"

#include <algorithm>
#include <iterator>

#include "sid_unwrap.h"

namespace edgep4 {

namespace {
// Two wraps: in a capture with both kinds, what waits spans one wrap plus the lead of one
// kind over the other, so this size never grows there.
constexpr std::size_t kInitialWaitingSlots = 2 * kSidSpace;
}  // namespace

WaitingBySid::WaitingBySid() : ns_(kInitialWaitingSlots), waiting_(kInitialWaitingSlots) {}

// Invariant: only slots of SIDs in [low_, high_) can be waiting, and that range fits the
// capacity, so no two SIDs in it share a slot.
void WaitingBySid::put(std::uint64_t sid, std::uint64_t ns) {
  if (low_ == high_) low_ = high_ = sid;
  fit(std::min(low_, sid), std::max(high_, sid + 1));
  if (sid < low_) return;  // older than the bound keeps
  ns_[slot(sid)] = ns;
  waiting_[slot(sid)] = true;
}

std::optional<std::uint64_t> WaitingBySid::at(std::uint64_t sid) const {
  if (sid < low_ || sid >= high_ || !waiting_[slot(sid)]) return std::nullopt;
  return ns_[slot(sid)];
}

void WaitingBySid::erase(std::uint64_t sid) {
  if (sid >= low_ && sid < high_) waiting_[slot(sid)] = false;
}

void WaitingBySid::forget_below(std::uint64_t sid) {
  if (sid <= low_) return;
  const std::uint64_t end = std::min(sid, high_);
  for (std::uint64_t s = low_; s < end; ++s) waiting_[slot(s)] = false;
  low_ = end;
}

// Widens the range to [low, high) (low <= low_, high >= high_), doubling the capacity while
// it is too small; beyond LoopMatcher::kMaxWaitingSids the oldest SIDs are forgotten instead.
void WaitingBySid::fit(std::uint64_t low, std::uint64_t high) {
  if (high - low > LoopMatcher::kMaxWaitingSids) {
    low = high - LoopMatcher::kMaxWaitingSids;
    forget_below(low);
    if (low_ == high_) low_ = high_ = low;
  }
  if (high - low > ns_.size()) {
    std::size_t capacity = ns_.size();
    while (capacity < high - low) capacity *= 2;
    std::vector<std::uint64_t> ns(capacity);
    std::vector<bool> waiting(capacity);
    for (std::uint64_t s = low_; s < high_; ++s) {
      ns[s & (capacity - 1)] = ns_[slot(s)];
      waiting[s & (capacity - 1)] = waiting_[slot(s)];
    }
    ns_ = std::move(ns);
    waiting_ = std::move(waiting);
  }
  low_ = std::min(low, low_);
  high_ = high;
}

void SidTimeline::add(std::uint64_t capture_ns, std::uint64_t extended) {
  latest_ = {capture_ns, extended};
  if (count_++ % 1024 == 0) points_.push_back(latest_);
}

std::uint64_t SidTimeline::estimate_at(std::uint64_t capture_ns, std::uint64_t period_ns) const {
  auto after = std::upper_bound(points_.begin(), points_.end(), capture_ns,
                                [](std::uint64_t ns, const Point& p) { return ns < p.ns; });
  Point from = after == points_.begin() ? points_.front() : *std::prev(after);
  if (latest_.ns <= capture_ns && latest_.ns >= from.ns) from = latest_;
  if (period_ns == 0) return from.extended;
  const auto periods = (static_cast<std::int64_t>(capture_ns - from.ns)) / static_cast<std::int64_t>(period_ns);
  const std::int64_t estimate = static_cast<std::int64_t>(from.extended) + periods;
  return estimate < static_cast<std::int64_t>(kSidSpace) ? kSidSpace : static_cast<std::uint64_t>(estimate);
}

std::uint64_t LoopMatcher::unwrap(Kind& kind, const Kind& other, bool dense, std::uint16_t sid, std::uint64_t capture_ns) {
  std::uint64_t reference = kExtendedSidOrigin;
  if (!dense && !other.timeline.empty()) {
    // Corrections are sparse (a clone only on a crooked grip): two may be minutes apart,
    // more than a wrap. Their SIDs are feedback SIDs, so they are placed on the feedback's
    // timeline wherever it is known.
    reference = other.timeline.estimate_at(capture_ns, period_ns_);
  } else if (kind.highest) {
    reference = reference_after(*kind.highest, capture_ns > kind.highest_ns ? capture_ns - kind.highest_ns : 0, period_ns_);
  } else if (!other.timeline.empty()) {
    reference = other.timeline.estimate_at(capture_ns, period_ns_);
  }
  const std::uint64_t extended = extend_sid(reference, sid);
  if (!kind.highest || extended > *kind.highest) {
    kind.highest = extended;
    kind.highest_ns = capture_ns;
  }
  kind.timeline.add(capture_ns, extended);
  return extended;
}

void LoopMatcher::record_match(std::uint64_t delay_ns) {
  ++matched_;
  delay_ns_.record(delay_ns);
}

void LoopMatcher::feedback(std::uint16_t sid, std::uint64_t capture_ns) {
  ++feedback_;
  const std::uint64_t extended = unwrap(feedback_sids_, correction_sids_, true, sid, capture_ns);
  corrections_waiting_.forget_below(one_wrap_below(extended));
  if (auto correction_ns = corrections_waiting_.at(extended); correction_ns && *correction_ns >= capture_ns) {
    corrections_waiting_.erase(extended);
    record_match(*correction_ns - capture_ns);
    return;
  }
  feedback_waiting_.put(extended, capture_ns);
}

void LoopMatcher::correction(std::uint16_t sid, std::uint64_t capture_ns) {
  ++corrections_;
  const std::uint64_t extended = unwrap(correction_sids_, feedback_sids_, false, sid, capture_ns);
  feedback_waiting_.forget_below(one_wrap_below(extended));
  if (auto feedback_ns = feedback_waiting_.at(extended); feedback_ns && *feedback_ns <= capture_ns) {
    feedback_waiting_.erase(extended);
    record_match(capture_ns - *feedback_ns);
    return;
  }
  corrections_waiting_.put(extended, capture_ns);
}

LoopReport LoopMatcher::report() const {
  LoopReport r;
  r.feedback = feedback_;
  r.corrections = corrections_;
  r.matched = matched_;
  r.corrections_without_feedback = corrections_ - matched_;
  r.delay_ns = summarize(delay_ns_);
  return r;
}

}  // namespace edgep4
