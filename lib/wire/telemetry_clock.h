#pragma once
// What the telemetry timestamps mean. Devices differ, so this is configuration:
//   bmv2_us          BMv2 standard_metadata.*_global_timestamp: microseconds, bit<48>
//   agilio_mac       Netronome MAC-synchronised clock: seconds in bits 63:32, ns in 31:0
//   agilio_me_ticks  Netronome ME timestamp counter: 1 tick = 16 ME cycles (25.28 ns at 633 MHz)
//   ns               plain nanoseconds
//   linux_mono       the eBPF target's bpf_ktime_get_ns(): CLOCK_MONOTONIC nanoseconds of one
//                    host (since its boot, so two hosts' stamps are not comparable)
// A device may carry only the low `bits` bits of its clock; the difference egress - ingress
// is then taken modulo 2^bits, which is right as long as a residence is shorter than one
// wrap period (documented per format in docs/analyze.md).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace edgep4 {

class JsonField;

enum class ClockFormat { bmv2_us, agilio_mac, agilio_me_ticks, ns, linux_mono };
std::string_view clock_format_name(ClockFormat f);
std::optional<ClockFormat> clock_format_from_name(std::string_view s);

struct TelemetryClock {
  ClockFormat format = ClockFormat::ns;
  // Width of the counter the device stores (for agilio_mac: width of the seconds field).
  unsigned bits = 64;
  double me_clock_mhz = 633.0;  // agilio_me_ticks only

  static TelemetryClock defaults_for(ClockFormat f);
  // Nanoseconds from ingress to egress; nullopt when the pair cannot be a residence
  // (agilio_mac with a nanosecond field >= 10^9).
  std::optional<std::uint64_t> residence_ns(std::uint64_t ingress_raw, std::uint64_t egress_raw) const;
  double ns_per_tick() const;  // for counter formats; agilio_mac reports 1
  std::string describe() const;  // one line for reports, e.g. "agilio_me_ticks (32-bit, 633 MHz ME clock, 25.28 ns/tick)"
};

// {"format": "agilio_me_ticks", "bits": 32, "me_clock_mhz": 633}; missing keys keep the
// format's defaults. InputError names the file and field.
TelemetryClock parse_telemetry_clock(const JsonField& field);

}  // namespace edgep4
