// edgep4 gen-table: pose-correction table from an FSR geometry file.
#include <iostream>
#include <string>

#include "atomic_output.h"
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
  cmd->add_option("--geometry", opts->geometry, "geometry JSON (see docs/gen-table.md)")->required();
  cmd->add_option("-o,--output", opts->output, "output file, - for stdout")->capture_default_str();
  cmd->add_option("--format", opts->format, "json (canonical table), rte, bmv2 or cli")
      ->check(CLI::IsMember(pose_table_format_names()))
      ->capture_default_str();
  cmd->callback([opts, &run] {
    run = [opts] {
      const auto format = *parse_pose_table_format(opts->format);
      const auto table = generate_pose_table(load_geometry(opts->geometry));
      write_file_atomically(opts->output, render_pose_table(table, format));
      std::cerr << pose_table_summary(table);
      std::cerr << "wrote " << (opts->output == "-" ? std::string("stdout") : opts->output) << " (" << opts->format
                << ")\n";
      return 0;
    };
  });
}

}  // namespace edgep4::cli
