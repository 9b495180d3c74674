// Unit tests of the analyze building blocks: histogram, telemetry clocks, SID tracking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "analyze_config.h"
#include "error.h"
#include "latency_histogram.h"
#include "sequence_tracker.h"
#include "telemetry_clock.h"

using namespace edgep4;

TEST(LatencyHistogram, ValuesBelow256AreExactAndPercentilesAreNearestRank) {
  LogLinearHistogram h;
  for (std::uint64_t v = 1; v <= 200; ++v) h.record(v);
  EXPECT_TRUE(h.exact());
  EXPECT_EQ(h.count(), 200u);
  EXPECT_EQ(h.min(), 1u);
  EXPECT_EQ(h.max(), 200u);
  EXPECT_EQ(h.quantile(kP50), 100u);   // rank 100 of 200
  EXPECT_EQ(h.quantile(kP90), 180u);
  EXPECT_EQ(h.quantile(kP99), 198u);
  EXPECT_EQ(h.quantile(kP99_9), 200u);  // rank ceil(199.8) = 200
  EXPECT_DOUBLE_EQ(h.mean(), 100.5);
  EXPECT_NEAR(h.stddev(), std::sqrt((200.0 * 200.0 - 1) / 12.0), 1e-9);
}

TEST(LatencyHistogram, BucketBoundsAreLogLinear) {
  EXPECT_EQ(LogLinearHistogram::bucket_of(255), 255u);
  EXPECT_EQ(LogLinearHistogram::bucket_of(256), 256u);
  EXPECT_EQ(LogLinearHistogram::bucket_of(257), 256u);  // [256, 258): width 2
  EXPECT_EQ(LogLinearHistogram::bucket_of(258), 257u);
  EXPECT_EQ(LogLinearHistogram::bucket_lower(LogLinearHistogram::bucket_of(1000)), 1000u);  // width 4 in [512, 1024)
  EXPECT_EQ(LogLinearHistogram::bucket_lower(LogLinearHistogram::bucket_of(1001)), 1000u);
  EXPECT_EQ(LogLinearHistogram::bucket_of(~std::uint64_t{0}), LogLinearHistogram::kBuckets - 1);
  for (std::size_t b = 0; b + 1 < LogLinearHistogram::kBuckets; ++b) {
    ASSERT_EQ(LogLinearHistogram::bucket_of(LogLinearHistogram::bucket_lower(b)), b);
    ASSERT_EQ(LogLinearHistogram::bucket_of(LogLinearHistogram::bucket_upper(b) - 1), b);
  }
}

TEST(LatencyHistogram, PercentilesStayWithinTheStatedBoundOfTheExactOnes) {
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> dist(std::log(50000.0), 1.5);  // ~50 us, heavy tail
  LogLinearHistogram h;
  std::vector<std::uint64_t> all;
  for (int i = 0; i < 20000; ++i) {
    auto v = static_cast<std::uint64_t>(dist(rng));
    all.push_back(v);
    h.record(v);
  }
  std::sort(all.begin(), all.end());
  for (Quantile q : {Quantile{1, 100}, kP50, kP90, kP99, kP99_9}) {
    const std::size_t rank = (all.size() * q.numerator + q.denominator - 1) / q.denominator;  // ceil(q n)
    const double exact = static_cast<double>(all[rank - 1]);
    const double got = static_cast<double>(h.quantile(q));
    EXPECT_LE(got, exact) << q.numerator << "/" << q.denominator;
    EXPECT_LT((exact - got) / exact, LogLinearHistogram::kRelativeErrorBound) << q.numerator << "/" << q.denominator;
  }
  EXPECT_FALSE(h.exact());
  EXPECT_EQ(h.max(), all.back());
}

