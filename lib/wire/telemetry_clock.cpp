#include "telemetry_clock.h"

#include <fmt/format.h>

#include <cmath>

#include "json_input.h"

namespace edgep4 {

namespace {
constexpr std::uint64_t kNsPerSecond = 1000000000ull;
constexpr unsigned kMeCyclesPerTick = 16;  // NFP ME timestamp counter increments every 16 cycles

std::uint64_t low_bits_mask(unsigned bits) { return bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1; }
}  // namespace

std::string_view clock_format_name(ClockFormat f) {
  switch (f) {
    case ClockFormat::bmv2_us: return "bmv2_us";
    case ClockFormat::agilio_mac: return "agilio_mac";
    case ClockFormat::agilio_me_ticks: return "agilio_me_ticks";
    case ClockFormat::ns: return "ns";
    case ClockFormat::linux_mono: return "linux_mono";
  }
  return "unknown";
}

std::optional<ClockFormat> clock_format_from_name(std::string_view s) {
  for (ClockFormat f : {ClockFormat::bmv2_us, ClockFormat::agilio_mac, ClockFormat::agilio_me_ticks, ClockFormat::ns,
                        ClockFormat::linux_mono})
    if (clock_format_name(f) == s) return f;
  return std::nullopt;
}

TelemetryClock TelemetryClock::defaults_for(ClockFormat f) {
  TelemetryClock c;
  c.format = f;
  switch (f) {
    case ClockFormat::bmv2_us: c.bits = 48; break;      // v1model declares the global timestamps bit<48>
    case ClockFormat::agilio_mac: c.bits = 32; break;   // the seconds field, bits 63:32
    case ClockFormat::agilio_me_ticks: c.bits = 64; break;
    case ClockFormat::ns:
    case ClockFormat::linux_mono: c.bits = 64; break;
  }
  return c;
}

double TelemetryClock::ns_per_tick() const {
  switch (format) {
    case ClockFormat::bmv2_us: return 1000.0;
    case ClockFormat::agilio_me_ticks: return kMeCyclesPerTick * 1000.0 / me_clock_mhz;
    case ClockFormat::agilio_mac:
    case ClockFormat::ns:
    case ClockFormat::linux_mono: return 1.0;
  }
  return 1.0;
}

std::optional<std::uint64_t> TelemetryClock::residence_ns(std::uint64_t ingress, std::uint64_t egress) const {
  if (format == ClockFormat::agilio_mac) {
    const std::uint64_t in_ns = ingress & 0xFFFFFFFFull, out_ns = egress & 0xFFFFFFFFull;
    if (in_ns >= kNsPerSecond || out_ns >= kNsPerSecond) return std::nullopt;
    const std::uint64_t mask = low_bits_mask(bits);
    // Seconds difference modulo the seconds field's width, then borrow from it for the ns part.
    std::uint64_t seconds = ((egress >> 32) - (ingress >> 32)) & mask;
    if (out_ns < in_ns) {
      seconds = (seconds - 1) & mask;
      return seconds * kNsPerSecond + (out_ns + kNsPerSecond - in_ns);
    }
    return seconds * kNsPerSecond + (out_ns - in_ns);
  }
  const std::uint64_t ticks = (egress - ingress) & low_bits_mask(bits);
  switch (format) {
    case ClockFormat::bmv2_us: return ticks * 1000ull;
    case ClockFormat::agilio_me_ticks:
      // ticks * 16 cycles / f_ME, rounded to the nearest nanosecond.
      return static_cast<std::uint64_t>(std::llround(static_cast<double>(ticks) * ns_per_tick()));
    default: return ticks;
  }
}

std::string TelemetryClock::describe() const {
  switch (format) {
    case ClockFormat::bmv2_us: return fmt::format("bmv2_us ({}-bit microsecond counter)", bits);
    case ClockFormat::agilio_mac: return fmt::format("agilio_mac (seconds 63:32 as {}-bit, nanoseconds 31:0)", bits);
    case ClockFormat::agilio_me_ticks:
      return fmt::format("agilio_me_ticks ({}-bit, {:g} MHz ME clock, {:.2f} ns/tick)", bits, me_clock_mhz, ns_per_tick());
    case ClockFormat::ns: return fmt::format("ns ({}-bit nanosecond counter)", bits);
    case ClockFormat::linux_mono: return fmt::format("linux_mono (CLOCK_MONOTONIC nanoseconds, {}-bit)", bits);
  }
  return "unknown";
}

TelemetryClock parse_telemetry_clock(const JsonField& field) {
  field.expect_only_keys({"format", "bits", "me_clock_mhz"});
  const JsonField f = field.at("format");
  const std::string name = f.as_string();
  auto format = clock_format_from_name(name);
  if (!format) f.fail("unknown clock format (expected bmv2_us, agilio_mac, agilio_me_ticks, ns or linux_mono)");
  TelemetryClock c = TelemetryClock::defaults_for(*format);
  const unsigned max_bits = *format == ClockFormat::agilio_mac ? 32 : 64;
  c.bits = static_cast<unsigned>(field.get_int("bits", c.bits, 1, max_bits));
  if (auto mhz = field.find("me_clock_mhz")) {
    if (*format != ClockFormat::agilio_me_ticks) mhz->fail("only applies to format agilio_me_ticks");
    c.me_clock_mhz = mhz->as_positive_double();
  }
  return c;
}

}  // namespace edgep4
