#pragma once
// The conformance scenarios every target runs (BMv2 in conformance_test.cpp, eBPF in
// ebpf_conformance_test.cpp): the same frames, so every target is held to the same model.
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "pose_table.h"
#include "target_workspace.h"
#include "test_support.h"
#include "traffic.h"

namespace edgep4::testing {

// tests/data/target/operator-robot.json: operator commands (port 0 -> 1) and robot feedback
// (port 1 -> 0, clones -> 2).
inline void operator_robot_traffic(const TargetWorkspace& ws, Traffic& op, Traffic& robot) {
  const unsigned cells = op.cells();
  // Tremor: the three tasks at 0.5 mm (TID 12, bound on port 0), and the spiral at the
  // other thresholds. Traces are shortened where the rule mix is already complete.
  op.synth({"operator", "--task", "spiral", "--tid", "12", "--seed", "3"});
  op.synth({"operator", "--task", "line", "--tid", "12", "--seed", "4", "--vlan", "none"});
  op.synth({"operator", "--task", "hold", "--tid", "12", "--seed", "5", "--seconds", "3"});
  op.synth({"operator", "--task", "spiral", "--tid", "10", "--seconds", "4", "--seed", "6"});
  op.synth({"operator", "--task", "line", "--tid", "11", "--seconds", "3", "--seed", "7"});
  op.synth({"operator", "--task", "spiral", "--tid", "14", "--seconds", "4", "--seed", "8"});
  // Buttons: forced through at 2 mm (TID 14), not forced at 1 mm (TID 13).
  op.synth({"operator", "--task", "hold", "--tid", "14", "--seconds", "2", "--press", "0.3:0.6", "--press", "1.2:1.25"});
  op.synth({"operator", "--task", "hold", "--tid", "13", "--seconds", "2", "--press", "0.3:0.6", "--seed", "9"});
  op.synth({"operator", "--task", "spiral", "--tid", "13", "--seconds", "2", "--seed", "10"});
  // int16 extremes at a 300 mm threshold (30000 units): sign changes across the whole
  // range, a move of exactly the threshold (dropped) and one unit more (forwarded).
  for (const auto& [x, y, z] : std::vector<std::tuple<int, int, int>>{{0, 0, 0},
                                                                      {32767, 32767, 32767},
                                                                      {-32768, -32768, -32768},
                                                                      {-32768, -32768, -32768},
                                                                      {-2768, -32768, -32768},
                                                                      {-2767, -32768, -32768},
                                                                      {32767, -32768, 0},
                                                                      {-32768, 32767, 0},
                                                                      {-32768, 32767, -1},
                                                                      {2232, 32767, -1},
                                                                      {2233, 32767, -1}}) {
    CoordinateMetadata m = op.coords(15);
    m.x = static_cast<std::int16_t>(x), m.y = static_cast<std::int16_t>(y), m.z = static_cast<std::int16_t>(z);
    op.edgep4(m);
  }
  // Bindings: the grip-status bits never change the task; TID 2 on port 0 is a forward
  // task (its port-1 binding is pose correction, FSR readings notwithstanding); TID 16 is
  // bound on port 1 only, so here it is unknown, like 999 and 0x3FFF.
  for (std::uint16_t tid : {std::uint16_t{0x4000 | 10}, std::uint16_t{0xC000 | 12}, std::uint16_t{2},
                            std::uint16_t{0x8000 | 2}, std::uint16_t{16}, std::uint16_t{999}, std::uint16_t{0x3FFF},
                            std::uint16_t{0xC000 | 999}, std::uint16_t{1}}) {
    CoordinateMetadata m = op.coords(tid);
    m.x = static_cast<std::int16_t>(tid & 0x7FF);
    for (unsigned i = 0; i < cells; ++i) m.fsr[i] = 900;
    op.edgep4(m);
    op.edgep4(m, false);
  }
  // Frames another switch already stamped (an Agilio clock): the telemetry is replaced.
  for (std::uint16_t tid : {std::uint16_t{1}, std::uint16_t{10}, std::uint16_t{999}}) {
    CoordinateMetadata m = op.coords(tid);
    m.x = 12345;
    Telemetry t{0x0000000100000002ull, 0x0000000100000003ull, 98, 7, 8, 0x1321};
    op.edgep4(m, true, &t);
    op.edgep4(m, false, &t);
  }
  op.not_edgep4(1);
  op.not_edgep4(10);
  op.ipv4_options(1);
  op.ipv4_options(10);
  for (bool inside : {false, true}) {
    op.trailing_bytes(1, 6, inside);
    op.trailing_bytes(10, 1, inside);
  }

  for (double angle : {5.0, 20.0, 35.0, 50.0, 70.0})
    for (double offset : {-6.0, 0.0, 4.0})
      robot.synth({"grip", "--case", "tilted", "--angle", std::to_string(angle), "--offset", std::to_string(offset),
                   "--seconds", "0.4", "--seed", std::to_string(static_cast<int>(angle + offset + 20))});
  robot.synth({"grip", "--case", "correct", "--seconds", "0.4"});
  robot.synth({"grip", "--case", "empty", "--seconds", "0.4", "--vlan", "none"});
  robot.synth({"grip", "--case", "tilted", "--angle", "40", "--tid", "3", "--seconds", "0.4"});
  // Two thresholds (TID 4, contact 150, grip_ok 450): small tilts end as grip_uncertain,
  // steep ones in both directions press several cells of a row (the end-row rule).
  for (double angle : {-75.0, -55.0, -30.0, -12.0, 0.0, 10.0, 18.0, 62.0})
    for (double offset : {-2.5, 0.0, 5.0})
      robot.synth({"grip", "--case", "tilted", "--angle", std::to_string(angle), "--offset", std::to_string(offset),
                   "--tid", "4", "--seconds", "0.3", "--seed", std::to_string(static_cast<int>(angle + offset + 90))});
  {
    // The end rule at its edges: a contact leaning towards lower columns, and a base-column
    // contact whose end cells read exactly the grip_ok threshold and one count above it.
    CoordinateMetadata lean = robot.coords(4);
    lean.fsr[1] = lean.fsr[2] = lean.fsr[4] = lean.fsr[6] = 700;
    robot.edgep4(lean);
    for (std::uint16_t end : {std::uint16_t{450}, std::uint16_t{451}}) {
      CoordinateMetadata column = robot.coords(4);
      column.fsr[1] = column.fsr[4] = column.fsr[7] = column.fsr[10] = 700;
      column.fsr[13] = end;
      robot.edgep4(column);
    }
  }
  const PoseTable table = load_pose_table(ws / "fsr-5x3.table.json");
  robot.pose_table_sweep(table, 2, 800);
  // FSR threshold edges: 500 is not active (TID 2), 501 is; 300/301 for TID 3.
  for (const auto& [tid, reading] : std::vector<std::pair<std::uint16_t, std::uint16_t>>{
           {2, 500}, {2, 501}, {3, 300}, {3, 301}, {2, 0}, {2, 65535}}) {
    CoordinateMetadata m = robot.coords(tid);
    m.fsr[0] = reading, m.fsr[14] = reading;
    robot.edgep4(m);
    CoordinateMetadata one = robot.coords(tid);
    one.fsr[7] = 1000;  // a single active cell: nothing to look up
    robot.edgep4(one);
  }
  // Feedback already stamped by another switch, through pose correction.
  {
    CoordinateMetadata m = robot.coords(2);
    m.fsr[0] = 800, m.fsr[14] = 800;
    Telemetry t{5, 6, 98, 1, 0, 0x1311};
    robot.edgep4(m, true, &t);
  }
  // TID 16: tremor suppression bound on this port; TID 12: its port-0 binding does not
  // apply here, the task-id-only one (forward) does; unknown TIDs are forwarded.
  robot.synth({"operator", "--task", "line", "--tid", "16", "--seconds", "1", "--seed", "11"});
  robot.synth({"operator", "--task", "line", "--tid", "12", "--seconds", "0.2", "--seed", "12"});
  for (std::uint16_t tid : {std::uint16_t{1}, std::uint16_t{999}}) robot.edgep4(robot.coords(tid));
  robot.not_edgep4(2);

}

// tests/data/target/grid-4x4.json: a 4x4 array on UDP port 20000, ports 2, 5 and 7.
inline void grid_4x4_traffic(const TargetWorkspace& ws, Traffic& op, Traffic& robot) {
  op.synth({"operator", "--task", "line", "--tid", "1", "--fsr-cells", "16", "--seconds", "2", "--seed", "21"});
  op.synth({"operator", "--task", "hold", "--tid", "1", "--fsr-cells", "16", "--seconds", "1", "--press", "0.2:0.4"});
  // TID 4 is bound on port 5 only: unknown here, like 999; both are dropped. TID 3 forwards.
  for (std::uint16_t tid : {std::uint16_t{4}, std::uint16_t{999}, std::uint16_t{3}, std::uint16_t{0x4000 | 3}})
    op.edgep4(op.coords(tid));
  op.not_edgep4(1);

  const std::string geometry = source_path("tests/data/target/fsr-4x4.json").string();
  for (double angle : {10.0, 30.0, 55.0})
    for (double offset : {0.0, 3.0})
      robot.synth({"grip", "--geometry", geometry, "--angle", std::to_string(angle), "--offset", std::to_string(offset),
                   "--seconds", "0.3"});
  robot.synth({"grip", "--geometry", geometry, "--case", "correct", "--seconds", "0.3"});
  robot.synth({"grip", "--geometry", geometry, "--case", "empty", "--seconds", "0.3"});
  robot.pose_table_sweep(load_pose_table(ws / "fsr-4x4.table.json"), 2, 700);
  for (std::uint16_t tid : {std::uint16_t{4}, std::uint16_t{3}, std::uint16_t{999}}) robot.edgep4(robot.coords(tid));
  {
    CoordinateMetadata m = robot.coords(2);
    m.fsr[0] = 800, m.fsr[15] = 800;
    Telemetry t{5, 6, 90, 1, 0, 0x1311};
    robot.edgep4(m, true, &t);
  }
  robot.not_edgep4(2);

}

}  // namespace edgep4::testing
