// eBPF: clang → libbpf load (the kernel verifier) → maps pinned and filled from maps.json and
// the -i PORT@IFACE ports → read back → attached at tc ingress of every port interface,
// replacing edgep4's previous program there in one step per interface. The previous
// deployment stays pinned until the new one verified, so a rollback re-attaches it.
#include <net/if.h>
#include <sys/statfs.h>
#include <unistd.h>

#include <fmt/format.h>

#include <ostream>
#include <set>

#include "deploy_driver.h"
#include "deploy_targets.h"
#include "ebpf_object.h"
#include "json_input.h"
#include "wire_format.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

constexpr long kBpfFsMagic = 0xcafe4a11;  // BPF_FS_MAGIC (linux/magic.h)

struct PortIface {
  std::uint16_t port = 0;
  std::string name;
};

std::vector<PortIface> parse_ebpf_interfaces(const std::vector<std::string>& specs) {
  std::vector<PortIface> out;
  std::set<std::uint16_t> ports;
  std::set<std::string> names;
  for (const auto& s : specs) {
    const auto at = s.find('@');
    const std::string port = at == std::string::npos ? "" : s.substr(0, at);
    const std::string name = at == std::string::npos ? "" : s.substr(at + 1);
    if (port.empty() || name.empty() || port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 ||
        std::stoul(port) > 65535)
      throw InputError(fmt::format("--interface = '{}': expected PORT@IFACE with PORT 0..65535, e.g. 0@eth1", s));
    if (name.size() >= IF_NAMESIZE) throw InputError(fmt::format("--interface = '{}': interface names have at most {} characters", s, IF_NAMESIZE - 1));
    const auto p = static_cast<std::uint16_t>(std::stoul(port));
    if (!ports.insert(p).second) throw InputError(fmt::format("--interface = '{}': port {} is given twice", s, p));
    if (!names.insert(name).second) throw InputError(fmt::format("--interface = '{}': interface {} is given twice", s, name));
    out.push_back({p, name});
  }
  return out;
}

// The pin directory of one deployment: unique, so the previous one stays until this one verified.
fs::path new_pin_dir(const DeployOptions& o) {
  std::string stamp = utc_timestamp_now();
  for (char& c : stamp)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '-';
  return o.bpf_pin_root / o.switch_name / fmt::format("{}-{}", stamp, ::getpid());
}

struct RecordedInterface {
  std::uint16_t port;
  std::string name;
  ebpf::TcAttachment attachment;
};

nlohmann::json interfaces_json(const std::vector<RecordedInterface>& list) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& i : list)
    j.push_back({{"port", i.port},
                 {"name", i.name},
                 {"ifindex", i.attachment.ifindex},
                 {"handle", i.attachment.handle},
                 {"priority", i.attachment.priority},
                 {"created_hook", i.attachment.created_hook}});
  return j;
}

std::vector<RecordedInterface> interfaces_from(const nlohmann::json& ebpf) {
  std::vector<RecordedInterface> out;
  if (!ebpf.is_object() || !ebpf.contains("interfaces")) return out;
  for (const auto& i : ebpf["interfaces"]) {
    RecordedInterface r;
    r.port = i.value("port", std::uint16_t{0});
    r.name = i.value("name", std::string());
    r.attachment.ifindex = i.value("ifindex", 0u);
    r.attachment.handle = i.value("handle", 1u);
    r.attachment.priority = i.value("priority", 1u);
    r.attachment.created_hook = i.value("created_hook", false);
    out.push_back(std::move(r));
  }
  return out;
}

fs::path recorded_pin_dir(const std::optional<DeploymentRecord>& r) {
  if (!r || !r->ebpf.is_object()) return {};
  return r->ebpf.value("pin_dir", std::string());
}

}  // namespace

