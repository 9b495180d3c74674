// edgep4 simulate: captures through the reference data-plane model (docs/model.md).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "option_checks.h"
#include "error.h"
#include "path_roles.h"
#include "simulate.h"
#include "task_config.h"

namespace edgep4::cli {

void add_simulate(CLI::App& app, Runner& run) {
  struct Options {
    std::string tasks;
    std::vector<std::string> inputs;
    std::string out;
    bool bench = false;
    double bench_seconds = 2;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("simulate", "Run captures through the reference model of an EdgeP4 switch");
  cmd->add_option("--tasks", o->tasks, "task configuration (tasks.md in the documentation)")->required();
  cmd->add_option("--in", o->inputs,
                  "input capture FILE or FILE:PORT (ingress port; default: the tasks file's default_ingress_port); "
                  "repeatable, frames are merged by timestamp")
      ->required();
  cmd->add_option("-o,--out", o->out,
                  "output directory: port-<n>.pcap, decisions.csv, summary.json (new, empty, or an earlier "
                  "simulate output)");
  cmd->add_flag("--bench", o->bench, "measure the model's packets per second over the inputs (writes nothing)");
  cmd->add_option("--bench-seconds", o->bench_seconds, "minimum duration of --bench")
      ->check(number_in(0.001, 3600, "0.001 .. 3600"))
      ->capture_default_str();
  set_example(cmd, "edgep4 simulate --tasks examples/tasks-operator.json --in hold.pcap -o sim-operator");
  cmd->callback([o, &run] {
    run = [o] {
      const TaskConfig config = load_tasks(o->tasks);
      std::vector<SimulationInput> inputs;
      for (const auto& spec : o->inputs) inputs.push_back(parse_input_spec(spec, config));
      if (o->bench && !o->out.empty())
        throw InputError("options --bench and --out exclude each other: --bench writes nothing");
      if (o->bench) {
        const BenchResult b = benchmark_model(config, inputs, o->bench_seconds);
        std::cout << fmt::format("bench: {} frames ({} passes) in {:.3f} s: {:.0f} frames/s ({:.1f} ns/frame)\n",
                                 b.frames, b.passes, b.seconds, b.frames_per_second(),
                                 b.frames ? b.seconds * 1e9 / static_cast<double>(b.frames) : 0.0);
        return 0;
      }
      if (o->out.empty()) throw InputError("option --out is required (or use --bench)");
      PathRoles roles;
      roles.input(o->tasks, "--tasks");
      for (const auto& in : inputs) roles.input(in.file, "--in");
      roles.output_directory(o->out, "--out").check();
      const SimulationStats stats = simulate_to_directory(config, inputs, o->out, &std::cerr);
      std::cout << simulation_report(config, stats);
      std::cout << fmt::format("wrote {}: decisions.csv, summary.json", o->out);
      for (const auto& [port, p] : stats.ports) std::cout << fmt::format(", port-{}.pcap ({} frames)", port, p.frames);
      std::cout << "\n";
      return 0;
    };
  });
}

}  // namespace edgep4::cli
