#include "tremor_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "error.h"
#include "frame.h"
#include "pcap_io.h"
#include "test_support.h"

namespace edgep4 {
namespace {

constexpr double kPi = std::numbers::pi;
using Motion = std::function<std::array<double, 3>(double t)>;  // mm at time t (s)

// A hold-still CSV at `rate_hz`; positions optionally quantised to `quantum_mm` like the
// haptic device, times optionally jittered.
std::string hold_csv(const Motion& motion, double seconds, double rate_hz = 1000, double quantum_mm = 0,
                     double jitter_s = 0, double noise_mm = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-jitter_s, jitter_s);
  std::normal_distribution<double> noise(0.0, noise_mm > 0 ? noise_mm : 1.0);
  std::string csv = "# synthetic hold\ntime_s,x_mm,y_mm,z_mm\n";
  const auto n = static_cast<std::size_t>(std::llround(seconds * rate_hz));
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz + (jitter_s > 0 ? jitter(rng) : 0.0);
    auto p = motion(t);
    if (noise_mm > 0)
      for (auto& v : p) v += noise(rng);
    if (quantum_mm > 0)
      for (auto& v : p) v = std::round(v / quantum_mm) * quantum_mm;
    csv += fmt::format("{:.9f},{:.6f},{:.6f},{:.6f}\n", t, p[0], p[1], p[2]);
  }
  return csv;
}

struct Run {
  HoldRecording rec;
  TremorCalibration result;
};

Run run_csv(const std::string& csv, const TremorCalibrationParams& params = {}) {
  testing::ScratchDir dir;
  testing::write_text(dir / "hold.csv", csv);
  Run r{load_hold_recording(dir / "hold.csv", {}), {}};
  r.result = calibrate_tremor(r.rec, params);
  return r;
}

const TremorCandidate& candidate(const TremorCalibration& r, double mm) {
  for (const auto& c : r.candidates)
    if (std::fabs(c.threshold_mm - mm) < 1e-12) return c;
  throw std::runtime_error(fmt::format("no candidate {}", mm));
}

TEST(TremorCalibration, PureSinusoidIsRecovered) {
  // 10 Hz, 80 um along x: the paper's "amplitude of about 100 um" regime.
  TremorCalibrationParams params;
  params.candidates_mm = {0.05, 0.1, 0.5, 1, 2};
  const auto r = run_csv(hold_csv([](double t) { return std::array<double, 3>{0.080 * std::sin(2 * kPi * 10 * t), 0, 0}; }, 10),
                         params);
  const auto& c = r.result;
  EXPECT_NEAR(r.rec.timing.rate_hz, 1000.0, 1e-6);
  EXPECT_EQ(c.window_samples, 501u);
  EXPECT_EQ(c.analysed_samples, 10000u - 500u);
  EXPECT_NEAR(c.dominant_hz, 10.0, 0.01);
  EXPECT_NEAR(c.amplitude_um, 80.0, 1.6);
  EXPECT_NEAR(c.line_amplitude_um, 80.0, 1.6);
  EXPECT_NEAR(c.axis_amplitude_um[0], 80.0, 1.6);
  EXPECT_LT(c.axis_amplitude_um[1], 0.5);
  EXPECT_NEAR(c.tremor_rms_um, 80.0 / std::sqrt(2.0), 1.0);
  // The L1 excursion is the residual |x - moving average|: 80 um x (1 - H) |sin| with H the
  // 501-sample average's response at 10 Hz, sin(5.01 pi) / (501 sin(0.01 pi)) = -0.002. At
  // 100 samples a period, 2 % of the samples sit on the peaks, so the 99th percentile is the
  // peak itself: 80.16 um. The proposal 2 x 80.16 um = 0.1603 mm rounds up to 17 units.
  const double h = std::sin(kPi * 10 * 501 / 1000.0) / (501 * std::sin(kPi * 10 / 1000.0));
  EXPECT_NEAR(c.excursion_quantile_um, 80.0 * (1 - h), 0.01);
  EXPECT_EQ(c.proposed_units, 17u);
  EXPECT_DOUBLE_EQ(c.proposed_mm, 0.17);
  // Candidates through the model's rule. The switch sees x = round(8 sin) units, -8..8.
  // 0.05 mm = 5 units: forwards at 6, 0, -6, 0, 6 ... four times a period, 100 periods.
  const auto& fine = candidate(c, 0.05);
  EXPECT_GE(fine.forwarded, 397u);
  EXPECT_LE(fine.forwarded, 403u);
  // 0.17 mm (17 units) and above: no two samples differ by more, only the first is sent.
  for (double mm : {0.17, 0.5, 2.0}) {
    EXPECT_EQ(candidate(c, mm).forwarded, 1u) << mm;
    EXPECT_EQ(candidate(c, mm).dropped, 9999u);
    EXPECT_DOUBLE_EQ(candidate(c, mm).reduction_percent, 99.99);
  }
  EXPECT_TRUE(candidate(c, 0.17).proposed);
  EXPECT_FALSE(candidate(c, 0.5).proposed);
  // 0.1 mm = 10 units: the anchor at x = 0 is never left by more than 8.
  EXPECT_EQ(candidate(c, 0.1).forwarded, 1u);
}

