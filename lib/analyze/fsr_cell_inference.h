#pragma once
// The FSR cell count of captures analyzed without one in the config. An EdgeP4 payload is
// coordinate_metadata (11 fields + one per cell, 16 bits each), followed by the 24-byte
// telemetry header where a switch added it, so its length tells the count once it is known
// whether telemetry is there: it is where the last 24 bytes read as a telemetry header of
// this version (its flags' top nibble). The default count is kept wherever it reads every
// frame, so a capture the default reads is analyzed as before; otherwise, when both readings
// fit, the telemetry one is taken: a payload whose last cell looks like those flags in every
// frame is not a capture anyone has.
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pcap_io.h"

namespace edgep4 {

// A FrameSource that reads the first frames of another ahead (copies), to look at them
// before the analysis starts, and then yields them as if nothing had happened.
class PrefetchedSource : public FrameSource {
 public:
  // Reads ahead `max_frames` frames, or fewer where they hold `max_bytes`.
  PrefetchedSource(FrameSource& inner, std::size_t max_frames, std::size_t max_bytes);
  bool next(CapturedFrame& frame) override;
  const std::string& name() const override { return inner_.name(); }
  std::uint64_t size_bytes() const override { return inner_.size_bytes(); }

  struct Held {
    std::uint64_t timestamp_ns;
    std::uint32_t original_length;
    std::vector<std::uint8_t> bytes;
  };
  const std::deque<Held>& ahead() const { return ahead_; }

 private:
  FrameSource& inner_;
  std::deque<Held> ahead_;
  std::vector<std::uint8_t> current_;
};

struct FsrCellCount {
  std::optional<unsigned> cells;  // nullopt: no EdgeP4 frame (by UDP port) to tell it
  bool inferred = false;          // other than the default, which does not read them
  std::uint64_t frames = 0;       // the frames looked at
};

// The default where it reads every frame; else the count that reads all but at most 1 %
// of them (a frame fitting two counts prefers its telemetry reading); else an InputError
// naming, per capture, the counts its frames would fit.
FsrCellCount infer_fsr_cells(std::span<const PrefetchedSource* const> captures,
                             const std::vector<std::uint16_t>& udp_ports, unsigned default_cells);

}  // namespace edgep4
