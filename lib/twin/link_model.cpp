#include "link_model.h"

#include <algorithm>
#include <cmath>

namespace edgep4 {

LinkDirection::LinkDirection(const LinkSpec& spec, std::uint64_t seed) : spec_(spec), rng_(seed) {}

std::optional<std::uint64_t> LinkDirection::transmit(std::uint64_t send_ns, std::size_t frame_bytes) {
  // Both draws happen for every frame, lost or not, so a loss rate does not shift the jitter
  // sequence of the frames that arrive.
  const bool lost = rng_.uniform() < spec_.loss;
  double jitter_ns = 0;
  switch (spec_.jitter) {
    case JitterKind::none: break;
    case JitterKind::normal: jitter_ns = rng_.normal(0, spec_.jitter_us * 1e3); break;
    case JitterKind::uniform: jitter_ns = rng_.uniform(-spec_.jitter_us * 1e3, spec_.jitter_us * 1e3); break;
    case JitterKind::exponential: jitter_ns = -std::log1p(-rng_.uniform()) * spec_.jitter_us * 1e3; break;
  }
  const std::uint64_t start = std::max(send_ns, busy_until_ns_);
  if (start - send_ns > kMaxQueueNs) {
    ++queue_drops_;
    return std::nullopt;
  }
  std::uint64_t serialise_ns = 0;
  if (spec_.bandwidth_mbps > 0)
    serialise_ns = static_cast<std::uint64_t>(std::llround(static_cast<double>(frame_bytes + kEthernetOverheadBytes) *
                                                           8e3 / spec_.bandwidth_mbps));
  busy_until_ns_ = start + serialise_ns;
  // Negative jitter shortens the delay, never below zero: nothing arrives before it left.
  const double flight = std::max(0.0, spec_.delay_us * 1e3 + jitter_ns);
  std::uint64_t arrival = busy_until_ns_ + static_cast<std::uint64_t>(std::llround(flight));
  arrival = std::max(arrival, last_arrival_ns_);
  if (lost) return std::nullopt;
  last_arrival_ns_ = arrival;
  return arrival;
}

std::uint64_t link_seed(std::uint64_t seed, std::string_view link, int direction) {
  std::uint64_t h = 1469598103934665603ull ^ seed;  // FNV-1a over the name, then mixed
  for (const char c : link) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  h ^= static_cast<std::uint64_t>(direction + 1) * 0x9e3779b97f4a7c15ull;
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ull;
  return h ^ (h >> 29);
}

}  // namespace edgep4
