#pragma once
// What is deployed where, kept so a failed deploy can put the previous design back and
// `edgep4 task` can diff against what the switch runs. One slot per (target, switch):
//
//   STATE/<target>/<host>_<port>/current/   the last design that deployed and verified
//   STATE/<target>/<host>_<port>/pending/   the design being deployed now
//   STATE/<target>/<host>_<port>/lock       held while a deploy or task runs
//
// STATE is --state-dir, else $XDG_STATE_HOME/edgep4, else ~/.local/state/edgep4.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rendered_dir.h"
#include "tcp_probe.h"

namespace edgep4 {

std::filesystem::path default_state_root();

// Contents of <slot>/deployment.json.
struct DeploymentRecord {
  std::string target;
  std::string endpoint;       // "host:port" of the RTE or the BMv2 Thrift server
  std::string switch_name;
  std::string source_dir;     // the rendered directory as given
  std::string deployed_at;    // UTC, ISO 8601
  std::string edgep4_version;
  int bmv2_pid = 0;           // simple_switch started by edgep4 (0: attached or agilio)
  nlohmann::json manifest;
  // agilio: how the firmware in the slot was built ({"platform", "flags"}); a later deploy of
  // the same program with the same build reuses it (config-reload instead of design-load).
  nlohmann::json build;
  // agilio: per table, our metadata match key -> the field the build's pif_design.json spells
  // it as (lib/deploy/rte_design.h); the rendered/user_config.json in the slot is so spelt.
  nlohmann::json rte_keys;
  // ebpf: {"pin_dir", "program_id", "interfaces": [{"port", "name", "ifindex", "created_hook"}]}
  nlohmann::json ebpf;
  // bmv2 deployed over P4Runtime: {"device_id", "election_id": "HIGH:LOW"}; null: over Thrift.
  nlohmann::json p4runtime;
  nlohmann::json to_json() const;
  static DeploymentRecord from_json(const nlohmann::json& j, const std::string& origin);
  // The record of `rendered` deployed now to `endpoint` (the target-specific fields stay empty).
  static DeploymentRecord deployed_now(const RenderedDir& rendered, const Endpoint& endpoint,
                                       const std::string& switch_name);
};

class SwitchState {
 public:
  SwitchState(std::filesystem::path root, DeployTarget target, const Endpoint& endpoint);
  SwitchState(const SwitchState&) = delete;
  SwitchState& operator=(const SwitchState&) = delete;
  ~SwitchState();

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path current() const { return dir_ / "current"; }
  std::filesystem::path pending() const { return dir_ / "pending"; }

  // The verified deployment, if any (a crash mid-commit leaves it in previous/).
  std::optional<DeploymentRecord> current_record() const;
  std::filesystem::path current_dir() const;  // current/ or the previous/ a crash left

  // Takes the lock (RuntimeError if another edgep4 holds it) and starts an empty pending/.
  void begin();
  // pending/ becomes current/ with `record`; the old current/ is removed.
  void commit(const DeploymentRecord& record);
  // Drops pending/ (the failed attempt); current/ is untouched.
  void discard();

 private:
  void lock();
  std::filesystem::path dir_;
  int lock_fd_ = -1;
};

// Copies the regular files of `from` (recursively) into `to`, which must not exist.
void copy_tree(const std::filesystem::path& from, const std::filesystem::path& to);

std::string utc_timestamp_now();

}  // namespace edgep4
