// evaluate pose (lib/evaluate): the sweep against cases worked out by hand on the shipped
// 5x3 example in the paper's configuration (examples/tasks-robot-paper.json: pitch 10 x 8 mm,
// base cell 1, one threshold 500), synth's default contact model:
// tool 6 mm wide, cells of radius 2.54 mm, 620 counts fully pressed).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "error.h"
#include "pose_report.h"
#include "pose_sweep.h"
#include "sweep_options.h"
#include "pose_sweep_summary.h"
#include "task_config.h"
#include "test_support.h"

namespace edgep4 {
namespace {

using testing::source_path;
using testing::one_point;

struct SweepExample {
  TaskConfig config = load_tasks(source_path("examples/tasks-robot-paper.json"));
  const TaskBinding& binding = pose_binding(config, "");
};

TEST(PoseSweep, AStraightToolIsAGoodGrip) {
  // At 0 deg every base-column cell is fully covered (>= 0.9 * 620 - noise > 500) and its
  // neighbours 10 mm away get nothing: (se, es) = (1, 13), a grip_ok entry.
  SweepExample e;
  const PoseSweep sweep = run_pose_sweep(e.config, e.binding, one_point(0, 0));
  ASSERT_EQ(sweep.points.size(), 1u);
  const PoseSweepPoint& p = sweep.points[0];
  EXPECT_EQ(p.closed_frames(), 200u);  // 100 closed frames of a 1 s, 125 Hz trace (0.2 s open), 2 seeds
  EXPECT_EQ(p.count(PoseOutcome::grip_ok), 200u);
  EXPECT_TRUE(p.residual_deg.empty());
}

TEST(PoseSweep, AToolAlongTheTablesOwnLineHasNoResidual) {
  // Tilted by atan(20/32) through the array's centre, the axis runs through the centres of
  // cells 0, 7 and 14; every other cell is >= 4.2 mm off (coverage <= 0.26, < 500 counts).
  // (se, es) = (0, 14): the table's angle is exactly that line, and the correction puts the
  // base cell on cell 0, which is on the axis.
  SweepExample e;
  const double angle = std::atan2(20.0, 32.0) * 180 / std::numbers::pi;
  const PoseSweep sweep = run_pose_sweep(e.config, e.binding, one_point(angle, 0));
  const PoseSweepPoint& p = sweep.points[0];
  EXPECT_EQ(p.count(PoseOutcome::correct), 200u);
  ASSERT_EQ(p.residual_deg.size(), 200u);
  for (double r : p.residual_deg) EXPECT_NEAR(r, 0, 1e-6);
  for (double t : p.translation_mm) EXPECT_NEAR(t, 0, 1e-6);
}

TEST(PoseSweep, AToolBetweenColumnsTouchesNothing) {
  // Half a pitch off the base column at 0 deg, cells of both columns are 5 mm from the axis:
  // coverage (3 + 2.54 - 5) / 5.08 = 0.11, about 66 counts.
  SweepExample e;
  const PoseSweep sweep = run_pose_sweep(e.config, e.binding, one_point(0, 5));
  EXPECT_EQ(sweep.points[0].count(PoseOutcome::no_contact), 200u);
}

TEST(PoseSweep, AToolOnTheNeighbourColumnIsMovedThere) {
  // One pitch off at 0 deg the contact is column 2 (cells 2 .. 14): the entry translates by
  // 10 mm and does not rotate, which lands the base cell on the axis.
  SweepExample e;
  const PoseSweep sweep = run_pose_sweep(e.config, e.binding, one_point(0, 10));
  const PoseSweepPoint& p = sweep.points[0];
  EXPECT_EQ(p.count(PoseOutcome::correct), 200u);
  for (double r : p.residual_deg) EXPECT_NEAR(r, 0, 1e-6);
  for (double t : p.translation_mm) EXPECT_NEAR(t, 0, 1e-6);
}

TEST(PoseSweep, RefusesABindingThatIsNotPoseCorrection) {
  SweepExample e;
  EXPECT_THROW(pose_binding(e.config, "commands"), InputError);
  EXPECT_THROW(pose_binding(e.config, "nope"), InputError);
}

TEST(PoseSweep, LineAnglesWrapAtHalfATurn) {
  EXPECT_DOUBLE_EQ(line_angle_difference_deg(89, -89), -2);
  EXPECT_DOUBLE_EQ(line_angle_difference_deg(-89, 89), 2);
  EXPECT_DOUBLE_EQ(line_angle_difference_deg(30, 20), 10);
  EXPECT_DOUBLE_EQ(line_angle_difference_deg(90, -90), 0);
}

TEST(PoseSweep, EvenlySpacedCountsRatherThanAccumulates) {
  EXPECT_EQ(evenly_spaced(-85, 85, 1, "a").size(), 171u);
  EXPECT_EQ(evenly_spaced(0, 3, 0.1, "a").size(), 31u);
  EXPECT_THROW(evenly_spaced(0, 1, 0, "a"), InputError);
  EXPECT_THROW(evenly_spaced(1, 0, 1, "a"), InputError);
  EXPECT_EQ(default_sweep_offsets(Geometry{}), (std::vector<double>{-10, -7.5, -5, -2.5, 0, 2.5, 5, 7.5, 10}));
}

TEST(PoseSweepSummary, CountsDetectionFalseGripsAndBlindRanges) {
  PoseSweep sweep;
  sweep.options.angles_deg = {-20, -10, 0, 10, 20, 30};
  sweep.options.offsets_mm = {0};
  auto point = [](double angle, std::uint64_t correct, std::uint64_t grip_ok, std::vector<double> residuals) {
    PoseSweepPoint p;
    p.angle_deg = angle;
    p.frames[0] = correct;
    p.frames[1] = grip_ok;
    p.residual_deg = residuals;
    p.translation_mm.assign(residuals.size(), 1.0);
    return p;
  };
  sweep.points = {point(-20, 0, 10, {}),     point(-10, 0, 10, {}), point(0, 0, 10, {}),
                  point(10, 10, 0, {2, -4}), point(20, 4, 6, {6}),  point(30, 10, 0, {-1, 3, 5})};
  const PoseSweepSummary s = summarize_pose_sweep(sweep);
  EXPECT_DOUBLE_EQ(s.detection_rate, 24.0 / 50);  // the five tilts >= 5 deg
  EXPECT_DOUBLE_EQ(s.band_detection_rate, 14.0 / 30);
  ASSERT_TRUE(s.band_worst);
  EXPECT_EQ(s.band_worst->angle_deg, -20);
  EXPECT_EQ(s.false_grip_ok_frames, 26u);
  EXPECT_EQ(s.tilted_frames, 50u);
  EXPECT_EQ(s.residual_deg.count, 6u);
  EXPECT_DOUBLE_EQ(s.residual_deg.median, 3.5);  // of 1 2 3 4 5 6
  EXPECT_DOUBLE_EQ(s.residual_deg.worst, 6);
  // -20 and -10 are one run; 20 (40 % corrected) stands alone, not joined across zero.
  EXPECT_EQ(s.blind_ranges_deg, (std::vector<std::pair<double, double>>{{-20, -10}, {20, 20}}));
  EXPECT_EQ(describe_ranges(s.blind_ranges_deg), "-20 .. -10, 20 deg");
}

TEST(PoseReport, EveryViewCarriesTheSameFigures) {
  SweepExample e;
  PoseSweepOptions o = one_point(0, 0);
  o.angles_deg = {-30, 0, 30};
  const PoseSweep sweep = run_pose_sweep(e.config, e.binding, o);
  const PoseSweepSummary s = summarize_pose_sweep(sweep);
  const std::string text = render_pose_sweep_text(sweep, s);
  EXPECT_NE(text.find("Reported grip_ok with |tilt| >= 10 deg: 0 of 400 frames"), std::string::npos) << text;
  const auto json = pose_sweep_to_json(sweep, s);
  EXPECT_EQ(json["schema"], "edgep4.evaluate-pose/2");
  EXPECT_EQ(json["points"].size(), 3u);
  EXPECT_EQ(json["points"][1]["frames"]["grip_ok"], 200u);
  const std::string csv = pose_sweep_to_csv(sweep);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_NE(csv.find("\n0,0,200,0,200,0,0,0,0,,,,\n"), std::string::npos) << csv;
  const std::string html = render_pose_sweep_html(sweep, s);
  EXPECT_EQ(std::count(html.begin(), html.end(), '<') > 0, true);
  EXPECT_NE(html.find("Corrected share over tilt and offset"), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
}

}  // namespace
}  // namespace edgep4
