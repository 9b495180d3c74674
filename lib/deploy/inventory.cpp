#include "inventory.h"

#include <fmt/format.h>

#include <ostream>
#include <set>

#include "error.h"
#include "json_input.h"

namespace edgep4 {
namespace fs = std::filesystem;

std::vector<InventorySwitch> load_inventory(const fs::path& file, std::optional<DeployTarget> only) {
  const auto doc = JsonDocument::load(file);
  const auto root = doc.root();
  root.expect_only_keys({"switches"});
  const auto list = root.at("switches");
  if (list.items().empty()) list.fail("lists no switches");
  std::vector<InventorySwitch> out;
  std::set<std::string> names, endpoints;
  for (const auto& s : list.items()) {
    s.expect_only_keys({"name", "target", "rte", "dir", "platform", "interfaces"});
    InventorySwitch sw;
    sw.name = s.at("name").as_string();
    if (sw.name.empty()) s.at("name").fail("empty name");
    if (!names.insert(sw.name).second) s.at("name").fail("two switches with this name");
    const auto target_field = s.at("target");
    sw.target = parse_target(target_field.as_string(), fmt::format("{}: field '{}'", file.string(), target_field.path()));
    if (sw.target == DeployTarget::ebpf)
      target_field.fail("an inventory deploys remote switches; an eBPF switch is this host: edgep4 deploy --target "
                        "ebpf --dir DIR -i PORT@IFACE ... on each host");
    if (only && sw.target != *only)
      target_field.fail(fmt::format("this inventory entry is for {}, but the command says --target {}",
                                    target_name(sw.target), target_name(*only)));
    const auto rte = s.at("rte");
    const std::uint16_t default_port = sw.target == DeployTarget::agilio ? kRteDefaultPort : kBmv2DefaultThriftPort;
    sw.endpoint = parse_endpoint(rte.as_string(), default_port, fmt::format("{}: field '{}'", file.string(), rte.path()));
    if (!endpoints.insert(target_name(sw.target) + "/" + sw.endpoint.str()).second)
      rte.fail("two switches at the same address");
    const auto dir = s.at("dir");
    fs::path d = dir.as_string();
    if (d.is_relative()) d = file.parent_path() / d;
    std::error_code ec;
    if (!fs::is_directory(d, ec))
      dir.fail(fmt::format("no such rendered directory ({}); render it first with edgep4 render --target {} --out {}",
                           d.string(), target_name(sw.target), d.string()));
    sw.dir = d;
    if (auto p = s.find("platform")) sw.platform = p->as_string();
    if (auto i = s.find("interfaces")) {
      std::vector<std::string> ifs;
      for (const auto& x : i->items()) ifs.push_back(x.as_string());
      sw.interfaces = ifs;
    }
    out.push_back(std::move(sw));
  }
  return out;
}

namespace {
DeployOptions options_for(const InventorySwitch& sw, const DeployOptions& base) {
  DeployOptions o = base;
  o.target = sw.target;
  o.rendered_dir = sw.dir;
  o.endpoint = sw.endpoint;
  o.switch_name = sw.name;
  if (sw.platform) o.platform = *sw.platform;
  if (sw.interfaces) o.interfaces = *sw.interfaces;
  return o;
}

// "step 'load' failed: ...; rolled back: ..." — what failed and what the switch runs now.
std::string headline(const std::string& s) {
  const std::string first = s.substr(0, s.find('\n'));
  const auto last_nl = s.rfind('\n');
  if (last_nl == std::string::npos) return first;
  return first + "; " + s.substr(last_nl + 1);
}
}  // namespace

std::vector<SwitchOutcome> deploy_inventory(const std::vector<InventorySwitch>& switches, const DeployOptions& base,
                                            ProcessRunner& runner, std::ostream& log, std::ostream& errors) {
  // A typo in the second switch's directory must stop the run before the first switch is touched.
  for (const auto& sw : switches) {
    try {
      check_deploy_inputs(options_for(sw, base));
    } catch (const InputError& e) {
      throw InputError(fmt::format("switch '{}': {}", sw.name, e.what()));
    }
  }
  std::vector<SwitchOutcome> outcomes;
  for (std::size_t i = 0; i < switches.size(); ++i) {
    const auto& sw = switches[i];
    log << fmt::format("\n#### switch {}/{}: {}\n", i + 1, switches.size(), sw.name);
    SwitchOutcome o{sw.name, target_name(sw.target), sw.endpoint.str(), false, ""};
    try {
      const auto r = deploy_switch(options_for(sw, base), runner, log);
      o.ok = r.ok;
      o.detail = r.summary;
    } catch (const RuntimeError& e) {
      o.detail = e.what();
      errors << fmt::format("edgep4: switch '{}': {}\n", sw.name, e.what());
    }
    outcomes.push_back(std::move(o));
  }
  log << "\n== inventory report\n";
  for (const auto& o : outcomes)
    log << fmt::format("{:<6} {:<20} {:<7} {:<22} {}\n", o.ok ? "ok" : "FAILED", o.name, o.target, o.endpoint,
                       headline(o.detail));
  return outcomes;
}

}  // namespace edgep4
