#pragma once
// The 16-bit SID as a 64-bit sequence number (RFC 3550 A.1's extended sequence number).
#include <cstdint>

namespace edgep4 {

inline constexpr std::uint64_t kSidSpace = 65536;
// Extended SIDs start here, so that SIDs behind the first one seen never go below zero.
inline constexpr std::uint64_t kExtendedSidOrigin = kSidSpace * 1024;

// The extended SID ending in `sid` nearest to `reference`: up to 32 767 ahead or 32 768 behind.
inline std::uint64_t extend_sid(std::uint64_t reference, std::uint16_t sid) {
  const auto delta = static_cast<std::int16_t>(static_cast<std::uint16_t>(sid - static_cast<std::uint16_t>(reference)));
  return reference + static_cast<std::uint64_t>(static_cast<std::int64_t>(delta));
}

// The extended SID a wrap below `sid` (0 near the origin): what a sliding window keeps.
inline std::uint64_t one_wrap_below(std::uint64_t sid) { return sid > kSidSpace ? sid - kSidSpace : 0; }

// What a SID seen `elapsed_ns` after `reference` is unwrapped against: the reference itself
// while less than half a wrap of periods has passed (exact whatever the stream's rate), else
// the reference advanced one SID per period (a sender keeps its rate through a gap, so after
// 40 s at 1 kHz the SIDs are 40 000 on, which the 16-bit value alone cannot tell).
inline std::uint64_t reference_after(std::uint64_t reference, std::uint64_t elapsed_ns, std::uint64_t period_ns) {
  if (period_ns == 0 || elapsed_ns / period_ns < kSidSpace / 2) return reference;
  return reference + elapsed_ns / period_ns;
}

}  // namespace edgep4