void check_ebpf_inputs(const DeployOptions& o) {
  if (o.unload) return;
  const auto rendered = check_rendered_dir(o.rendered_dir, DeployTarget::ebpf);
  const auto ports = parse_ebpf_interfaces(o.interfaces);
  if (ports.empty())
    throw InputError("--target ebpf needs the switch ports: -i PORT@IFACE for every port, e.g. -i 0@eth1 -i 1@eth2");
  // Every port a frame can leave on needs an interface: without one the program would drop
  // what the model sends there (a route's out port, a pose binding's clone port).
  const auto maps = ebpf::load_maps_file(rendered.file(std::string(ebpf::kMapsFile)));
  auto given = [&](std::int64_t port) {
    return std::any_of(ports.begin(), ports.end(), [&](const PortIface& p) { return p.port == port; });
  };
  for (const auto& e : maps.entries)
    for (const auto& v : e.value)
      if ((e.map == ebpf::kRouteMap && v.field == "out_port") ||
          ((e.map == ebpf::kTaskMap || e.map == ebpf::kTaskPortMap) && v.field == "clone_port" &&
           std::any_of(e.value.begin(), e.value.end(), [](const ebpf::FieldValue& k) {
             return k.field == "kind" && k.value == static_cast<std::int64_t>(wire::TaskKind::pose_correction);
           })))
        if (!given(v.value))
          throw InputError(fmt::format("{}: port {} is a {} but no -i {}@IFACE gives it an interface",
                                       rendered.file(std::string(ebpf::kMapsFile)).string(), v.value,
                                       v.field == "out_port" ? "route's out port" : "pose binding's clone port", v.value));
  if (!o.dry_run)
    for (const auto& p : ports)
      if (::if_nametoindex(p.name.c_str()) == 0)
        throw InputError(fmt::format("--interface {}@{}: no interface {} on this host", p.port, p.name, p.name));
}

namespace {

class EbpfDeployment : public TargetDeployment {
 public:
  EbpfDeployment(const DeployOptions& o, ProcessRunner& runner)
      : o_(o),
        runner_(runner),
        rendered_((check_ebpf_inputs(o), check_rendered_dir(o.rendered_dir, DeployTarget::ebpf))),
        maps_file_(rendered_.file(std::string(ebpf::kMapsFile))),
        maps_(ebpf::load_maps_file(maps_file_)),
        ports_(parse_ebpf_interfaces(o.interfaces)) {}

  std::string target_name() const override { return "ebpf"; }
  std::string endpoint_label() const override { return "tc ingress of " + ports_label(); }
  std::string ports_label() const {
    std::vector<std::string> names;
    for (const auto& p : ports_) names.push_back(fmt::format("{}@{}", p.port, p.name));
    return fmt::format("{}", fmt::join(names, ", "));
  }
  const RenderedDir& rendered() const override { return rendered_; }
  std::string config_file() const override { return maps_file_.string(); }
  std::string who_reports() const override { return "the kernel's maps under " + pin_dir_.string(); }

  std::vector<DeployStep> steps() override {
    return {{"reach", false, [this](DeployContext& ctx) { reach(ctx); }},
            {"build", false, [this](DeployContext& ctx) { build(ctx); }},
            {"load", true, [this](DeployContext& ctx) { load(ctx); }}};
  }

  std::string rollback_promise(const DeployContext& ctx) const override {
    if (ctx.previous)
      return fmt::format("# on a failure from here on, the previous program (pinned in {}) is attached again and the "
                         "new pins are removed\n",
                         recorded_pin_dir(ctx.previous).string());
    return "# on a failure from here on, the new program is detached again (the clsact qdisc removed where this "
           "deploy added it) and its pins removed\n";
  }