TEST(LatencyHistogram, MergeEqualsRecordingEverythingInOne) {
  LogLinearHistogram a, b, all;
  for (std::uint64_t v = 0; v < 1000; v += 3) (v % 2 ? a : b).record(v * 7), all.record(v * 7);
  a.merge(b);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
  EXPECT_NEAR(a.mean(), all.mean(), 1e-9);
  EXPECT_NEAR(a.stddev(), all.stddev(), 1e-6);
  EXPECT_EQ(a.quantile(kP90), all.quantile(kP90));
}

TEST(TelemetryClock, PlainNanosecondsWithAndWithoutWrap) {
  TelemetryClock c = TelemetryClock::defaults_for(ClockFormat::ns);
  EXPECT_EQ(c.residence_ns(1000, 1340), 340u);
  c.bits = 32;  // a device that stores the low 32 bits of its ns clock
  EXPECT_EQ(c.residence_ns(0xFFFFFF00u, 0x54u), 340u);
  EXPECT_EQ(c.residence_ns(0x1FFFFFF00ull, 0x300000054ull), 340u);  // bits above 32 ignored
}

TEST(TelemetryClock, Bmv2MicrosecondsWrapAt48Bits) {
  TelemetryClock c = TelemetryClock::defaults_for(ClockFormat::bmv2_us);
  EXPECT_EQ(c.bits, 48u);
  EXPECT_EQ(c.residence_ns(10, 13), 3000u);
  EXPECT_EQ(c.residence_ns((std::uint64_t{1} << 48) - 1, 1), 2000u);
}

TEST(TelemetryClock, AgilioMacSecondsAndNanoseconds) {
  TelemetryClock c = TelemetryClock::defaults_for(ClockFormat::agilio_mac);
  auto mac = [](std::uint64_t s, std::uint64_t ns) { return (s << 32) | ns; };
  EXPECT_EQ(c.residence_ns(mac(5, 100), mac(5, 440)), 340u);
  EXPECT_EQ(c.residence_ns(mac(5, 999999900), mac(6, 240)), 340u);          // ns field rolls into seconds
  EXPECT_EQ(c.residence_ns(mac(0xFFFFFFFF, 999999900), mac(0, 240)), 340u);  // seconds field wraps
  EXPECT_EQ(c.residence_ns(mac(7, 0), mac(9, 5)), 2000000005u);
  EXPECT_FALSE(c.residence_ns(mac(5, 1000000000), mac(5, 1000000100)).has_value());  // not a valid ns field
}

TEST(TelemetryClock, AgilioMeTicksAtConfigurableClock) {
  TelemetryClock c = TelemetryClock::defaults_for(ClockFormat::agilio_me_ticks);
  EXPECT_NEAR(c.ns_per_tick(), 25.276, 0.001);
  EXPECT_EQ(c.residence_ns(100, 110), 253u);  // 10 ticks x 16 cycles / 633 MHz = 252.8 ns
  c.bits = 32;
  EXPECT_EQ(c.residence_ns(0xFFFFFFFEu, 12), 354u);  // 14 ticks across the 32-bit wrap
  c.me_clock_mhz = 800;
  EXPECT_EQ(c.residence_ns(0, 10), 200u);
}

TEST(TelemetryClock, ConfigurationIsValidatedWithFieldPaths) {
  auto cfg = parse_analyze_config(R"({"clock": {"format": "agilio_me_ticks", "bits": 40, "me_clock_mhz": 800},
      "captures": {"host2.pcap": {"clock": {"format": "bmv2_us"}}}})", "a.json");
  EXPECT_EQ(cfg.clock.format, ClockFormat::agilio_me_ticks);
  EXPECT_EQ(cfg.clock.bits, 40u);
  EXPECT_EQ(cfg.clock_for("/x/y/host2.pcap").format, ClockFormat::bmv2_us);
  EXPECT_EQ(cfg.clock_for("other.pcap").format, ClockFormat::agilio_me_ticks);
  auto message = [](const std::string& text) {
    try {
      parse_analyze_config(text, "a.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"clock": {"format": "sundial"}})").find("clock.format"), std::string::npos);
  EXPECT_NE(message(R"({"clock": {"format": "ns", "me_clock_mhz": 600}})").find("clock.me_clock_mhz"), std::string::npos);
  EXPECT_NE(message(R"({"clock": {"format": "agilio_mac", "bits": 40}})").find("clock.bits"), std::string::npos);
  EXPECT_NE(message(R"({"port_classes": {"abc": "robot_feedback"}})").find("port_classes.abc"), std::string::npos);
  EXPECT_NE(message(R"({"port_classes": {"18008": "robot"}})").find("unknown class"), std::string::npos);
  EXPECT_NE(message(R"({"udp_port": [1]})").find("udp_port"), std::string::npos);
}

