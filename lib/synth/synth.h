#pragma once
// Synthetic but physically plausible EdgeP4 traffic, deterministic for a seed:
// - operator command traces at 1 kHz for the paper's three tasks (spiral, line, hold) with
//   physiological tremor, postural drift and the haptic device's position quantisation;
// - robot feedback for grip scenarios (tool tilted across the FSR array, correct grip,
//   gripper closed on nothing).
// Every parameter and its source is documented in docs/synth.md.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "codec.h"
#include "fixed_point.h"
#include "frame.h"
#include "geometry.h"
#include "portable_random.h"

namespace edgep4 {

// Capture time of the first frame: 2022-11-14 00:00:00 UTC (HotNets '22), so captures
// from different runs line up and Wireshark shows a plausible date.
inline constexpr std::uint64_t kSynthEpochNs = 1668384000ull * 1000000000ull;

struct SynthFrame {
  std::uint64_t timestamp_ns = 0;
  CoordinateMetadata m;
};

// ---------------------------------------------------------------------------------------
enum class OperatorTask { spiral, line, hold };
std::string_view operator_task_name(OperatorTask t);
std::optional<OperatorTask> operator_task_from_name(std::string_view s);
double default_task_seconds(OperatorTask t);  // the paper's durations: 15, 5, 10 s

struct OperatorTraceOptions {
  OperatorTask task = OperatorTask::spiral;
  double seconds = 15;
  double rate_hz = 1000;             // packets per second (the paper's 1 kHz)
  double update_hz = 1000;           // how often the host reads a fresh position (<= rate_hz)
  std::uint64_t seed = 1;
  std::uint16_t tid = 1;
  double tremor_um = 75;             // peak tremor amplitude (sum of components, before waxing)
  double drift_mm_per_s = 0.2;       // RMS speed of the slow postural drift
  double quantum_mm = 0.055;         // position resolution of the haptic device
  double jitter_us = 10;             // sender timing jitter (sigma)
  std::vector<std::pair<double, double>> presses;  // b1 held from .first to .second seconds
  FixedPointScales scales;
  unsigned fsr_cells = 15;           // the header carries the FSR fields even from the operator (all 0)
  std::uint64_t start_ns = kSynthEpochNs;
};

// Streams the frames of one trace; positions in the frames are fixed-point. Throws
// InputError for options out of range (rate, seconds, a position that does not fit int16).
class OperatorTrace {
 public:
  explicit OperatorTrace(const OperatorTraceOptions& options);
  bool next(SynthFrame& out);
  std::uint64_t frame_count() const { return frames_; }
  // The intended motion (no tremor, no drift, no quantisation) at time t seconds, mm.
  std::array<double, 3> intended_mm(double t) const;

