// Times pose-table generation for the largest array the wire format allows (16x16:
// 32 640 pairs) and its canonical JSON rendering. Prints milliseconds; not run by tests.
#include <chrono>
#include <cstdio>

#include "pose_generator.h"
#include "pose_table_formats.h"

int main() {
  using clock = std::chrono::steady_clock;
  edgep4::Geometry g;
  g.source = "bench";
  g.rows = 16;
  g.columns = 16;
  g.gap_x_mm = 2;
  g.gap_y_mm = 2;
  g.base_cell = 8;
  constexpr int kRuns = 5;
  double generate_ms = 0, render_ms = 0;
  std::size_t entries = 0, bytes = 0;
  for (int i = 0; i < kRuns; ++i) {
    const auto t0 = clock::now();
    const auto table = edgep4::generate_pose_table(g);
    const auto t1 = clock::now();
    const auto text = edgep4::render_pose_table(table, edgep4::PoseTableFormat::json);
    const auto t2 = clock::now();
    generate_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    render_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    entries = table.entries.size();
    bytes = text.size();
  }
  std::printf("16x16: %zu entries, generate %.2f ms, render json %.2f ms (%zu bytes), mean of %d runs\n", entries,
              generate_ms / kRuns, render_ms / kRuns, bytes, kRuns);
  return 0;
}
