#pragma once
// The figures an evaluate pose report leads with, computed once from the sweep so the text,
// JSON, CSV and HTML views agree.
#include <optional>
#include <utility>
#include <vector>

#include "pose_sweep.h"

namespace edgep4 {

struct Spread {
  std::uint64_t count = 0;
  double median = 0, worst = 0;  // of absolute values; 0 when count == 0
};
Spread spread_of_magnitudes(std::vector<double> values);

// One tilt over every swept offset and seed.
struct PoseAngleRow {
  double angle_deg = 0;
  std::array<std::uint64_t, kPoseOutcomeCount> frames{};
  Spread residual_deg, translation_mm;
  std::uint64_t closed_frames() const;
  double share(PoseOutcome o) const;  // 0 when no frame
};

struct PoseSweepSummary {
  std::vector<PoseAngleRow> by_angle;
  // Corrected share of the closed frames with |tilt| >= 5 deg.
  double detection_rate = 0;
  // The target band 15 <= |tilt| <= 80 deg: corrected share overall and of its worst tilt.
  double band_detection_rate = 0;
  std::optional<PoseAngleRow> band_worst;
  // Closed frames with |tilt| >= 10 deg the switch calls a good grip.
  std::uint64_t false_grip_ok_frames = 0, tilted_frames = 0;
  Spread residual_deg, translation_mm;
  // Contiguous runs of swept tilts with |tilt| >= 5 deg where under half the frames are corrected.
  std::vector<std::pair<double, double>> blind_ranges_deg;
};

inline constexpr double kDetectionFromDeg = 5;
inline constexpr double kBandFromDeg = 15, kBandToDeg = 80;
inline constexpr double kFalseGripOkFromDeg = 10;
inline constexpr double kBlindBelowShare = 0.5;

PoseSweepSummary summarize_pose_sweep(const PoseSweep& sweep);

}  // namespace edgep4