  std::vector<std::string> read_back(DeployContext& ctx) override {
    if (ctx.dry_run()) return {};
    // Through the pins, as `task` will find them, not through the loader's descriptors.
    const auto pinned = ebpf::MapSet::open_pinned(pin_dir_, maps_.layouts);
    // Not the tremor state: once attached, the program writes it with the first command.
    std::vector<ebpf::MapEntry> configured;
    for (const auto& e : maps_.entries)
      if (e.map != ebpf::kTremorMap) configured.push_back(e);
    auto diffs = pinned.verify_entries(maps_.layouts, configured);
    const auto ports = pinned.verify_entries(maps_.layouts, ebpf::port_map_entries(port_interfaces_));
    diffs.insert(diffs.end(), ports.begin(), ports.end());
    for (const auto& i : attached_) {
      const std::uint32_t id = ebpf::tc_attached_program(i.attachment.ifindex);
      if (id != program_id_)
        diffs.push_back(fmt::format("{} (port {}): tc ingress runs program id {}, not the new program {}", i.name, i.port,
                                    id, program_id_));
    }
    return diffs;
  }

  std::string verified_summary() const override {
    return fmt::format("{}, {}", count_of(maps_.entries.size(), "map entry"), count_of(ports_.size(), "port"));
  }

  void complete_record(DeploymentRecord& record) const override {
    record.ebpf = {{"pin_dir", pin_dir_.string()}, {"program_id", program_id_}, {"interfaces", interfaces_json(attached_)}};
  }

  // Runs after the new deployment is recorded (run_deployment commits, then asks for this
  // line): only now may the previous one lose what a rollback would have needed, its pins
  // and the interfaces that are no longer ports.
  std::string ok_line(const DeployContext& ctx, const std::string& summary) const override {
    for (const auto& was : interfaces_from(ctx.previous ? ctx.previous->ebpf : nlohmann::json())) {
      if (std::any_of(ports_.begin(), ports_.end(), [&](const PortIface& p) { return p.name == was.name; })) continue;
      try {
        ebpf::tc_detach(was.attachment);
        ctx.log << fmt::format("detached the previous program from {} (no longer a port)\n", was.name);
      } catch (const std::exception& e) {
        ctx.log << fmt::format("# could not detach the previous program from {}: {}\n", was.name, e.what());
      }
    }
    if (const fs::path old = recorded_pin_dir(ctx.previous); !old.empty() && old != pin_dir_)
      ebpf::unpin_all(old, maps_.layouts);
    return fmt::format("ok: '{}' runs {} (program id {}, pinned in {}) on {}, verified ({})", o_.switch_name,
                       rendered_.dir.string(), program_id_, pin_dir_.string(), ports_label(), summary);
  }

  std::string roll_back(DeployContext& ctx) override {
    std::vector<std::string> done, failed;
    const auto previous_ifaces = interfaces_from(ctx.previous ? ctx.previous->ebpf : nlohmann::json());
    int previous_fd = -1;
    if (const fs::path old = recorded_pin_dir(ctx.previous); !old.empty()) {
      try {
        previous_fd = ebpf::open_pinned_program(old);
      } catch (const std::exception& e) {
        failed.push_back(e.what());
      }
    }
    for (const auto& i : attached_) {
      try {
        const auto was = std::find_if(previous_ifaces.begin(), previous_ifaces.end(),
                                      [&](const RecordedInterface& p) { return p.attachment.ifindex == i.attachment.ifindex; });
        if (was != previous_ifaces.end() && previous_fd >= 0) {
          ebpf::tc_attach(i.attachment.ifindex, previous_fd, program_id_);
          done.push_back(i.name + ": previous program attached again");
        } else {
          ebpf::tc_detach(i.attachment);
          done.push_back(i.name + (i.attachment.created_hook ? ": detached, clsact qdisc removed" : ": detached"));
        }
      } catch (const std::exception& e) {
        failed.push_back(fmt::format("{}: {}", i.name, e.what()));
      }
    }
    if (previous_fd >= 0) ::close(previous_fd);
    program_.reset();
    if (!pin_dir_.empty()) ebpf::unpin_all(pin_dir_, maps_.layouts);
    if (!failed.empty())
      return fmt::format("ROLLBACK INCOMPLETE: {}\n  {}", fmt::join(done, "; "), fmt::join(failed, "\n  "));
    if (done.empty()) return "rolled back: nothing had been attached; the new pins were removed";
    return fmt::format("rolled back: {}; the new pins were removed", fmt::join(done, "; "));
  }

