// edgep4 gen-table: pose-correction table from an FSR geometry file.
#include <iostream>
#include <string>

#include "output_file.h"
#include "path_roles.h"
#include "commands.h"
#include "error.h"
#include "geometry.h"
#include "pose_generator.h"
#include "pose_table_formats.h"
#include "pose_table_summary.h"

namespace edgep4::cli {

void add_gen_table(CLI::App& app, Runner& run) {
  struct Options {
    std::string geometry;
    std::string output = "-";
    std::string format = "json";
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("gen-table", "Generate the pose-correction table from an FSR geometry file");
  cmd->add_option("--geometry", opts->geometry, "FSR geometry JSON (gen-table.md in the documentation)")->required();
  cmd->add_option("-o,--out", opts->output, "output file, - for stdout")->capture_default_str();
  cmd->add_option("--format", opts->format, "json (canonical table), rte, bmv2 or cli")
      ->check(CLI::IsMember(pose_table_format_names()))
      ->capture_default_str();
  set_example(cmd, "edgep4 gen-table --geometry examples/fsr-5x3.json -o pose-table.json");
  cmd->callback([opts, &run] {
    run = [opts] {
      const auto format = *parse_pose_table_format(opts->format);
      PathRoles().input(opts->geometry, "--geometry").output_file(opts->output, "-o").check();
      const auto table = generate_pose_table(load_geometry(opts->geometry));
      write_output_file(opts->output, render_pose_table(table, format), "-o");
      std::cerr << pose_table_summary(table);
      std::cerr << "wrote " << (opts->output == "-" ? std::string("stdout") : opts->output) << " (" << opts->format
                << ")\n";
      return 0;
    };
  });
}

}  // namespace edgep4::cli
