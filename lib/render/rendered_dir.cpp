#include "rendered_dir.h"

#include <fmt/format.h>

#include "error.h"
#include "json_input.h"
#include "sha256.h"

namespace edgep4 {
namespace fs = std::filesystem;

std::string target_name(DeployTarget t) {
  switch (t) {
    case DeployTarget::agilio: return "agilio";
    case DeployTarget::bmv2: return "bmv2";
    case DeployTarget::ebpf: return "ebpf";
  }
  return "unknown";
}

DeployTarget parse_target(const std::string& text, const std::string& origin) {
  if (text == "agilio") return DeployTarget::agilio;
  if (text == "bmv2") return DeployTarget::bmv2;
  if (text == "ebpf") return DeployTarget::ebpf;
  throw InputError(fmt::format("{} = '{}': unknown target (expected agilio, bmv2 or ebpf)", origin, text));
}

std::vector<std::string> required_rendered_files(DeployTarget t) {
  if (t == DeployTarget::agilio) return {"main.p4", "plugin.c", "user_config.json", "manifest.json"};
  if (t == DeployTarget::ebpf) return {"edgep4.bpf.c", "maps.json", "manifest.json"};
  return {"main.p4", "commands.txt", "manifest.json"};
}

RenderedDir check_rendered_dir(const fs::path& dir_in, DeployTarget target) {
  std::error_code ec;
  if (!fs::is_directory(dir_in, ec))
    throw InputError(fmt::format("{}: rendered directory does not exist (run edgep4 render --target {} --out {})",
                                 dir_in.string(), target_name(target), dir_in.string()));
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  for (const auto& name : required_rendered_files(target)) {
    if (!fs::is_regular_file(dir / name, ec))
      throw InputError(fmt::format("{}: missing {} (needed to deploy to {}; is this a render --target {} output?)",
                                   dir_in.string(), name, target_name(target), target_name(target)));
  }
  const auto doc = JsonDocument::load(dir / "manifest.json");
  const auto root = doc.root();
  if (!root.raw().is_object()) root.fail("expected an object");
  if (auto t = root.find("target")) {
    const std::string declared = t->as_string();
    if (declared != target_name(target))
      t->fail(fmt::format("rendered for {}, but deploying to {}", declared, target_name(target)));
  }
  // Every file the manifest lists must still be there: a partly copied directory is not a design.
  if (auto files = root.find("files")) {
    for (const auto& f : files->items()) {
      // render writes {"file", "bytes", "sha256"}; a plain name is accepted too.
      const std::string name = !f.raw().is_object() ? f.as_string()
                               : f.has("file")      ? f.at("file").as_string()
                                                    : f.at("path").as_string();
      if (name.empty() || fs::path(name).is_absolute() || name.find("..") != std::string::npos)
        f.fail("expected a relative file name inside the rendered directory");
      if (!fs::exists(dir / name, ec))
        f.fail(fmt::format("listed in the manifest but missing from {}", dir_in.string()));
      if (f.raw().is_object() && f.has("sha256") &&
          sha256_hex(read_text_file(dir / name)) != f.at("sha256").as_string())
        f.fail(fmt::format("{} was changed after render (its SHA-256 differs from the manifest's); render again",
                           (dir / name).string()));
    }
  }
  std::vector<std::string> build_flags;
  if (auto flags = root.find("nfp4build_flags"))
    for (const auto& f : flags->items()) build_flags.push_back(f.as_string());
  return RenderedDir{dir, target, doc.raw(), std::move(build_flags)};
}

}  // namespace edgep4
