#pragma once
// The pose-correction loop at the robot host: each correction is matched with the feedback
// frame of the same SID, over all captures of a run, in the order given.
//
// The 16-bit SID wraps every 65.5 s at 1 kHz, so feedback and corrections are each unwrapped
// to a 64-bit sequence, continuously from one capture to the next (each kind's captures in
// time order). Feedback is unwrapped against its own latest SID, advanced at one SID per
// nominal period over any gap. A correction is placed on the wrap the feedback was on at
// its capture time (its extended SID nearest to the feedback timeline's at that time),
// because corrections are sparse: two of them may be more than half a wrap apart. Where no
// feedback has been read yet (a file of corrections read first), corrections are unwrapped
// like feedback and the first feedback is placed on the corrections' timeline. So a run
// captured as one file, as sent and received files (read in either order), or as
// consecutive parts gives the same matches, also when the first correction comes minutes
// after the first feedback.
//
// Unmatched frames wait by extended SID. A frame more than one wrap behind the latest of the
// other kind can no longer be matched and is forgotten; so in a capture holding both kinds,
// at most about two wraps wait (2 MiB). When one kind comes first in a file of its own, its
// frames all wait for the other file, up to kMaxWaitingSids (then the oldest are forgotten).
#include <cstdint>
#include <optional>
#include <vector>

#include "latency_histogram.h"
#include "report.h"

namespace edgep4 {

// Capture times of unmatched frames by extended SID, over a sliding range of SIDs.
class WaitingBySid {
 public:
  WaitingBySid();
  void put(std::uint64_t sid, std::uint64_t ns);
  std::optional<std::uint64_t> at(std::uint64_t sid) const;
  void erase(std::uint64_t sid);
  void forget_below(std::uint64_t sid);

 private:
  std::size_t slot(std::uint64_t sid) const { return static_cast<std::size_t>(sid & (ns_.size() - 1)); }
  void fit(std::uint64_t low, std::uint64_t high);

  std::vector<std::uint64_t> ns_;  // capacity a power of two, slot = sid mod capacity
  std::vector<bool> waiting_;
  std::uint64_t low_ = 0, high_ = 0;  // the SIDs [low_, high_) may be waiting
};

// Where one kind's extended SIDs were in capture time: a point every 1 024 frames (16 bytes
// per 1 024 frames) and the latest one.
class SidTimeline {
 public:
  void add(std::uint64_t capture_ns, std::uint64_t extended);
  bool empty() const { return count_ == 0; }
  // The extended SID at `capture_ns`, from the nearest earlier point (or the first) at one SID
  // per `period_ns`.
  std::uint64_t estimate_at(std::uint64_t capture_ns, std::uint64_t period_ns) const;

 private:
  struct Point {
    std::uint64_t ns, extended;
  };
  std::vector<Point> points_;
  Point latest_{};
  std::uint64_t count_ = 0;
};

class LoopMatcher {
 public:
  static constexpr std::uint64_t kMaxWaitingSids = std::uint64_t{1} << 21;  // 35 min at 1 kHz, 16 MiB

  explicit LoopMatcher(std::uint64_t nominal_period_ns) : period_ns_(nominal_period_ns) {}
  void feedback(std::uint16_t sid, std::uint64_t capture_ns);
  void correction(std::uint16_t sid, std::uint64_t capture_ns);
  // Counts and the delay distribution (correction capture time - feedback capture time).
  LoopReport report() const;

 private:
  struct Kind {
    std::optional<std::uint64_t> highest;  // extended SID
    std::uint64_t highest_ns = 0;          // when it was captured
    SidTimeline timeline;
  };
  // `dense`: feedback, a frame every period; corrections are placed on the feedback timeline.
  std::uint64_t unwrap(Kind& kind, const Kind& other, bool dense, std::uint16_t sid, std::uint64_t capture_ns);
  void record_match(std::uint64_t delay_ns);

  std::uint64_t period_ns_;
  Kind feedback_sids_, correction_sids_;
  WaitingBySid feedback_waiting_, corrections_waiting_;
  std::uint64_t feedback_ = 0, corrections_ = 0, matched_ = 0;
  LogLinearHistogram delay_ns_;
};

}  // namespace edgep4
