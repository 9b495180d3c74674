#pragma once
// Each subcommand lives in its own file and registers itself on the root app. When the
// user selects it, its callback stores the work to do in `run`; main runs it under
// run_guarded so every subcommand reports errors and exit codes the same way.
#include <CLI/CLI.hpp>

#include <functional>

namespace edgep4::cli {

using Runner = std::function<int()>;

void add_gen_table(CLI::App& app, Runner& run);
void add_simulate(CLI::App& app, Runner& run);
void add_synth(CLI::App& app, Runner& run);
void add_deploy(CLI::App& app, Runner& run);
void add_task(CLI::App& app, Runner& run);
void add_render(CLI::App& app, Runner& run);
void add_calibrate(CLI::App& app, Runner& run);
void add_evaluate(CLI::App& app, Runner& run);
void add_analyze(CLI::App& app, Runner& run);
void add_replay(CLI::App& app, Runner& run);
void add_twin(CLI::App& app, Runner& run);

// Ends the subcommand's --help with one command that works from a source checkout (the
// suite runs every one of them: tests/cli_examples_test.cpp).
void set_example(CLI::App* cmd, const std::string& example);

// Exit codes: 0 ok, 1 runtime failure (a tool or a write failed), 2 bad input or usage.
int run_guarded(const Runner& run);

}  // namespace edgep4::cli
