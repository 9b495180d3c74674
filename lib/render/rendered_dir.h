#pragma once
// A directory written by `edgep4 render`, checked before deploy touches anything: the
// files the target needs are there and manifest.json agrees about the target.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace edgep4 {

enum class DeployTarget { agilio, bmv2, ebpf };
std::string target_name(DeployTarget t);                          // "agilio", "bmv2", "ebpf"
DeployTarget parse_target(const std::string& text, const std::string& origin);  // InputError otherwise

// Files deploy reads, per target (render writes more: edgep4.lua, runtime.json, ...).
std::vector<std::string> required_rendered_files(DeployTarget t);

struct RenderedDir {
  std::filesystem::path dir;  // absolute
  DeployTarget target;
  nlohmann::json manifest;
  std::vector<std::string> program_build_flags;  // manifest "nfp4build_flags": what the program needs built in
  std::filesystem::path file(const std::string& name) const { return dir / name; }
};

// InputError naming the directory and the first missing or inconsistent file.
RenderedDir check_rendered_dir(const std::filesystem::path& dir, DeployTarget target);

}  // namespace edgep4
