#include "synth.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "output_file.h"
#include "path_roles.h"
#include "error.h"
#include "pcap_io.h"

namespace edgep4 {
namespace fs = std::filesystem;
using std::numbers::pi;

std::string_view operator_task_name(OperatorTask t) {
  switch (t) {
    case OperatorTask::spiral: return "spiral";
    case OperatorTask::line: return "line";
    case OperatorTask::hold: return "hold";
  }
  return "spiral";
}

std::optional<OperatorTask> operator_task_from_name(std::string_view s) {
  for (auto t : {OperatorTask::spiral, OperatorTask::line, OperatorTask::hold})
    if (operator_task_name(t) == s) return t;
  return std::nullopt;
}

double default_task_seconds(OperatorTask t) {
  switch (t) {
    case OperatorTask::spiral: return 15;
    case OperatorTask::line: return 5;
    case OperatorTask::hold: return 10;
  }
  return 15;
}

std::string_view grip_case_name(GripCase c) {
  switch (c) {
    case GripCase::tilted: return "tilted";
    case GripCase::correct: return "correct";
    case GripCase::empty: return "empty";
  }
  return "tilted";
}

std::optional<GripCase> grip_case_from_name(std::string_view s) {
  for (auto c : {GripCase::tilted, GripCase::correct, GripCase::empty})
    if (grip_case_name(c) == s) return c;
  return std::nullopt;
}

namespace {

[[noreturn]] void bad_option(std::string_view option, double value, std::string_view why) {
  throw InputError(fmt::format("option {} = {}: {}", option, value, why));
}

std::uint64_t frame_count_for(double seconds, double rate_hz) {
  return static_cast<std::uint64_t>(std::llround(seconds * rate_hz));
}

// Sender timing: nominal period plus Gaussian jitter, clipped so frames never reorder.
std::uint64_t jittered_time(std::uint64_t start_ns, std::uint64_t index, double rate_hz, double jitter_us,
                            PortableRandom& rng) {
  const double period_ns = 1e9 / rate_hz;
  const double jitter = std::clamp(rng.normal(0, jitter_us * 1e3), -0.4 * period_ns, 0.4 * period_ns);
  const double t = static_cast<double>(index) * period_ns + jitter;
  return start_ns + static_cast<std::uint64_t>(std::llround(std::max(0.0, t)));
}

std::array<double, 3> random_direction(PortableRandom& rng) {
  for (;;) {
    std::array<double, 3> v{rng.normal(), rng.normal(), rng.normal()};
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 1e-9) return {v[0] / n, v[1] / n, v[2] / n};
  }
}

// Minimum-jerk profile (Flash & Hogan 1985): position fraction at normalised time tau.
double minimum_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

// Motion shapes of the three tasks (device frame, mm). Rest at both ends of the trace:
// the pen is put down and lifted.
constexpr double kRestSeconds = 0.3;
constexpr double kSpiralStartRadiusMm = 3;
constexpr double kSpiralEndRadiusMm = 38;
constexpr double kSpiralTurns = 4;
constexpr std::array<double, 3> kLineStartMm{-60, -5, 0};
constexpr std::array<double, 3> kLineEndMm{60, 5, 0};

// Tremor: three oscillators whose amplitudes share the peak (weights sum to 1).
constexpr std::array<double, 3> kTremorWeights{0.55, 0.30, 0.15};
constexpr double kTremorMinHz = 8, kTremorMaxHz = 12;
constexpr double kTremorHzSigma = 0.4;       // stationary spread of each frequency's drift
constexpr double kTremorHzTau = 3.0;         // seconds, correlation time of the frequency drift
constexpr double kTremorWaxDepth = 0.25;     // amplitude waxes and wanes by +-25 %
constexpr double kTremorWaxHz = 0.15;
constexpr double kDriftTau = 1.0;            // seconds, correlation time of the drift velocity

}  // namespace