namespace {
void feed(SequenceTracker& t, std::initializer_list<int> sids) {
  std::uint64_t ns = 0;
  for (int s : sids) t.observe(static_cast<std::uint16_t>(s), ns += 1000000);
}
}  // namespace

TEST(SequenceTracker, GapsDuplicatesAndReordering) {
  SequenceTracker t;
  feed(t, {10, 11, 13, 12, 12, 16, 14, 17});
  EXPECT_EQ(t.frames(), 8u);
  EXPECT_EQ(t.expected(), 8u);    // 10..17
  EXPECT_EQ(t.duplicates(), 1u);  // second 12
  EXPECT_EQ(t.reordered(), 2u);   // 12 after 13, 14 after 16
  EXPECT_EQ(t.missing(), 1u);     // 15 never came
  EXPECT_EQ(t.frames() - t.duplicates() + t.missing(), t.expected());
}

TEST(SequenceTracker, SaysHowEachSidArrived) {
  SequenceTracker t;
  EXPECT_EQ(t.observe(10, 1), SidArrival::in_order);
  EXPECT_EQ(t.observe(12, 2), SidArrival::in_order);
  EXPECT_EQ(t.observe(11, 3), SidArrival::late);
  EXPECT_EQ(t.observe(11, 4), SidArrival::duplicate);
  EXPECT_EQ(t.observe(12, 5), SidArrival::duplicate);
  EXPECT_EQ(t.observe(9, 6), SidArrival::late);  // before the first seen
}

TEST(SequenceTracker, WrapsAt65536) {
  SequenceTracker t;
  feed(t, {65533, 65534, 65535, 1, 0, 2, 65535, 4});
  EXPECT_EQ(t.expected(), 8u);  // 65533 .. 4
  EXPECT_EQ(t.reordered(), 1u);  // 0 after 1
  EXPECT_EQ(t.duplicates(), 1u); // the late 65535
  EXPECT_EQ(t.missing(), 1u);    // 3
  EXPECT_EQ(t.highest_sid(), 4u);
}

TEST(SequenceTracker, LongStreamsReuseSidsWithoutCallingThemDuplicates) {
  SequenceTracker t;
  std::uint64_t ns = 0;
  for (int i = 0; i < 200000; ++i) {
    if (i % 1000 == 7) continue;  // a drop every 1000
    t.observe(static_cast<std::uint16_t>(i), ns += 1000000);
  }
  EXPECT_EQ(t.duplicates(), 0u);
  EXPECT_EQ(t.missing(), 200u);
  EXPECT_EQ(t.expected(), 200000u);
}

TEST(SequenceTracker, LateArrivalBeforeTheFirstSeen) {
  SequenceTracker t;
  feed(t, {5, 3, 6});
  EXPECT_EQ(t.expected(), 4u);  // 3..6
  EXPECT_EQ(t.missing(), 1u);   // 4
  EXPECT_EQ(t.reordered(), 1u);
}

