// edgep4: one binary, one subcommand per job. All the work is in lib/; this file only
// wires the subcommands together.
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "usage_check.h"

int main(int argc, char** argv) {
  CLI::App app{"EdgeP4: edge-intelligence toolchain for P4 switches in teleoperation", "edgep4"};
  app.set_version_flag("--version", EDGEP4_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer("\nDocumentation: README.md and docs/ in the source, " EDGEP4_DOC_DIR " when installed.\n"
             "Exit codes: 0 success, 1 runtime failure (a tool or a write failed), 2 bad input or usage.");

  // One line naming the command, like every other error ("Run with --help" is the second
  // line CLI11 would add; the hint is folded in).
  app.failure_message([](const CLI::App* root, const CLI::Error& e) {
    std::string path = root->get_name();
    for (const CLI::App* cmd = root; !cmd->get_subcommands().empty();) {
      cmd = cmd->get_subcommands().front();
      path += " " + cmd->get_name();
    }
    return path + ": " + e.what() + " (see " + path + " --help)\n";
  });

  edgep4::cli::Runner run;
  // In the order of a deployment: tables and thresholds, the program, the switch, offline
  // checks, traffic through a live switch, then the captures.
  edgep4::cli::add_gen_table(app, run);
  edgep4::cli::add_calibrate(app, run);
  edgep4::cli::add_evaluate(app, run);
  edgep4::cli::add_render(app, run);
  edgep4::cli::add_deploy(app, run);
  edgep4::cli::add_task(app, run);
  edgep4::cli::add_synth(app, run);
  edgep4::cli::add_simulate(app, run);
  edgep4::cli::add_twin(app, run);
  edgep4::cli::add_replay(app, run);
  edgep4::cli::add_analyze(app, run);

  if (auto problem = edgep4::cli::unknown_word(app, std::vector<std::string>(argv + 1, argv + argc))) {
    std::cerr << *problem << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return edgep4::cli::run_guarded(run);
}