OperatorTrace::OperatorTrace(const OperatorTraceOptions& options) : o_(options), rng_(options.seed) {
  if (!(o_.seconds > 0) || o_.seconds > 86400) bad_option("--seconds", o_.seconds, "must be in (0, 86400]");
  if (!(o_.rate_hz >= 1) || o_.rate_hz > 100000) bad_option("--rate", o_.rate_hz, "must be in [1, 100000]");
  if (!(o_.update_hz > 0) || o_.update_hz > o_.rate_hz)
    bad_option("--update-hz", o_.update_hz, "must be in (0, rate]");
  if (!(o_.tremor_um >= 0) || o_.tremor_um > 5000) bad_option("--tremor-um", o_.tremor_um, "must be in [0, 5000]");
  if (!(o_.quantum_mm >= 0) || o_.quantum_mm > 10) bad_option("--quantum-mm", o_.quantum_mm, "must be in [0, 10]");
  if (!(o_.drift_mm_per_s >= 0) || o_.drift_mm_per_s > 100)
    bad_option("--drift", o_.drift_mm_per_s, "must be in [0, 100]");
  if (!(o_.jitter_us >= 0) || o_.jitter_us > 1e6) bad_option("--jitter-us", o_.jitter_us, "must be in [0, 1e6]");
  if (o_.fsr_cells > wire::kMaxFsrCells) bad_option("fsr cells", o_.fsr_cells, "too many");
  for (const auto& [from, to] : o_.presses)
    if (!(from >= 0) || !(to > from)) bad_option("--press", from, "needs 0 <= START < END");
  frames_ = frame_count_for(o_.seconds, o_.rate_hz);
  if (frames_ == 0) bad_option("--seconds", o_.seconds, "gives no frame at this rate");

  if (o_.task == OperatorTask::spiral) {
    // Archimedean spiral r = r0 + b*theta. Drawing speed follows the two-thirds power law
    // (Lacquaniti, Terzuolo & Viviani 1983): v ~ curvature^(-1/3); a spiral's curvature
    // is ~1/r, so v ~ r^(1/3): slow in the tight centre, faster outside. Tabulate theta
    // against normalised time by integrating dt = ds / v.
    constexpr int kSteps = 20000;
    const double theta_end = 2 * pi * kSpiralTurns;
    const double b = (kSpiralEndRadiusMm - kSpiralStartRadiusMm) / theta_end;
    std::vector<double> time(kSteps + 1, 0.0);
    for (int i = 1; i <= kSteps; ++i) {
      const double th = theta_end * (i - 0.5) / kSteps;
      const double r = kSpiralStartRadiusMm + b * th;
      const double ds = std::sqrt(r * r + b * b) * theta_end / kSteps;
      time[i] = time[i - 1] + ds / std::cbrt(r);
    }
    // Invert: theta at kSteps+1 evenly spaced normalised times.
    theta_of_time_.resize(kSteps + 1);
    int j = 0;
    for (int i = 0; i <= kSteps; ++i) {
      const double target = time[kSteps] * i / kSteps;
      while (j < kSteps && time[j + 1] < target) ++j;
      const double span = time[std::min(j + 1, kSteps)] - time[j];
      const double frac = span > 0 ? (target - time[j]) / span : 0;
      theta_of_time_[i] = theta_end * (j + std::clamp(frac, 0.0, 1.0)) / kSteps;
    }
  }

  // Physiological tremor (docs/synth.md): a few oscillators in 8-12 Hz, each along its own
  // direction, frequency drifting slowly, amplitude waxing and waning.
  const double amplitude_mm = o_.tremor_um / 1000.0;
  for (double w : kTremorWeights) {
    Oscillator osc;
    osc.direction = random_direction(rng_);
    osc.amplitude_mm = amplitude_mm * w / (1 + kTremorWaxDepth);
    osc.center_hz = rng_.uniform(kTremorMinHz + 0.5, kTremorMaxHz - 0.5);
    osc.hz = osc.center_hz;
    osc.phase = rng_.uniform(0, 2 * pi);
    osc.wax_phase = rng_.uniform(0, 2 * pi);
    tremor_.push_back(osc);
  }
  const double v_sigma = o_.drift_mm_per_s / std::sqrt(3.0);  // per axis, so the 3-D RMS speed is drift
  for (auto& v : drift_vel_) v = rng_.normal(0, v_sigma);
}

