#include "deploy_state.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "output_file.h"
#include "error.h"
#include "json_input.h"

namespace edgep4 {
namespace fs = std::filesystem;

fs::path default_state_root() {
  if (const char* xdg = std::getenv("XDG_STATE_HOME"); xdg && *xdg == '/') return fs::path(xdg) / "edgep4";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".local" / "state" / "edgep4";
  throw InputError("cannot choose a state directory: neither XDG_STATE_HOME nor HOME is set (use --state-dir DIR)");
}

nlohmann::json DeploymentRecord::to_json() const {
  nlohmann::json j;
  j["target"] = target;
  j["endpoint"] = endpoint;
  j["switch"] = switch_name;
  j["source_dir"] = source_dir;
  j["deployed_at"] = deployed_at;
  j["edgep4_version"] = edgep4_version;
  j["bmv2_pid"] = bmv2_pid;
  j["manifest"] = manifest;
  if (!build.is_null()) j["build"] = build;
  if (!rte_keys.is_null()) j["rte_keys"] = rte_keys;
  if (!ebpf.is_null()) j["ebpf"] = ebpf;
  if (!p4runtime.is_null()) j["p4runtime"] = p4runtime;
  return j;
}

DeploymentRecord DeploymentRecord::deployed_now(const RenderedDir& rendered, const Endpoint& endpoint,
                                                const std::string& switch_name) {
  DeploymentRecord r;
  r.target = target_name(rendered.target);
  r.endpoint = endpoint.str();
  r.switch_name = switch_name;
  r.source_dir = rendered.dir.string();
  r.deployed_at = utc_timestamp_now();
  r.edgep4_version = EDGEP4_VERSION;
  r.manifest = rendered.manifest;
  return r;
}

DeploymentRecord DeploymentRecord::from_json(const nlohmann::json& j, const std::string& origin) {
  const auto doc = JsonDocument::parse(j.dump(), origin);
  const auto r = doc.root();
  DeploymentRecord d;
  d.target = r.at("target").as_string();
  d.endpoint = r.at("endpoint").as_string();
  d.switch_name = r.get_string("switch", "");
  d.source_dir = r.get_string("source_dir", "");
  d.deployed_at = r.get_string("deployed_at", "");
  d.edgep4_version = r.get_string("edgep4_version", "");
  d.bmv2_pid = static_cast<int>(r.get_int("bmv2_pid", 0, 0));
  if (r.has("manifest")) d.manifest = r.at("manifest").raw();
  if (r.has("build")) d.build = r.at("build").raw();
  if (r.has("rte_keys")) d.rte_keys = r.at("rte_keys").raw();
  if (r.has("ebpf")) d.ebpf = r.at("ebpf").raw();
  if (r.has("p4runtime")) d.p4runtime = r.at("p4runtime").raw();
  return d;
}

namespace {
std::string slot_name(const Endpoint& e) {
  std::string s = e.host + "_" + std::to_string(e.port);
  for (char& c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
          c == '_'))
      c = '_';
  return s;
}
}  // namespace

SwitchState::SwitchState(fs::path root, DeployTarget target, const Endpoint& endpoint)
    // Absolute: tools run with the slot as working directory and get these paths as arguments.
    : dir_(std::filesystem::absolute(root).lexically_normal() / target_name(target) / slot_name(endpoint)) {}

SwitchState::~SwitchState() {
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

fs::path SwitchState::current_dir() const {
  std::error_code ec;
  if (fs::is_directory(current(), ec)) return current();
  if (fs::is_directory(dir_ / "previous", ec)) return dir_ / "previous";
  return current();
}

std::optional<DeploymentRecord> SwitchState::current_record() const {
  const fs::path file = current_dir() / "deployment.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  const auto doc = JsonDocument::load(file);
  return DeploymentRecord::from_json(doc.raw(), file.string());
}

void SwitchState::lock() {
  if (lock_fd_ >= 0) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw RuntimeError(fmt::format("{}: cannot create state directory: {}", dir_.string(), ec.message()));
  const fs::path file = dir_ / "lock";
  lock_fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw RuntimeError(fmt::format("{}: cannot open: {}", file.string(), std::strerror(errno)));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0)
    throw RuntimeError(fmt::format("{}: another edgep4 deploy or task is using this switch", file.string()));
}

void SwitchState::begin() {
  lock();
  std::error_code ec;
  fs::remove_all(pending(), ec);  // a previous attempt that crashed
  fs::create_directories(pending(), ec);
  if (ec) throw RuntimeError(fmt::format("{}: cannot create: {}", pending().string(), ec.message()));
}

void SwitchState::commit(const DeploymentRecord& record) {
  write_output_file(pending() / "deployment.json", json_text(record.to_json()));
  std::error_code ec;
  const fs::path previous = dir_ / "previous";
  if (fs::is_directory(current(), ec)) {
    fs::remove_all(previous, ec);
    fs::rename(current(), previous, ec);
    if (ec) throw RuntimeError(fmt::format("{}: cannot retire: {}", current().string(), ec.message()));
  }
  fs::rename(pending(), current(), ec);
  if (ec) throw RuntimeError(fmt::format("{}: cannot record deployment: {}", current().string(), ec.message()));
  fs::remove_all(previous, ec);
}

void SwitchState::discard() {
  // Only the holder of the lock owns pending/: a run refused the lock must not remove the
  // attempt of the run that holds it.
  if (lock_fd_ < 0) return;
  std::error_code ec;
  fs::remove_all(pending(), ec);
}

void copy_tree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) throw RuntimeError(fmt::format("{}: cannot create: {}", to.string(), ec.message()));
  for (auto it = fs::recursive_directory_iterator(from, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), from);
    if (it->is_directory()) fs::create_directories(to / rel, ec);
    else if (it->is_regular_file()) fs::copy_file(it->path(), to / rel, fs::copy_options::overwrite_existing, ec);
    if (ec) break;
  }
  if (ec) throw RuntimeError(fmt::format("cannot copy {} to {}: {}", from.string(), to.string(), ec.message()));
}

std::string utc_timestamp_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace edgep4