 private:
  void reach(DeployContext& ctx) {
    ctx.act(fmt::format("check that {} is a BPF filesystem and the interfaces exist", o_.bpf_pin_root.parent_path().string()),
            [&] {
              struct statfs st{};
              const fs::path fsroot = o_.bpf_pin_root.parent_path();
              if (::statfs(fsroot.c_str(), &st) != 0 || st.f_type != kBpfFsMagic)
                throw StepFailure("reach", fmt::format("{} is not a BPF filesystem (mount -t bpf bpf {})", fsroot.string(),
                                                       fsroot.string()));
              const std::uint32_t previous_id = ctx.previous && ctx.previous->ebpf.is_object()
                                                    ? ctx.previous->ebpf.value("program_id", 0u)
                                                    : 0u;
              for (const auto& p : ports_) {
                const unsigned ifindex = ::if_nametoindex(p.name.c_str());
                if (ifindex == 0) throw StepFailure("reach", fmt::format("no interface {} (port {})", p.name, p.port));
                if (ifindex >= ebpf::kIfindexLimit)
                  throw StepFailure("reach", fmt::format("{} has ifindex {}; the program finds ports by ifindex below {}",
                                                         p.name, ifindex, ebpf::kIfindexLimit));
                const std::uint32_t there = ebpf::tc_attached_program(ifindex);
                if (there != 0 && there != previous_id)
                  throw StepFailure("reach", fmt::format("{} already runs BPF program id {} at tc ingress, which edgep4 "
                                                         "did not attach here: remove it first (tc filter del dev {} ingress)",
                                                         p.name, there, p.name));
                port_interfaces_.push_back({p.port, ifindex});
              }
            });
    stage_rendered(ctx, rendered_, ctx.state.pending() / "rendered");
  }

  void build(DeployContext& ctx) {
    const fs::path object = ctx.state.pending() / std::string(ebpf::kObjectFile);
    ProcessRequest request;
    request.argv = ebpf::compile_command(ctx.state.pending() / "rendered" / std::string(ebpf::kProgramFile), object, o_.clang);
    request.timeout = o_.build_timeout;
    run_step(runner_, "build", std::move(request));
    if (runner_.executes() && !fs::is_regular_file(object))
      throw StepFailure("build", fmt::format("clang exited 0 but did not write {}", object.string()));
  }

  void load(DeployContext& ctx) {
    const fs::path object = ctx.state.pending() / std::string(ebpf::kObjectFile);
    pin_dir_ = new_pin_dir(o_);
    ctx.act(fmt::format("load {} (the kernel verifier runs), pin its maps and program in {}, write {} entries of {} "
                        "and the port maps",
                        object.string(), pin_dir_.string(), maps_.entries.size(), maps_file_.string()),
            [&] {
              program_.emplace(object);
              program_->check_layouts(maps_.layouts);
              program_->pin(pin_dir_);
              program_->maps().write_entries(maps_.layouts, maps_.entries);
              program_->maps().write_entries(maps_.layouts, ebpf::port_map_entries(port_interfaces_));
              program_id_ = ebpf::program_id(program_->program_fd());
            });
    const std::uint32_t previous_id =
        ctx.previous && ctx.previous->ebpf.is_object() ? ctx.previous->ebpf.value("program_id", 0u) : 0u;
    for (std::size_t k = 0; k < ports_.size(); ++k) {
      const auto& p = ports_[k];
      ctx.act(fmt::format("attach it at tc ingress of {} (port {}){}", p.name, p.port,
                          ctx.previous ? ", replacing the previous program there" : ""),
              [&] {
                RecordedInterface r{p.port, p.name, ebpf::tc_attach(port_interfaces_[k].ifindex, program_->program_fd(), previous_id)};
                // An interface the previous deployment had hooked keeps its recorded hook, so
                // the last unload still removes the qdisc edgep4 created.
                for (const auto& was : interfaces_from(ctx.previous ? ctx.previous->ebpf : nlohmann::json()))
                  if (was.attachment.ifindex == r.attachment.ifindex) r.attachment.created_hook = was.attachment.created_hook;
                attached_.push_back(r);
              });
    }
    for (const auto& was : interfaces_from(ctx.previous ? ctx.previous->ebpf : nlohmann::json()))
      if (std::none_of(ports_.begin(), ports_.end(), [&](const PortIface& p) { return p.name == was.name; }))
        ctx.dry_note(fmt::format("once verified, the previous program is detached from {} (no longer a port)", was.name));
  }