std::array<double, 3> OperatorTrace::intended_mm(double t) const {
  const double motion = o_.seconds - 2 * kRestSeconds;
  const double tau = motion > 0 ? std::clamp((t - kRestSeconds) / motion, 0.0, 1.0) : 0.0;
  switch (o_.task) {
    case OperatorTask::spiral: {
      const double pos = tau * static_cast<double>(theta_of_time_.size() - 1);
      const auto i = static_cast<std::size_t>(pos);
      const double frac = pos - static_cast<double>(i);
      const double th = i + 1 < theta_of_time_.size()
                            ? theta_of_time_[i] + frac * (theta_of_time_[i + 1] - theta_of_time_[i])
                            : theta_of_time_.back();
      const double theta_end = 2 * pi * kSpiralTurns;
      const double r = kSpiralStartRadiusMm + (kSpiralEndRadiusMm - kSpiralStartRadiusMm) * th / theta_end;
      return {r * std::cos(th), r * std::sin(th), 0};
    }
    case OperatorTask::line: {
      const double s = minimum_jerk(tau);
      return {kLineStartMm[0] + s * (kLineEndMm[0] - kLineStartMm[0]),
              kLineStartMm[1] + s * (kLineEndMm[1] - kLineStartMm[1]),
              kLineStartMm[2] + s * (kLineEndMm[2] - kLineStartMm[2])};
    }
    case OperatorTask::hold: return {0, 0, 0};
  }
  return {0, 0, 0};
}

std::array<double, 3> OperatorTrace::tremor_mm(double dt) {
  std::array<double, 3> sum{0, 0, 0};
  const double hz_decay = dt / kTremorHzTau;
  const double hz_noise = kTremorHzSigma * std::sqrt(2 * hz_decay);
  for (Oscillator& osc : tremor_) {
    // Ornstein-Uhlenbeck drift of the frequency around its centre, kept in band.
    osc.hz += -(osc.hz - osc.center_hz) * hz_decay + hz_noise * rng_.normal();
    osc.hz = std::clamp(osc.hz, kTremorMinHz, kTremorMaxHz);
    osc.phase = std::fmod(osc.phase + 2 * pi * osc.hz * dt, 2 * pi);
    osc.wax_phase = std::fmod(osc.wax_phase + 2 * pi * kTremorWaxHz * dt, 2 * pi);
    const double a = osc.amplitude_mm * (1 + kTremorWaxDepth * std::sin(osc.wax_phase)) * std::sin(osc.phase);
    for (int k = 0; k < 3; ++k) sum[k] += a * osc.direction[k];
  }
  return sum;
}

bool OperatorTrace::next(SynthFrame& out) {
  if (index_ >= frames_) return false;
  const std::uint64_t i = index_++;
  out.timestamp_ns = jittered_time(o_.start_ns, i, o_.rate_hz, o_.jitter_us, rng_);
  const double t = static_cast<double>(i) / o_.rate_hz;
  const double dt = t - last_t_;
  last_t_ = t;

  // Postural drift: integrated Ornstein-Uhlenbeck velocity (slow wander of the hand).
  const double v_sigma = o_.drift_mm_per_s / std::sqrt(3.0);
  const double decay = dt / kDriftTau;
  for (int k = 0; k < 3; ++k) {
    drift_vel_[k] += -drift_vel_[k] * decay + v_sigma * std::sqrt(2 * decay) * rng_.normal();
    drift_pos_[k] += drift_vel_[k] * dt;
  }
  const auto tremor = tremor_mm(dt);
  const auto intended = intended_mm(t);

  if (i == 0 || t + 1e-12 >= next_update_s_) {
    next_update_s_ += 1.0 / o_.update_hz;
    static constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      double p = intended[k] + drift_pos_[k] + tremor[k];
      if (o_.quantum_mm > 0) p = std::round(p / o_.quantum_mm) * o_.quantum_mm;  // encoder resolution
      held_[k] = position_to_fixed(p, o_.scales, kAxes[k], fmt::format("synth frame {}", i + 1));
    }
  }

  CoordinateMetadata& m = out.m;
  m = CoordinateMetadata{};
  m.sid = static_cast<std::uint16_t>(i);  // wraps at 65536 like the host's counter
  m.tid = o_.tid;
  m.x = held_[0];
  m.y = held_[1];
  m.z = held_[2];
  m.qw = quaternion_to_fixed(1.0, o_.scales, "qw", "synth");
  for (const auto& [from, to] : o_.presses)
    if (t >= from && t < to) m.b1 = 1;
  m.fsr_count = static_cast<std::uint16_t>(o_.fsr_cells);
  return true;
}

