// edgep4 render: P4_16 (+ MicroC) program and control-plane files for a task configuration.
#include <fmt/format.h>

#include <iostream>
#include <optional>

#include "commands.h"
#include "error.h"
#include "option_checks.h"
#include "path_roles.h"
#include "render.h"

namespace edgep4::cli {

void add_render(CLI::App& app, Runner& run) {
  auto* cmd = app.add_subcommand("render", "Render the P4_16/MicroC program, control-plane configs and dissector for a tasks file");
  struct Options {
    std::string tasks, target, out, templates, export_dir;
    std::size_t pose_table_capacity = 0;
    CLI::Option* pose_table_capacity_option = nullptr;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--tasks", opt->tasks, "task configuration (tasks.json, as simulate reads it); required");
  cmd->add_option("--target", opt->target, "agilio (Netronome, P4 + MicroC), bmv2 (simple_switch, pure P4) or ebpf (Linux tc, C); required")
      ->check(CLI::IsMember({"agilio", "bmv2", "ebpf"}));
  cmd->add_option("-o,--out", opt->out,
                  "output directory: new, empty, or an earlier render output (replaced as a whole)");
  cmd->add_option("--templates", opt->templates, "directory of templates replacing the embedded ones by file name");
  // docs/render.md, "Table memory": the default is the target's limit; a build with smaller
  // tables (pif_design.json max_entries) can say so, and render then refuses what does not fit.
  opt->pose_table_capacity_option =
      cmd->add_option("--pose-table-capacity", opt->pose_table_capacity,
                      "entries the target's pose_correction_table holds (default: agilio 65535, bmv2 and ebpf 16777215); "
                      "render refuses a larger table")
          ->check(unsigned_integer().description(""))  // digits only; --help shows the range below
          ->check(number_in(1, static_cast<double>(kBmv2TableMaxEntries), "1 .. 16777215"));
  cmd->add_option("--export-templates", opt->export_dir,
                  "write the embedded templates into this new directory (to customise) and exit");
  set_example(cmd, "edgep4 render --tasks examples/tasks-robot.json --target agilio -o rendered-robot");
  cmd->callback([opt, &run] {
    run = [opt] {
      if (!opt->export_dir.empty()) {
        if (!opt->tasks.empty() || !opt->target.empty() || !opt->out.empty() || !opt->templates.empty() ||
            opt->pose_table_capacity_option->count() > 0)
          throw InputError("option --export-templates writes the templates and nothing else: give it alone");
        export_templates(opt->export_dir);
        std::cout << fmt::format("edgep4 render: templates written to {}\n", opt->export_dir);
        return 0;
      }
      if (opt->tasks.empty() || opt->target.empty() || opt->out.empty())
        throw InputError("render: --tasks, --target and --out are required");
      const auto target = parse_render_target(opt->target);
      if (!target) throw InputError(fmt::format("--target: unknown target '{}' (expected agilio, bmv2 or ebpf)", opt->target));
      PathRoles()
          .input(opt->tasks, "--tasks")
          .input(opt->templates, "--templates")
          .output_directory(opt->out, "--out")
          .check();
      RenderRequest request{opt->tasks, *target, std::nullopt, std::nullopt};
      if (opt->pose_table_capacity_option->count() > 0) request.pose_table_capacity = opt->pose_table_capacity;
      if (!opt->templates.empty()) request.templates_dir = opt->templates;
      const RenderedProgram program = render_program(request);
      write_rendered_program(program, opt->out);
      std::cout << fmt::format("edgep4 render: {} program for {} in {}/\n", opt->target, opt->tasks, opt->out);
      for (const auto& [name, content] : program.files) std::cout << fmt::format("  {:<17} {:>7} bytes\n", name, content.size());
      if (const auto& pose = program.pose_table)
        std::cout << fmt::format("  pose_correction_table: {} entries (key {} bits, action data {} bits), size {}; the {} "
                                 "target holds {}\n",
                                 pose->footprint.entries, pose->footprint.key_bits, pose->footprint.action_data_bits,
                                 pose->footprint.p4_size, opt->target, pose->capacity.entries);
      return 0;
    };
  });
}

}  // namespace edgep4::cli
