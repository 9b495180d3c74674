// edgep4 twin: the closed loop of a topology file (docs/twin.md).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "error.h"
#include "json_input.h"
#include "output_directory.h"
#include "output_file.h"
#include "path_roles.h"
#include "topology.h"
#include "twin_report.h"
#include "twin_run.h"

namespace edgep4::cli {

namespace {

struct TwinOptions {
  std::string topology;
  std::string out;
  std::string json;
  std::string html;
};

int run_twin_command(const TwinOptions& o) {
  auto to_stdout = [](const std::string& p) { return p == "-" || p == "/dev/stdout"; };
  PathRoles roles;
  roles.input(o.topology, "TOPOLOGY");
  if (!o.out.empty()) roles.output_directory(o.out, "--out");
  roles.output_file(o.json, "--json").output_file(o.html, "--html");
  roles.check();
  const Topology topology = load_topology(o.topology);

  std::optional<OutputDirectory> dir;
  if (!o.out.empty()) dir.emplace(o.out, "twin", "--out");
  std::optional<OutputFile> json;
  if (!o.json.empty()) json.emplace(o.json, "--json");
  std::optional<OutputFile> html;
  if (!o.html.empty()) html.emplace(o.html, "--html");

  const TwinResult result = run_twin(topology, dir ? &*dir : nullptr);
  const std::string summary = json_text(twin_to_json(topology, result));
  // All or nothing: the files are written and synced first (a full disk fails here, with
  // every old output in place), then the directory is swapped in, then the files renamed.
  if (json) json->write(summary);
  if (html) html->write(render_twin_html(topology, result));
  if (json) json->prepare();
  if (html) html->prepare();
  if (dir) {
    dir->write_file("summary.json", summary);
    dir->commit();
  }
  commit_together({json ? &*json : nullptr, html ? &*html : nullptr});
  if (!to_stdout(o.json) && !to_stdout(o.html)) std::cout << render_twin_text(topology, result);
  return 0;
}

}  // namespace

void add_twin(CLI::App& app, Runner& run) {
  auto o = std::make_shared<TwinOptions>();
  auto* cmd = app.add_subcommand("twin", "Closed-loop twin: operator, both edge switches, links and robot in one run");
  cmd->add_option("topology", o->topology, "topology file (twin.md in the documentation)")->required();
  cmd->add_option("-o,--out", o->out,
                  "output directory: per-host and per-link pcaps of every run, summary.json (new, empty, or an "
                  "earlier twin output)");
  cmd->add_option("--json", o->json, "write the summary as JSON (schema edgep4.twin/1); '-' for stdout");
  cmd->add_option("--html", o->html, "write a self-contained HTML timeline; '-' for stdout");
  set_example(cmd, "edgep4 twin examples/topology-lab.json -o twin-lab");
  cmd->callback([&run, o] { run = [o] { return run_twin_command(*o); }; });
}

}  // namespace edgep4::cli