TEST(TremorCalibration, TremorUnderDriftQuantisationAndJitter) {
  // 6 Hz, 100 um along (0.6, 0.8, 0), on top of a slow 3 mm postural sway at 0.15 Hz in z
  // and a 1 mm/s drift in x; 20 um sensor noise, positions quantised to the Touch's 55 um
  // (the noise dithers the quantiser, as in a real device), 50 us timing jitter.
  const auto r = run_csv(hold_csv(
      [](double t) {
        const double tremor = 0.100 * std::sin(2 * kPi * 6 * t + 0.3);
        return std::array<double, 3>{0.6 * tremor + 1.0 * t, 0.8 * tremor, 3.0 * std::sin(2 * kPi * 0.15 * t)};
      },
      10, 1000, 0.055, 50e-6, 0.020));
  const auto& c = r.result;
  EXPECT_NEAR(r.rec.timing.rate_hz, 1000.0, 20.0);
  EXPECT_NEAR(c.dominant_hz, 6.0, 0.05);
  EXPECT_NEAR(c.amplitude_um, 100.0, 10.0);
  EXPECT_NEAR(c.axis_amplitude_um[0], 60.0, 8.0);
  EXPECT_NEAR(c.axis_amplitude_um[1], 80.0, 8.0);
  EXPECT_LT(c.axis_amplitude_um[2], 15.0);  // the sway is voluntary, not tremor
  // The tremor's L1 peak-to-peak is 2 x 140 um; noise and quantisation add to the excursion.
  EXPECT_GT(c.proposed_mm, 0.28);
  EXPECT_LT(c.proposed_mm, 0.6);
  // The drift (10 mm in x) and the sway still get through: fewer frames for larger thresholds.
  std::uint64_t last = ~0ull;
  for (const auto& cand : c.candidates) {
    EXPECT_LT(cand.forwarded, last) << cand.threshold_mm;
    EXPECT_GT(cand.forwarded, 1u);
    last = cand.forwarded;
  }
}

TEST(TremorCalibration, DetrendingCorrectionRestoresTheAmplitude) {
  // At 3 Hz a 0.5 s moving average keeps sin(1.5 pi)/(1.5 pi) = -0.21 of the signal, so the
  // residual is 1.21 x the tremor; the estimate divides that back out.
  const auto r = run_csv(hold_csv([](double t) { return std::array<double, 3>{0, 0, 0.050 * std::sin(2 * kPi * 3 * t)}; }, 8));
  EXPECT_NEAR(r.result.dominant_hz, 3.0, 0.02);
  EXPECT_NEAR(r.result.amplitude_um, 50.0, 1.0);
  EXPECT_NEAR(r.result.tremor_rms_um, 1.212 * 50.0 / std::sqrt(2.0), 1.0);  // the residual itself is not corrected
}

TEST(TremorCalibration, PcapInputSkipsOtherFramesAndHonoursTheHeartbeat) {
  testing::ScratchDir dir;
  const auto file = dir / "hold.pcap";
  {
    PcapWriter w(file);
    FrameAddressing a;
    const std::uint64_t t0 = 1668384000ull * 1000000000ull;
    for (int i = 0; i < 5000; ++i) {
      CoordinateMetadata m;
      m.sid = static_cast<std::uint16_t>(i);
      m.tid = 7;
      m.fsr_count = 15;
      m.y = static_cast<std::int16_t>(std::lround(12 * std::sin(2 * kPi * 8 * i / 1000.0)));  // 120 um at 8 Hz
      const std::uint64_t ts = t0 + static_cast<std::uint64_t>(i) * 1000000u;
      w.write(ts, build_edgep4_frame(a, m));
      if (i % 100 == 0) {  // feedback on the same port (another task) and an unrelated UDP frame
        m.tid = 2;
        w.write(ts + 1000, build_edgep4_frame(a, m));
        FrameAddressing other = a;
        other.dst_port = 5000;
        const std::vector<std::uint8_t> payload(10, 0);
        w.write(ts + 2000, build_udp_frame(other, payload));
      }
    }
    w.commit();
  }
  HoldInputOptions in;
  in.task_id = 7;
  const auto rec = load_hold_recording(file, in);
  EXPECT_EQ(rec.format, "pcap");
  EXPECT_EQ(rec.frames_read, 5100u);
  EXPECT_EQ(rec.frames_skipped, 100u);  // the TID 2 frames and the frames on port 5000
  TremorCalibrationParams params;
  params.rule.heartbeat_ms = 100;
  params.candidates_mm = {2.0};
  const auto r = calibrate_tremor(rec, params);
  EXPECT_NEAR(r.dominant_hz, 8.0, 0.02);
  EXPECT_NEAR(r.amplitude_um, 120.0, 3.0);
  // 2 mm is never crossed; the heartbeat forwards every 100 ms: t = 0, 0.1, ..., 4.9 s.
  EXPECT_EQ(candidate(r, 2.0).forwarded, 50u);
}

