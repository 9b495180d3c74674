// edgep4 synth operator|grip: deterministic synthetic traces (docs/synth.md).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "option_checks.h"
#include "path_roles.h"
#include "error.h"
#include "geometry.h"
#include "synth.h"

namespace edgep4::cli {
namespace {

struct Common {
  std::string output;
  std::string csv;
  std::uint64_t seed = 1;
  std::string vlan = "100";
  unsigned pcp = 6;
  // Unset: the task's or the generator's default. A given value is always used or refused,
  // never quietly replaced by the default.
  std::optional<double> seconds;
  std::optional<double> rate;
  std::optional<unsigned> tid;
  std::optional<double> jitter_us;
};

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("-o,--out", c.output, "output capture (pcap, nanosecond timestamps)")->required();
  cmd->add_option("--csv", c.csv, "also write the frames as CSV");
  cmd->add_option("--seed", c.seed, "random seed: same seed, byte-identical output")
      ->check(unsigned_integer())
      ->capture_default_str();
  cmd->add_option("--seconds", c.seconds, "trace duration (default: the task's)")->check(positive_number());
  cmd->add_option("--rate", c.rate, "frames per second (default 1000)")->check(positive_number());
  cmd->add_option("--tid", c.tid, "task id written into TID (0..16383)")->check(CLI::Range(0, 0x3FFF));
  cmd->add_option("--jitter-us", c.jitter_us, "sender timing jitter, sigma in microseconds")
      ->check(number_in(0, 1e6, "0 .. 1e6"));
  cmd->add_option("--vlan", c.vlan, "802.1Q VLAN id (0..4094), or 'none' for untagged frames")->capture_default_str();
  cmd->add_option("--pcp", c.pcp, "802.1Q priority (0..7)")->check(CLI::Range(0, 7))->capture_default_str();
}

std::optional<std::uint16_t> vlan_tci(const Common& c) {
  if (c.vlan == "none") return std::nullopt;
  unsigned long vid = 0;
  try {
    std::size_t used = 0;
    vid = std::stoul(c.vlan, &used);
    if (used != c.vlan.size()) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw InputError(fmt::format("option --vlan = {}: expected a VLAN id 0..4094 or 'none'", c.vlan));
  }
  if (vid > 4094) throw InputError(fmt::format("option --vlan = {}: VLAN id must be 0..4094", c.vlan));
  return static_cast<std::uint16_t>((c.pcp << 13) | vid);
}

std::pair<double, double> parse_press(const std::string& s) {
  const auto colon = s.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t a = 0, b = 0;
    const double from = std::stod(s.substr(0, colon), &a);
    const double to = std::stod(s.substr(colon + 1), &b);
    if (a != colon || b != s.size() - colon - 1) throw std::invalid_argument("trailing characters");
    return {from, to};
  } catch (const std::exception&) {
    throw InputError(fmt::format("option --press = {}: expected START:END in seconds, e.g. 2.5:3", s));
  }
}

std::optional<std::filesystem::path> csv_path(const Common& c) {
  if (c.csv.empty()) return std::nullopt;
  return std::filesystem::path(c.csv);
}

void report(std::uint64_t frames, double seconds, double rate, const Common& c) {
  std::cerr << fmt::format("synth: wrote {} frames ({} s at {} Hz, seed {}) to {}{}\n", frames, seconds, rate, c.seed,
                           c.output, c.csv.empty() ? "" : " and " + c.csv);
}

