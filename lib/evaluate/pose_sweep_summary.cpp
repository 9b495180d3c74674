#include "pose_sweep_summary.h"

#include <algorithm>
#include <cmath>

namespace edgep4 {

Spread spread_of_magnitudes(std::vector<double> values) {
  Spread s;
  s.count = values.size();
  if (values.empty()) return s;
  for (double& v : values) v = std::fabs(v);
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
  s.worst = values.back();
  return s;
}

std::uint64_t PoseAngleRow::closed_frames() const {
  std::uint64_t n = 0;
  for (auto f : frames) n += f;
  return n;
}

double PoseAngleRow::share(PoseOutcome o) const {
  const std::uint64_t n = closed_frames();
  return n ? static_cast<double>(frames[static_cast<std::size_t>(o)]) / static_cast<double>(n) : 0.0;
}

PoseSweepSummary summarize_pose_sweep(const PoseSweep& sweep) {
  PoseSweepSummary s;
  const std::size_t offsets = sweep.options.offsets_mm.size();
  std::vector<double> residuals, translations;
  std::uint64_t detect_closed = 0, detect_correct = 0, band_closed = 0, band_correct = 0;
  for (std::size_t a = 0; a < sweep.options.angles_deg.size(); ++a) {
    PoseAngleRow row;
    row.angle_deg = sweep.options.angles_deg[a];
    std::vector<double> row_residuals, row_translations;
    for (std::size_t k = 0; k < offsets; ++k) {
      const PoseSweepPoint& p = sweep.points[a * offsets + k];
      for (std::size_t o = 0; o < kPoseOutcomeCount; ++o) row.frames[o] += p.frames[o];
      row_residuals.insert(row_residuals.end(), p.residual_deg.begin(), p.residual_deg.end());
      row_translations.insert(row_translations.end(), p.translation_mm.begin(), p.translation_mm.end());
    }
    residuals.insert(residuals.end(), row_residuals.begin(), row_residuals.end());
    translations.insert(translations.end(), row_translations.begin(), row_translations.end());
    row.residual_deg = spread_of_magnitudes(std::move(row_residuals));
    row.translation_mm = spread_of_magnitudes(std::move(row_translations));

    const double tilt = std::fabs(row.angle_deg);
    const std::uint64_t closed = row.closed_frames(), corrected = row.frames[0];
    if (tilt >= kDetectionFromDeg) detect_closed += closed, detect_correct += corrected;
    if (tilt >= kBandFromDeg && tilt <= kBandToDeg) {
      band_closed += closed, band_correct += corrected;
      if (!s.band_worst || row.share(PoseOutcome::correct) < s.band_worst->share(PoseOutcome::correct))
        s.band_worst = row;
    }
    if (tilt >= kFalseGripOkFromDeg) {
      s.tilted_frames += closed;
      s.false_grip_ok_frames += row.frames[static_cast<std::size_t>(PoseOutcome::grip_ok)];
    }
    const bool blind = tilt >= kDetectionFromDeg && closed > 0 && row.share(PoseOutcome::correct) < kBlindBelowShare;
    // A run continues only across consecutive swept tilts on the same side of zero.
    const bool continues = blind && !s.blind_ranges_deg.empty() && a > 0 &&
                           s.blind_ranges_deg.back().second == sweep.options.angles_deg[a - 1] &&
                           (sweep.options.angles_deg[a - 1] < 0) == (row.angle_deg < 0);
    if (continues) s.blind_ranges_deg.back().second = row.angle_deg;
    else if (blind) s.blind_ranges_deg.emplace_back(row.angle_deg, row.angle_deg);
    s.by_angle.push_back(std::move(row));
  }
  s.detection_rate = detect_closed ? static_cast<double>(detect_correct) / static_cast<double>(detect_closed) : 0;
  s.band_detection_rate = band_closed ? static_cast<double>(band_correct) / static_cast<double>(band_closed) : 0;
  s.residual_deg = spread_of_magnitudes(std::move(residuals));
  s.translation_mm = spread_of_magnitudes(std::move(translations));
  return s;
}

}  // namespace edgep4
