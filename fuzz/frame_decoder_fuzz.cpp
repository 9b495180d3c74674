// libFuzzer target: every byte string must go through the frame decoder, the classifier
// and the residence arithmetic without a crash or undefined behaviour, and a frame the
// decoder accepts must satisfy the layout invariants the analyzer relies on.
// Build and run: docs/analyze.md, "Fuzzing the frame decoder".
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "frame.h"
#include "telemetry_clock.h"
#include "traffic_class.h"
#include "wire_format.h"

using namespace edgep4;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const DecodeOptions kOptions[] = {
      DecodeOptions{{wire::kDefaultUdpPort}, 15},
      DecodeOptions{{wire::kDefaultUdpPort, 18008}, 0},
      DecodeOptions{{wire::kDefaultUdpPort}, wire::kMaxFsrCells},
  };
  static const TelemetryClock kClocks[] = {
      TelemetryClock::defaults_for(ClockFormat::ns), TelemetryClock::defaults_for(ClockFormat::bmv2_us),
      TelemetryClock::defaults_for(ClockFormat::agilio_mac), TelemetryClock::defaults_for(ClockFormat::agilio_me_ticks)};
  static const ClassRules kRules{{{18008, TrafficClass::robot_feedback}}};

  const std::span<const std::uint8_t> frame(data, size);
  for (const auto& options : kOptions) {
    DecodedFrame out;
    if (decode_edgep4_frame(frame, options, out) != FrameStatus::ok) continue;
    const std::size_t payload = wire::coordinate_metadata_bytes(options.fsr_cells) +
                                (out.has_telemetry ? wire::kTelemetryBytes : 0);
    if (out.udp.payload_length != payload || out.udp.payload_offset + payload > size) std::abort();
    if (out.coordinates.fsr_count != options.fsr_cells) std::abort();
    (void)classify_frame(out, kRules);
    if (out.has_telemetry)
      for (const auto& clock : kClocks) (void)clock.residence_ns(out.telemetry.ingress_ts, out.telemetry.egress_ts);
  }
  return 0;
}
