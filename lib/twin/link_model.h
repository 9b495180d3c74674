#pragma once
// One direction of a twin link: a FIFO cable. A frame waits while the previous one is still
// being serialised (bandwidth), then arrives after the one-way delay plus a jitter draw; a
// link never reorders (an arrival is never earlier than the one before it). Loss is drawn
// per frame. The queue is drop-tail: a frame that would wait more than kMaxQueueNs behind the
// frames before it is dropped (counted), so a link slower than its traffic loses frames as a
// real one does instead of holding every frame of the run. Deterministic for a seed.
#include <cstdint>
#include <optional>

#include "portable_random.h"
#include "topology.h"

namespace edgep4 {

// Preamble + start delimiter (8), FCS (4) and the inter-frame gap (12) on top of the captured bytes.
inline constexpr std::uint64_t kEthernetOverheadBytes = 24;
inline constexpr std::uint64_t kMaxQueueNs = 1'000'000'000;

class LinkDirection {
 public:
  LinkDirection(const LinkSpec& spec, std::uint64_t seed);
  // Arrival time at the far end, or nullopt when the frame is lost.
  std::optional<std::uint64_t> transmit(std::uint64_t send_ns, std::size_t frame_bytes);
  const LinkSpec& spec() const { return spec_; }
  std::uint64_t queue_drops() const { return queue_drops_; }

 private:
  LinkSpec spec_;
  PortableRandom rng_;
  std::uint64_t busy_until_ns_ = 0;
  std::uint64_t last_arrival_ns_ = 0;
  std::uint64_t queue_drops_ = 0;
};

// A seed per (run seed, link, direction): links draw independently and adding a link does not
// change another's draws.
std::uint64_t link_seed(std::uint64_t seed, std::string_view link, int direction);

}  // namespace edgep4