TEST(SequenceTracker, Rfc3550JitterIsZeroForAPerfectScheduleAndSeesDelayChanges) {
  SequenceTracker steady;
  for (int i = 0; i < 100; ++i) steady.observe(static_cast<std::uint16_t>(i * 3), 5000 + std::uint64_t(i) * 3000000);
  EXPECT_DOUBLE_EQ(steady.jitter_ns(), 0.0);  // gaps of 3 SIDs arrive 3 periods apart: no transit change
  EXPECT_EQ(steady.interarrival_ns().quantile(kP50), 3000000u);

  SequenceTracker one;
  one.observe(0, 0);
  one.observe(1, 1000000 + 16000);  // transit grew by 16 us: J = 16000 / 16
  EXPECT_DOUBLE_EQ(one.jitter_ns(), 1000.0);
}

// Issue 26: a perfectly periodic 125 Hz stream (a 6x4 array's feedback, captured by dumpcap)
// had 6.997 ms of jitter: every frame 7 ms "late" on the nominal 1 kHz sender clock. Its own
// period is its SID-to-time slope, 8 ms, and a perfect schedule has no jitter on it; one
// frame 16 us late adds 16 us / 16 = 1 us, as it does at the nominal rate.
TEST(SequenceTracker, Rfc3550JitterTakesTheStreamsOwnPeriodWhereTheNominalOneDoesNotFit) {
  SequenceTracker periodic;  // nominal 1 ms
  for (std::uint64_t i = 0; i < 1000; ++i) periodic.observe(static_cast<std::uint16_t>(i), 5000 + i * 8000000);
  EXPECT_FALSE(periodic.period_fits());
  EXPECT_DOUBLE_EQ(periodic.measured_period_ns(), 8000000.0);
  EXPECT_DOUBLE_EQ(periodic.jitter_ns(), 0.0);
  EXPECT_EQ(periodic.interarrival_ns().quantile(kP50), 8000000u);

  SequenceTracker one_late;
  for (std::uint64_t i = 0; i < 1000; ++i) one_late.observe(static_cast<std::uint16_t>(i), i * 8000000);
  one_late.observe(1000, 1000 * 8000000ull + 16000);
  // The slope moves by 16 ns over 1 000 SIDs: D = 16 000 - 16 ns.
  EXPECT_NEAR(one_late.jitter_ns(), (16000.0 - 16.0) / 16.0, 0.01);

  // At 1 kHz the nominal clock stays, exact in integers (the test below), also across a
  // stray frame whose SID is 30 000 ahead (a jump says nothing about the rate).
  SequenceTracker nominal;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    nominal.observe(static_cast<std::uint16_t>(i), 5000 + i * 1000000 + (i % 2) * 3);
    if (i == 500) nominal.observe(30500, 5000 + i * 1000000 + 10);
  }
  EXPECT_TRUE(nominal.period_fits());
  EXPECT_NEAR(nominal.measured_period_ns(), 1000000.0, 1.0);
}

// Capture times are epoch nanoseconds (about 2^60.6), where a double resolves only 256 ns.
TEST(SequenceTracker, Rfc3550JitterIsExactAtEpochTimestamps) {
  constexpr std::uint64_t kEpochNs = 1712345678901234567ull;  // 2024-04-05, not a multiple of 256
  SequenceTracker periodic;
  for (std::uint64_t i = 0; i < 1000; ++i) periodic.observe(static_cast<std::uint16_t>(i), kEpochNs + i * 1000000);
  EXPECT_EQ(periodic.jitter_ns(), 0.0);  // every D = 1 ms - 1 ms = 0

  SequenceTracker one_step;
  one_step.observe(0, kEpochNs);
  one_step.observe(1, kEpochNs + 1000000 + 16000);  // transit grew by 16 us: J = 16000 / 16
  EXPECT_EQ(one_step.jitter_ns(), 1000.0);
  one_step.observe(2, kEpochNs + 2000000 + 16000);  // D = 0: J = 1000 - 1000 / 16
  EXPECT_EQ(one_step.jitter_ns(), 937.5);
}