 private:
  std::array<double, 3> tremor_mm(double dt);  // advances the tremor oscillators by dt
  OperatorTraceOptions o_;
  PortableRandom rng_;
  std::uint64_t frames_ = 0;
  std::uint64_t index_ = 0;
  // spiral: arc parameter theta tabulated against normalised time (2/3 power law)
  std::vector<double> theta_of_time_;
  // tremor oscillators
  struct Oscillator {
    std::array<double, 3> direction{};
    double amplitude_mm = 0, center_hz = 10, hz = 10, phase = 0, wax_phase = 0;
  };
  std::vector<Oscillator> tremor_;
  std::array<double, 3> drift_pos_{}, drift_vel_{};
  std::array<std::int16_t, 3> held_{};  // last fresh position (update_hz < rate_hz)
  double next_update_s_ = 0;
  double last_t_ = 0;
};

// ---------------------------------------------------------------------------------------
enum class GripCase { tilted, correct, empty };
std::string_view grip_case_name(GripCase c);
std::optional<GripCase> grip_case_from_name(std::string_view s);

struct GripTraceOptions {
  Geometry geometry;                 // the FSR array (default: the paper's 5x3)
  GripCase grip_case = GripCase::tilted;
  double angle_deg = 30;             // tool axis against the array's column axis (tilted only)
  double offset_mm = 0;              // tool axis offset from the base column, along the rows (tilted only)
  double seconds = 1;
  double rate_hz = 125;              // feedback rate (UR CB-series controllers run at 125 Hz)
  double open_seconds = 0.2;         // gripper still open at the start: no contact
  std::uint64_t seed = 1;
  std::uint16_t tid = 2;
  double tool_width_mm = 6;          // width of the tool's flat contact surface
  double cell_radius_mm = 2.54;      // FSR active area radius (assumed: a small round FSR, 5.08 mm)
  double pressed_counts = 620;       // ADC counts of a fully covered cell under 75 % grip force
  std::array<double, 3> robot_position_mm{150, -120, 200};
  double jitter_us = 20;
  std::uint64_t start_ns = kSynthEpochNs;
};

// The tool's axis in the array frame (mm; x along increasing column, y along increasing
// row): through (x, y) along the unit vector (ux, uy). Evaluations measure a correction
// against it, so it is the same line the contact model presses onto the cells.
struct ToolAxis {
  double x = 0, y = 0, ux = 0, uy = 1;
  double distance_mm(double px, double py) const;
};
ToolAxis tool_axis(const GripTraceOptions& options);

// The contact model by itself (GripTrace and the twin's robot share it): the fraction of
// cell `cell`'s active disc the tool covers with the gripper closed, one ADC reading of a cell
// of sensitivity `gain` so covered, and the per-cell sensitivities of one array.
double contact_coverage(const GripTraceOptions& options, unsigned cell);
std::uint16_t fsr_reading(const GripTraceOptions& options, double gain, double cover, PortableRandom& rng);
std::vector<double> fsr_gains(unsigned cells, PortableRandom& rng);
// A robot feedback frame's header before the readings: SID, TID, the tool pose, `cells` FSR
// fields at 0.
CoordinateMetadata robot_feedback_header(std::uint16_t sid, std::uint16_t tid, const std::array<std::int16_t, 3>& position,
                                         const std::array<std::int16_t, 4>& quaternion, unsigned cells);

class GripTrace {
 public:
  explicit GripTrace(const GripTraceOptions& options);
  bool next(SynthFrame& out);
  std::uint64_t frame_count() const { return frames_; }
  // Fraction (0..1) of cell `i`'s active area the tool covers once the gripper is closed.
  double coverage(unsigned cell) const;
  // Whether frame `index` (0-based) is taken with the gripper closed on the tool.
  bool closed_at(std::uint64_t index) const;

 private:
  GripTraceOptions o_;
  PortableRandom rng_;
  std::uint64_t frames_ = 0;
  std::uint64_t index_ = 0;
  std::vector<double> gain_;  // per-cell sensitivity (FSR part-to-part variation)
  std::array<std::int16_t, 3> position_{};
  std::array<std::int16_t, 4> quaternion_{};
};

// ---------------------------------------------------------------------------------------
// Addressing of the two directions: operator host (Host 1) -> robot host (Host 2) and back.
FrameAddressing operator_to_robot_addressing(std::optional<std::uint16_t> vlan_tci);
FrameAddressing robot_to_operator_addressing(std::optional<std::uint16_t> vlan_tci);

// A generator seen from the writer: next() until false.
class SynthSource {
 public:
  virtual ~SynthSource() = default;
  virtual bool next(SynthFrame& out) = 0;
};

// Writes the frames as a pcap (and optionally as CSV), both atomically. Returns the count.
std::uint64_t write_synth_outputs(SynthSource& source, const FrameAddressing& addressing, double units_per_mm,
                                  const std::filesystem::path& pcap, const std::optional<std::filesystem::path>& csv);

template <typename Trace>
class SynthSourceOf : public SynthSource {
 public:
  explicit SynthSourceOf(Trace& t) : t_(t) {}
  bool next(SynthFrame& out) override { return t_.next(out); }

 private:
  Trace& t_;
};

}  // namespace edgep4