// ---------------------------------------------------------------------------------------
GripTrace::GripTrace(const GripTraceOptions& options) : o_(options), rng_(options.seed) {
  if (!(o_.seconds > 0) || o_.seconds > 86400) bad_option("--seconds", o_.seconds, "must be in (0, 86400]");
  if (!(o_.rate_hz >= 1) || o_.rate_hz > 100000) bad_option("--rate", o_.rate_hz, "must be in [1, 100000]");
  if (!(o_.open_seconds >= 0) || o_.open_seconds > o_.seconds)
    bad_option("--open-seconds", o_.open_seconds, "must be in [0, seconds]");
  if (!std::isfinite(o_.angle_deg) || std::fabs(o_.angle_deg) > 90)
    bad_option("--angle", o_.angle_deg, "must be in [-90, 90] degrees");
  if (!std::isfinite(o_.offset_mm) || std::fabs(o_.offset_mm) > 1000)
    bad_option("--offset", o_.offset_mm, "must be in [-1000, 1000] mm");
  if (o_.geometry.cells() > wire::kMaxFsrCells) bad_option("geometry cells", o_.geometry.cells(), "too many");
  frames_ = frame_count_for(o_.seconds, o_.rate_hz);
  if (frames_ == 0) bad_option("--seconds", o_.seconds, "gives no frame at this rate");
  gain_ = fsr_gains(o_.geometry.cells(), rng_);
  const auto& s = o_.geometry.scales;
  static constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};
  for (int k = 0; k < 3; ++k) position_[k] = position_to_fixed(o_.robot_position_mm[k], s, kAxes[k], "synth grip");
  const Quaternion& q = o_.geometry.reference_orientation;
  quaternion_ = {quaternion_to_fixed(q.x, s, "qx", "synth grip"), quaternion_to_fixed(q.y, s, "qy", "synth grip"),
                 quaternion_to_fixed(q.z, s, "qz", "synth grip"), quaternion_to_fixed(q.w, s, "qw", "synth grip")};
}

ToolAxis tool_axis(const GripTraceOptions& o) {
  const Geometry& g = o.geometry;
  const double angle = o.grip_case == GripCase::tilted ? o.angle_deg * pi / 180 : 0.0;
  const double offset = o.grip_case == GripCase::tilted ? o.offset_mm : 0.0;
  // The tool axis passes through the base column at the array's middle row, at `angle`
  // from the column axis (the direction of increasing row), shifted by `offset` along rows.
  return ToolAxis{g.col_of(g.base_cell) * g.gap_x_mm + offset, (g.rows - 1) * g.gap_y_mm / 2, std::sin(angle),
                  std::cos(angle)};
}

double ToolAxis::distance_mm(double px, double py) const { return std::fabs((px - x) * uy - (py - y) * ux); }

double contact_coverage(const GripTraceOptions& o, unsigned cell) {
  const Geometry& g = o.geometry;
  if (o.grip_case == GripCase::empty) return 1.0;  // the fingertips press on each other
  const double distance = tool_axis(o).distance_mm(g.col_of(cell) * g.gap_x_mm, g.row_of(cell) * g.gap_y_mm);
  // Linear ramp while the tool's edge crosses the cell's active disc.
  const double half = o.tool_width_mm / 2;
  return std::clamp((half + o.cell_radius_mm - distance) / (2 * o.cell_radius_mm), 0.0, 1.0);
}

std::uint16_t fsr_reading(const GripTraceOptions& o, double gain, double cover, PortableRandom& rng) {
  constexpr double kAdcMax = 1023;  // 10-bit ADC (Arduino Mega 2560)
  // Unloaded FSRs read a few counts (the paper's Table 2 shows 0..20).
  double reading = std::fabs(rng.normal(0, 6));
  if (cover > 0) reading += o.pressed_counts * gain * cover + rng.normal(0, 12);
  return static_cast<std::uint16_t>(std::clamp(std::round(reading), 0.0, kAdcMax));
}

std::vector<double> fsr_gains(unsigned cells, PortableRandom& rng) {
  // FSR part-to-part sensitivity varies by a few percent; a fixed gain per cell, drawn once,
  // keeps one array consistent across frames.
  std::vector<double> gains;
  for (unsigned c = 0; c < cells; ++c) gains.push_back(std::clamp(rng.normal(1.0, 0.07), 0.9, 1.15));
  return gains;
}

