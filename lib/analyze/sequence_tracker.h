#pragma once
// Stream health from the 16-bit SID the sender increments per packet: loss, duplicates,
// reordering (all across the 65 536 wrap), and inter-arrival timing.
//
// A SID ahead of the highest seen (within half the SID space) advances the stream; the SIDs
// skipped are counted as missing. A SID behind it is either a duplicate (seen before) or a
// late arrival, which is "reordered" and no longer missing. A 65 536-bit map remembers
// which SIDs arrived, so memory is fixed (8 KiB) however long the stream runs.
//
// Jitter: RFC 3550 section 6.4.1 interarrival jitter, J += (|D| - J) / 16, with
// D = (R_j - R_i) - (S_j - S_i); the sender clock S is SID x the sender's period (it keeps
// a fixed rate), so D is the change in transit delay. Which period: the nominal one (1 kHz
// in the paper, the config's nominal_period_ms) where the stream's own SIDs advance at it,
// within 1 % (or have advanced by fewer than 64), and then D is exact in integer
// nanoseconds; otherwise the stream's own period,
// its SID-to-time slope from its first frame to its highest SID so far. Taken as the nominal
// period, a perfectly periodic 125 Hz stream would report 7 ms of jitter, the 7 ms by which
// its frames are late on a 1 kHz clock. Both are kept as the frames come; the choice is made
// when the report is read.
// Also reported: the plain inter-packet delta (R_j - R_i) distribution.
#include <bitset>
#include <cstdint>
#include <memory>

#include "latency_histogram.h"

namespace edgep4 {

// What one frame's SID was to its stream.
enum class SidArrival {
  in_order,   // the first SID, or ahead of the highest seen
  late,       // behind the highest, not seen before ("reordered")
  duplicate,  // seen before
};

class SequenceTracker {
 public:
  explicit SequenceTracker(std::uint64_t nominal_period_ns = 1000000);

  SidArrival observe(std::uint16_t sid, std::uint64_t capture_ns);

  std::uint64_t frames() const { return frames_; }
  std::uint64_t missing() const { return missing_; }      // SIDs skipped and never arrived late
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t reordered() const { return reordered_; }  // arrived after a higher SID
  // SIDs the sender must have used from the first to the highest seen (wrap-aware).
  std::uint64_t expected() const { return frames_ == 0 ? 0 : highest_extended_ - first_extended_ + 1; }
  std::uint16_t first_sid() const { return first_sid_; }
  std::uint16_t highest_sid() const { return static_cast<std::uint16_t>(highest_extended_); }
  std::uint64_t first_ns() const { return first_ns_; }
  std::uint64_t last_ns() const { return last_ns_; }
  double jitter_ns() const { return period_fits() ? jitter_ns_ : own_jitter_ns_; }
  std::uint64_t nominal_period_ns() const { return period_ns_; }
  // The stream's own period: the time its in-order steps of up to 16 SIDs took over the
  // SIDs they advanced (0 before there is one).
  double measured_period_ns() const;
  // The SIDs advance at the nominal period (within 1 %), or such steps advanced fewer than 64.
  bool period_fits() const;
  const LogLinearHistogram& interarrival_ns() const { return interarrival_; }

 private:
  void record_timing(std::uint64_t extended, std::uint64_t capture_ns);

  std::uint64_t period_ns_;
  std::unique_ptr<std::bitset<65536>> seen_;
  std::uint64_t frames_ = 0, missing_ = 0, duplicates_ = 0, reordered_ = 0;
  std::uint16_t first_sid_ = 0;
  std::uint64_t first_extended_ = 0;    // SID extended with wrap count, as in RFC 3550 A.1
  std::uint64_t highest_extended_ = 0;
  std::uint64_t first_ns_ = 0, last_ns_ = 0;
  bool have_previous_ = false;
  std::uint64_t previous_extended_ = 0;  // of the previous packet in arrival order
  std::uint64_t previous_ns_ = 0;
  std::uint64_t step_ns_ = 0, step_sids_ = 0;  // in-order steps of at most 16 SIDs
  double jitter_ns_ = 0;                  // sender clock = SID x nominal period
  double own_jitter_ns_ = 0;              // sender clock = SID x measured period
  LogLinearHistogram interarrival_;
};

}  // namespace edgep4