  const DeployOptions& o_;
  ProcessRunner& runner_;
  RenderedDir rendered_;
  fs::path maps_file_;
  ebpf::MapsFile maps_;
  std::vector<PortIface> ports_;
  std::vector<ebpf::PortInterface> port_interfaces_;
  fs::path pin_dir_;
  std::optional<ebpf::LoadedProgram> program_;
  std::uint32_t program_id_ = 0;
  std::vector<RecordedInterface> attached_;
};

}  // namespace

std::unique_ptr<TargetDeployment> make_ebpf_deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream&) {
  return std::make_unique<EbpfDeployment>(o, runner);
}

DeployResult unload_ebpf(const DeployOptions& o, std::ostream& log) {
  SwitchState state(o.state_root, DeployTarget::ebpf, o.endpoint);
  const auto record = state.current_record();
  if (!record) throw InputError(fmt::format("no eBPF deployment named '{}' is recorded in {}", o.switch_name, state.dir().string()));
  if (!o.dry_run) state.begin();  // the lock: no deploy or task of this switch meanwhile
  log << fmt::format("== unload eBPF switch '{}' (deployed {} from {}){}\n", o.switch_name, record->deployed_at,
                     record->source_dir, o.dry_run ? ", dry run: nothing is executed" : "");
  const auto layouts = ebpf::map_layouts(TaskConfig{}, 1);
  const fs::path pins = recorded_pin_dir(record);
  const std::uint32_t id = record->ebpf.is_object() ? record->ebpf.value("program_id", 0u) : 0u;
  for (const auto& i : interfaces_from(record->ebpf)) {
    if (o.dry_run) {
      log << fmt::format("# would detach program {} from {}{}\n", id, i.name,
                         i.attachment.created_hook ? " and remove the clsact qdisc edgep4 added" : "");
      continue;
    }
    const std::uint32_t there = ebpf::tc_attached_program(i.attachment.ifindex);
    if (there != 0 && there != id) {
      log << fmt::format("# {} runs program {} now, not edgep4's {}: left alone\n", i.name, there, id);
      continue;
    }
    ebpf::tc_detach(i.attachment);
    log << fmt::format("detached from {}{}\n", i.name, i.attachment.created_hook ? " (clsact qdisc removed)" : "");
  }
  if (o.dry_run) {
    log << fmt::format("# would remove the pins in {} and the record in {}\n", pins.string(), state.dir().string());
    return DeployResult{true, "dry run: would unload"};
  }
  if (!pins.empty()) ebpf::unpin_all(pins, layouts);
  std::error_code ec;
  fs::remove(pins.parent_path(), ec);  // the switch's directory, when now empty
  fs::remove_all(state.current_dir(), ec);  // current/, or the previous/ a crash left
  state.discard();
  log << fmt::format("ok: '{}' unloaded; the interfaces pass traffic to the host's stack again\n", o.switch_name);
  return DeployResult{true, "unloaded"};
}

}  // namespace edgep4
