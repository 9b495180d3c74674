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

}  // namespace edgep4
