// Fitted pose tables (lib/evaluate/pose_fit): the fit's promises checked on cases whose
// answer is known without the fit's own arithmetic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pose_fit.h"
#include "pose_sweep.h"
#include "sweep_options.h"
#include "pose_table.h"
#include "task_config.h"
#include "test_support.h"

namespace edgep4 {
namespace {

using testing::run_edgep4;
using testing::ScratchDir;
using testing::source_path;
using testing::one_point;

struct Example {
  TaskConfig config = load_tasks(source_path("examples/tasks-robot.json"));
  TaskBinding& binding = config.bindings[0];
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

TEST(PoseFit, OneToolMakesItsEntriesExact) {
  // One tool (30 deg through the array's centre): every corrected frame's axis is the same
  // line, so the fitted entries must turn the tool exactly (median residual 0) and put the
  // base cell on that line (translation 0), whatever gen-table's cell-centre values were.
  Example e;
  ASSERT_EQ(e.binding.kind, wire::TaskKind::pose_correction);
  const PoseSweepOptions o = one_point(30, 0);
  const PoseSweep before = run_pose_sweep(e.config, e.binding, o);
  ASSERT_GT(before.points[0].count(PoseOutcome::correct), 100u);
  EXPECT_GT(std::fabs(median(before.points[0].residual_deg)), 1.0);  // gen-table's angle is off

  const PoseFit fit = fit_pose_table(e.config, e.binding, o, 10);
  EXPECT_GE(fit.fitted_entries, 1u);
  EXPECT_EQ(fit.corrected_frames, before.points[0].count(PoseOutcome::correct));
  e.binding.pose.table = fit.table;
  const PoseSweep after = run_pose_sweep(e.config, e.binding, o);
  EXPECT_EQ(after.points[0].frames, before.points[0].frames);  // outcomes do not depend on the values
  EXPECT_NEAR(median(after.points[0].residual_deg), 0, 1e-6);
  for (double t : after.points[0].translation_mm) EXPECT_LT(t, 1e-3);
}

TEST(PoseFit, KeepsWhatNoFrameReachedAndEveryNonCorrection) {
  Example e;
  const PoseFit fit = fit_pose_table(e.config, e.binding, one_point(30, 0), 10);
  const auto& original = e.binding.pose.table.entries;
  ASSERT_EQ(fit.table.entries.size(), original.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < original.size(); ++i) {
    const PoseEntry& a = original[i];
    const PoseEntry& b = fit.table.entries[i];
    EXPECT_EQ(a.se, b.se);
    EXPECT_EQ(a.es, b.es);
    EXPECT_EQ(a.action, b.action);
    if (a.action != PoseAction::correct) {
      EXPECT_EQ(pose_table_to_json({e.binding.pose.table.geometry, {a}}),
                pose_table_to_json({e.binding.pose.table.geometry, {b}}));
    }
    if (a.angle_deg != b.angle_deg || a.fixed.dx != b.fixed.dx || a.fixed.dy != b.fixed.dy) ++changed;
  }
  EXPECT_EQ(changed, fit.fitted_entries);
  // Below the frame minimum nothing is refitted.
  EXPECT_EQ(fit_pose_table(e.config, e.binding, one_point(30, 0), 100000).fitted_entries, 0u);
}

TEST(PoseFit, CommandWritesATableThatLoadsAndIsDeterministic) {
  ScratchDir dir;
  const auto fit = [&](const std::string& name) {
    return run_edgep4({"evaluate", "pose", "--tasks", source_path("examples/tasks-robot.json").string(),
                       "--angle-step", "5", "--seeds", "1", "--fit-table", (dir / name).string()});
  };
  const auto r = fit("a.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Fitted table " + (dir / "a.json").string() + ": "), std::string::npos) << r.out;
  const PoseTable table = load_pose_table(dir / "a.json");  // the loader checks fixed against the doubles
  EXPECT_EQ(table.entries.size(), pose_table_entry_count(15));
  ASSERT_EQ(fit("b.json").exit_code, 0);
  EXPECT_EQ(testing::slurp(dir / "a.json"), testing::slurp(dir / "b.json"));
  // The fitted table drives the binding in place of gen-table's.
  const auto again = run_edgep4({"evaluate", "pose", "--tasks", source_path("examples/tasks-robot.json").string(),
                                 "--angle-step", "5", "--seeds", "2", "--table", (dir / "a.json").string()});
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

}  // namespace
}  // namespace edgep4