void add_operator(CLI::App* synth, Runner& run) {
  struct Options {
    Common common;
    std::string task;
    std::optional<double> update_hz;
    double tremor_um = 75;
    double drift = 0.2;
    double quantum_mm = 0.055;
    unsigned fsr_cells = 15;
    double units_per_mm = 100;
    std::vector<std::string> presses;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = synth->add_subcommand("operator", "Haptic command trace at 1 kHz with physiological tremor");
  cmd->add_option("--task", o->task, "spiral (15 s), line (5 s) or hold (10 s)")
      ->required()
      ->check(CLI::IsMember({"spiral", "line", "hold"}));
  add_common(cmd, o->common);
  cmd->add_option("--update-hz", o->update_hz, "how often the host reads a fresh position (default: every frame)")
      ->check(positive_number());
  cmd->add_option("--tremor-um", o->tremor_um, "peak tremor amplitude in micrometres")
      ->check(non_negative_number())
      ->capture_default_str();
  cmd->add_option("--drift", o->drift, "RMS speed of the slow postural drift, mm/s")
      ->check(non_negative_number())
      ->capture_default_str();
  cmd->add_option("--quantum-mm", o->quantum_mm, "position resolution of the haptic device, mm (0: exact)")
      ->check(non_negative_number())
      ->capture_default_str();
  cmd->add_option("--fsr-cells", o->fsr_cells, "FSR fields in the header (sent as 0)")
      ->check(CLI::Range(1u, wire::kMaxFsrCells))
      ->capture_default_str();
  cmd->add_option("--position-units-per-mm", o->units_per_mm, "fixed-point position scale")
      ->check(positive_number())
      ->capture_default_str();
  cmd->add_option("--press", o->presses, "hold button b1 from START to END seconds (repeatable)");
  set_example(cmd, "edgep4 synth operator --task hold -o hold.pcap");
  cmd->callback([o, &run] {
    run = [o] {
      OperatorTraceOptions t;
      t.task = *operator_task_from_name(o->task);
      t.seconds = o->common.seconds.value_or(default_task_seconds(t.task));
      if (o->common.rate) t.rate_hz = *o->common.rate;
      t.update_hz = o->update_hz.value_or(t.rate_hz);
      t.seed = o->common.seed;
      if (o->common.tid) t.tid = static_cast<std::uint16_t>(*o->common.tid);
      if (o->common.jitter_us) t.jitter_us = *o->common.jitter_us;
      t.tremor_um = o->tremor_um;
      t.drift_mm_per_s = o->drift;
      t.quantum_mm = o->quantum_mm;
      t.fsr_cells = o->fsr_cells;
      t.scales.position_units_per_mm = o->units_per_mm;
      for (const auto& p : o->presses) t.presses.push_back(parse_press(p));
      OperatorTrace trace(t);
      SynthSourceOf<OperatorTrace> source(trace);
      const auto n = write_synth_outputs(source, operator_to_robot_addressing(vlan_tci(o->common)),
                                         t.scales.position_units_per_mm, o->common.output, csv_path(o->common));
      report(n, t.seconds, t.rate_hz, o->common);
      return 0;
    };
  });
}

void add_grip(CLI::App* synth, Runner& run) {
  struct Options {
    Common common;
    std::string geometry;
    std::string grip_case = "tilted";
    std::optional<double> angle;
    std::optional<double> offset;
    std::optional<double> open_seconds;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = synth->add_subcommand("grip", "Robot feedback with FSR readings for a grip scenario");
  add_common(cmd, o->common);
  cmd->add_option("--geometry", o->geometry, "FSR geometry file (default: the paper's 5x3 array)");
  cmd->add_option("--case", o->grip_case, "tilted (tool at --angle/--offset), correct, or empty (closed on nothing)")
      ->check(CLI::IsMember({"tilted", "correct", "empty"}))
      ->capture_default_str();
  cmd->add_option("--angle", o->angle, "tool axis against the array's column axis, degrees (tilted; default 30)")
      ->check(number_in(-90, 90, "-90 .. 90"));
  cmd->add_option("--offset", o->offset, "tool axis offset from the base column, mm (tilted; default 0)")
      ->check(finite_number());
  cmd->add_option("--open-seconds", o->open_seconds, "gripper still open at the start (default 0.2)")
      ->check(non_negative_number());
  set_example(cmd, "edgep4 synth grip --case tilted --angle 30 -o grip.pcap");
  cmd->callback([o, &run] {
    run = [o] {
      PathRoles()
          .input(o->geometry, "--geometry")
          .output_file(o->common.output, "-o")
          .output_file(o->common.csv, "--csv")
          .check();
      GripTraceOptions g;
      if (!o->geometry.empty()) g.geometry = load_geometry(o->geometry);
      g.grip_case = *grip_case_from_name(o->grip_case);
      if (g.grip_case != GripCase::tilted && (o->angle || o->offset))
        throw InputError(fmt::format("options --angle/--offset apply to --case tilted only, not --case {}",
                                     o->grip_case));
      if (o->angle) g.angle_deg = *o->angle;
      if (o->offset) g.offset_mm = *o->offset;
      if (o->common.seconds) g.seconds = *o->common.seconds;
      if (o->common.rate) g.rate_hz = *o->common.rate;
      if (o->open_seconds) g.open_seconds = *o->open_seconds;
      g.seed = o->common.seed;
      if (o->common.tid) g.tid = static_cast<std::uint16_t>(*o->common.tid);
      if (o->common.jitter_us) g.jitter_us = *o->common.jitter_us;
      GripTrace trace(g);
      SynthSourceOf<GripTrace> source(trace);
      const auto n = write_synth_outputs(source, robot_to_operator_addressing(vlan_tci(o->common)),
                                         g.geometry.scales.position_units_per_mm, o->common.output,
                                         csv_path(o->common));
      report(n, g.seconds, g.rate_hz, o->common);
      return 0;
    };
  });
}

}  // namespace

void add_synth(CLI::App& app, Runner& run) {
  auto* synth = app.add_subcommand("synth", "Synthesise realistic EdgeP4 traffic (operator traces, grip feedback)");
  synth->require_subcommand(1);
  set_example(synth, "edgep4 synth operator --task hold -o hold.pcap");
  add_operator(synth, run);
  add_grip(synth, run);
}

}  // namespace edgep4::cli
