#include "render.h"

#include <fmt/format.h>

#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "output_directory.h"
#include "p4_names.h"
#include "ebpf_maps.h"
#include "embedded_files.h"
#include "error.h"
#include "json_input.h"
#include "render_config.h"
#include "render_wire_data.h"
#include "sha256.h"
#include "task_config.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

nlohmann::ordered_json file_hash(const std::string& role, const std::string& path, const std::string& content) {
  return {{"role", role}, {"path", path}, {"sha256", sha256_hex(content)}};
}

std::string manifest(const RenderRequest& request, const TaskConfig& config, const TemplateSet& templates,
                     const RenderedProgram& program) {
  const auto& files = program.files;
  nlohmann::ordered_json inputs = nlohmann::ordered_json::array();
  inputs.push_back(file_hash("tasks", request.tasks_file.string(), read_text_file(request.tasks_file)));
  std::set<std::string> tables;
  for (const auto& b : config.bindings)
    if (b.kind == wire::TaskKind::pose_correction) tables.insert(b.pose.table_file.string());
  for (const auto& t : tables) inputs.push_back(file_hash("pose_table", t, read_text_file(t)));

  nlohmann::ordered_json used = nlohmann::ordered_json::array();
  for (const auto& name : templates.names()) {
    const TemplateSource& src = templates.source(name);
    used.push_back({{"file", src.file_name}, {"origin", src.origin}, {"sha256", sha256_hex(src.text)}});
  }
  nlohmann::ordered_json outputs = nlohmann::ordered_json::array();
  for (const auto& [name, content] : files)
    outputs.push_back({{"file", name}, {"bytes", content.size()}, {"sha256", sha256_hex(content)}});

  nlohmann::ordered_json m;
  m["generator"] = "edgep4 render";
  m["edgep4_version"] = EDGEP4_VERSION;
  m["target"] = std::string(render_target_name(request.target));
  m["fsr_cells"] = config.fsr_cells;
  m["udp_port"] = config.udp_port;
  if (request.target == RenderTarget::agilio) m["nfp4build_flags"] = agilio_program_build_flags();
  if (program.pose_table) {
    const auto& [footprint, capacity] = *program.pose_table;
    m["pose_table"] = {{"table", std::string(p4names::kPoseTable)},
                       {"entries", footprint.entries},
                       {"key_bits", footprint.key_bits},
                       {"action_data_bits", footprint.action_data_bits},
                       {"p4_size", footprint.p4_size},
                       {"target_capacity", capacity.entries},
                       {"capacity_source", capacity.source}};
  }
  m["inputs"] = inputs;
  m["templates"] = used;
  m["files"] = outputs;
  return json_text(m);
}

}  // namespace

std::vector<std::string> agilio_program_build_flags() {
  return {"--nfirc_mac_ingress_timestamp", "--disable-component", "flowcache"};
}

RenderedProgram render_program(const RenderRequest& request) {
  const TaskConfig config = load_tasks(request.tasks_file);
  check_renderable(config, request.target, request.pose_table_capacity);

  TemplateSet templates = TemplateSet::embedded();
  if (request.templates_dir) templates.override_from(*request.templates_dir);
  templates.validate();

  nlohmann::json data = wire_template_data(config.fsr_cells, config.udp_port);
  data.update(program_template_data(config, request.target, request.pose_table_capacity));
  add_fsr_cell_positions(data, config);
  data["edgep4_version"] = EDGEP4_VERSION;
  const TemplateData view = to_template_data(data);

  RenderedProgram out;
  for (const auto& b : config.bindings)
    if (b.kind == wire::TaskKind::pose_correction && !out.pose_table) {
      const auto capacity = pose_table_capacity(request.target, request.pose_table_capacity);
      out.pose_table = RenderedPoseTable{pose_table_footprint(config.fsr_cells, capacity), capacity};
    }
  if (request.target != RenderTarget::ebpf) out.files["main.p4"] = templates.render("main.p4", view);
  out.files["edgep4.lua"] = templates.render("edgep4.lua", view);
  switch (request.target) {
    case RenderTarget::ebpf: {
      const std::size_t pose_size = out.pose_table ? out.pose_table->footprint.p4_size : 1;
      nlohmann::json ebpf_data = data;
      ebpf_data["ebpf"] = ebpf::ebpf_template_data(config, pose_size);
      out.files[std::string(ebpf::kProgramFile)] = templates.render(ebpf::kProgramFile, to_template_data(ebpf_data));
      out.files[std::string(ebpf::kMapsFile)] = ebpf::render_maps_json(config, pose_size);
      break;
    }
    case RenderTarget::agilio:
      out.files["plugin.c"] = templates.render("plugin.c", view);
      out.files["user_config.json"] = render_rte_user_config(config);
      break;
    case RenderTarget::bmv2:
      out.files["runtime.json"] = render_bmv2_runtime_json(config);
      out.files["commands.txt"] = render_bmv2_commands(config);
      break;
  }
  out.files["manifest.json"] = manifest(request, config, templates, out);
  return out;
}

void write_rendered_program(const RenderedProgram& program, const fs::path& out_dir) {
  OutputDirectory dir(out_dir, "render", "--out");
  for (const auto& [name, content] : program.files) dir.write_file(name, content);
  dir.commit();
}

void export_templates(const fs::path& dir) {
  OutputDirectory out(dir, "render --export-templates", "--export-templates");
  for (const EmbeddedFile& f : embedded_files())
    out.write_file(fs::path(f.name).filename().string(), std::string_view(f.text().data(), f.size));
  out.commit();
}

}  // namespace edgep4