TEST(TremorCalibration, JsonCarriesTheNumbers) {
  const auto r = run_csv(hold_csv([](double t) { return std::array<double, 3>{0.080 * std::sin(2 * kPi * 10 * t), 0, 0}; }, 4));
  const auto j = tremor_calibration_to_json(r.rec, r.result);
  EXPECT_EQ(j["command"], "calibrate tremor");
  EXPECT_EQ(j["threshold_units"], 17);
  EXPECT_EQ(j["threshold_mm"], 0.17);
  EXPECT_EQ(j["candidates"].size(), 5u);  // 0.1, 0.17, 0.5, 1, 2
  EXPECT_EQ(j["candidates"][1]["proposed"], true);
  EXPECT_NEAR(j["dominant_hz"].get<double>(), 10.0, 0.02);
}

std::string tremor_load_error(const std::string& csv) {
  testing::ScratchDir dir;
  testing::write_text(dir / "hold.csv", csv);
  try {
    calibrate_tremor(load_hold_recording(dir / "hold.csv", {}), {});
  } catch (const InputError& e) {
    std::string m = e.what();
    const std::string prefix = dir.path().string() + "/";
    for (auto p = m.find(prefix); p != std::string::npos; p = m.find(prefix)) m.erase(p, prefix.size());
    return m;
  }
  return "(no error)";
}

TEST(TremorCalibration, BadInputs) {
  const auto still = [](double) { return std::array<double, 3>{0, 0, 0}; };
  EXPECT_EQ(tremor_load_error("time_s,x_mm,z_mm\n0,0,0\n"),
            "hold.csv: line 1: missing column 'y_mm' (columns: time_s, x_mm, z_mm)");
  EXPECT_EQ(tremor_load_error("x,y,z\n0,0,0\n"),
            "hold.csv: line 1: missing time column (one of time, time_s, time_ms, time_us, time_ns, timestamp_ns; "
            "columns: x, y, z)");
  EXPECT_EQ(tremor_load_error("time_s,x,y,z\n0,0,0,0\n0.001,0,zero,0\n"),
            "hold.csv: line 3, column 3 (y): 'zero' is not a number");
  EXPECT_EQ(tremor_load_error("time_s,x,y,z\n0,0,0,0\n0.001,400,0,0\n"),
            "hold.csv: line 3, column 2 (x): field 'x' = 400: does not fit int16 at scale 100 (range -327.68 .. 327.67)");
  EXPECT_EQ(tremor_load_error("time_s,x,y,z\n0,0,0,0\n"),
            "hold.csv: line 2, column 1 (time_s): 1 sample; the sample rate needs at least 2");
  EXPECT_EQ(tremor_load_error("time_s,x,y,z\n0,0,0,0\n0.002,0,0,0\n0.001,0,0,0\n"),
            "hold.csv: line 4, column 1 (time_s): time 0.001 is not after the previous sample's 0.002 (line 3); "
            "times must increase strictly, so the sample rate cannot be inferred");
  EXPECT_EQ(tremor_load_error(hold_csv(still, 2.0)),
            "hold.csv: too few samples: 2000 over 2.00 s; the analysis needs at least 2.5 s (2 s analysed plus the "
            "0.5 s moving-average window)");
  EXPECT_EQ(tremor_load_error(hold_csv(still, 10, 40)),
            "hold.csv: sample rate 40.0 Hz is too low to see tremor up to 20 Hz (needs at least 50 Hz)");
}

}  // namespace
}  // namespace edgep4