CoordinateMetadata robot_feedback_header(std::uint16_t sid, std::uint16_t tid, const std::array<std::int16_t, 3>& position,
                                         const std::array<std::int16_t, 4>& quaternion, unsigned cells) {
  CoordinateMetadata m;
  m.sid = sid;
  m.tid = tid;
  m.x = position[0];
  m.y = position[1];
  m.z = position[2];
  m.qx = quaternion[0];
  m.qy = quaternion[1];
  m.qz = quaternion[2];
  m.qw = quaternion[3];
  m.fsr_count = static_cast<std::uint16_t>(cells);
  return m;
}

double GripTrace::coverage(unsigned cell) const { return contact_coverage(o_, cell); }

bool GripTrace::closed_at(std::uint64_t index) const {
  return static_cast<double>(index) / o_.rate_hz >= o_.open_seconds;
}

bool GripTrace::next(SynthFrame& out) {
  if (index_ >= frames_) return false;
  const std::uint64_t i = index_++;
  out.timestamp_ns = jittered_time(o_.start_ns, i, o_.rate_hz, o_.jitter_us, rng_);
  const bool closed = closed_at(i);

  CoordinateMetadata& m = out.m;
  m = robot_feedback_header(static_cast<std::uint16_t>(i), o_.tid, position_, quaternion_, o_.geometry.cells());
  for (unsigned c = 0; c < o_.geometry.cells(); ++c) m.fsr[c] = fsr_reading(o_, gain_[c], closed ? coverage(c) : 0.0, rng_);
  return true;
}

// ---------------------------------------------------------------------------------------
FrameAddressing operator_to_robot_addressing(std::optional<std::uint16_t> vlan_tci) {
  FrameAddressing a;  // 10.0.0.1:18005 -> 10.0.0.2:18007, the paper's lab addresses
  a.vlan_tci = vlan_tci;
  return a;
}

FrameAddressing robot_to_operator_addressing(std::optional<std::uint16_t> vlan_tci) {
  FrameAddressing a;
  std::swap(a.src_mac, a.dst_mac);
  std::swap(a.src_ip, a.dst_ip);
  a.vlan_tci = vlan_tci;
  return a;  // same UDP ports: the switches match the destination port 18007 both ways
}

std::uint64_t write_synth_outputs(SynthSource& source, const FrameAddressing& addressing, double units_per_mm,
                                  const fs::path& pcap, const std::optional<fs::path>& csv) {
  PathRoles roles;
  roles.output_file(pcap, "-o");
  if (csv) roles.output_file(*csv, "--csv");
  roles.check();
  PcapWriter writer(pcap, "-o");
  std::optional<OutputFile> csv_out;
  if (csv) csv_out.emplace(*csv, "--csv");
  SynthFrame f;
  std::uint64_t n = 0;
  std::string row;
  while (source.next(f)) {
    const std::vector<std::uint8_t> frame = build_edgep4_frame(addressing, f.m);
    writer.write(f.timestamp_ns, frame);
    if (csv_out) {
      row.clear();
      auto out = std::back_inserter(row);
      if (n == 0) {
        row += "timestamp_ns,sid,tid,x,y,z,qx,qy,qz,qw,b1,b2";
        for (unsigned c = 0; c < f.m.fsr_count; ++c) fmt::format_to(out, ",f{}", c);
        row += ",x_mm,y_mm,z_mm\n";
      }
      fmt::format_to(out, "{},{},{},{},{},{},{},{},{},{},{},{}", f.timestamp_ns, f.m.sid, f.m.tid, f.m.x, f.m.y,
                     f.m.z, f.m.qx, f.m.qy, f.m.qz, f.m.qw, f.m.b1, f.m.b2);
      for (unsigned c = 0; c < f.m.fsr_count; ++c) fmt::format_to(out, ",{}", f.m.fsr[c]);
      fmt::format_to(out, ",{},{},{}\n", f.m.x / units_per_mm, f.m.y / units_per_mm, f.m.z / units_per_mm);
      csv_out->write(row);
    }
    ++n;
  }
  commit_together({&writer.file(), csv_out ? &*csv_out : nullptr});
  return n;
}

}  // namespace edgep4
