// deploy --target bmv2 --p4runtime: p4c-bm2-ss -> simple_switch_grpc (started here, or the
// running one) -> SetForwardingPipelineConfig -> rules in batches -> Read.
#include "p4runtime_deploy.h"

#include <fmt/format.h>
#include <grpcpp/grpcpp.h>

#include <charconv>
#include <ostream>
#include <sstream>

#include "deploy_driver.h"
#include "deploy_targets.h"
#include "json_input.h"
#include "p4runtime_changes.h"

namespace edgep4::p4rt {
namespace fs = std::filesystem;

namespace {
const char* kHint =
    "install BMv2 with its P4Runtime server (simple_switch_grpc) and the P4 compiler p4c (p4c-bm2-ss), or put them "
    "on PATH";

std::uint64_t parse_u64(const std::string& text, const std::string& origin, const std::string& whole) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw InputError(fmt::format("{} = '{}': expected an election id, N or HIGH:LOW (unsigned 64-bit numbers)", origin, whole));
  return v;
}
}  // namespace

ElectionId parse_election_id(const std::string& text, const std::string& origin) {
  const auto colon = text.find(':');
  ElectionId id;
  if (colon == std::string::npos) {
    id = {0, parse_u64(text, origin, text)};
  } else {
    id = {parse_u64(text.substr(0, colon), origin, text), parse_u64(text.substr(colon + 1), origin, text)};
  }
  // 0 is how P4Runtime spells "no election id" (a backup that never becomes primary).
  if (id.high == 0 && id.low == 0) throw InputError(fmt::format("{} = '{}': the election id must not be 0", origin, text));
  return id;
}

std::string format_election_id(const ElectionId& id) { return fmt::format("{}:{}", id.high, id.low); }

ElectionId election_id_for(const P4RuntimeChannel& channel, const std::optional<DeploymentRecord>& record) {
  if (channel.election_id) return {channel.election_id->first, channel.election_id->second};
  if (record && record->p4runtime.is_object() && record->p4runtime.contains("election_id") &&
      record->p4runtime["election_id"].is_string())
    return parse_election_id(record->p4runtime["election_id"].get<std::string>(), "the state slot's election_id");
  return {0, 1};
}

std::uint64_t device_id_for(const P4RuntimeChannel& channel, const std::optional<DeploymentRecord>& record) {
  if (channel.device_id) return *channel.device_id;
  if (record && record->p4runtime.is_object() && record->p4runtime.contains("device_id")) {
    const auto& id = record->p4runtime["device_id"];
    if (!id.is_number_unsigned())
      throw InputError(fmt::format("the state slot's p4runtime.device_id = {}: expected an unsigned integer (redeploy, "
                                   "or give --device-id)",
                                   id.dump()));
    return id.get<std::uint64_t>();
  }
  return 0;
}

SlotProgram load_slot_program(const fs::path& root) {
  const fs::path p4info = root / "main.p4info.txt";
  const fs::path runtime = root / "rendered" / "runtime.json";
  SlotProgram p{P4InfoIndex(load_p4info_text(p4info), p4info.string()), read_text_file(root / "main.json"), {}, {}};
  p.counts = entities_from_runtime_json(JsonDocument::load(runtime).raw(), p.index, runtime.string());
  p.entities = entities_of(p.counts);
  return p;
}

void check_p4runtime_deploy_inputs(const DeployOptions& o) {
  const auto rendered = check_rendered_dir(o.rendered_dir, DeployTarget::bmv2);
  if (!fs::is_regular_file(rendered.file("runtime.json")))
    throw InputError(fmt::format("{}: no runtime.json (render --target bmv2 writes it; render again with this edgep4)",
                                 rendered.dir.string()));
  JsonDocument::load(rendered.file("runtime.json"));
  if (!o.interfaces.empty() && !is_local_host(o.endpoint.host))
    throw InputError(fmt::format("--interface starts simple_switch_grpc on this machine, but --p4runtime {} is not "
                                 "local; drop --interface to reprogram a switch running there",
                                 o.endpoint.str()));
  for (const auto& i : o.interfaces)
    if (i.find('@') == std::string::npos || i.front() == '@' || i.back() == '@')
      throw InputError(fmt::format("--interface = '{}': expected PORT@IFACE, e.g. 0@veth0", i));
  if (!o.dry_run) {
    std::ostringstream ignored;
    resolve_tool("p4c-bm2-ss", {}, false, ignored, kHint);
    if (!o.interfaces.empty()) resolve_tool("simple_switch_grpc", {}, false, ignored, kHint);
  }
}

namespace {

fs::path root_of_pending(const DeployContext& ctx) { return ctx.state.pending(); }

class P4RuntimeDeployment : public TargetDeployment {
 public:
  P4RuntimeDeployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log,
                      const std::optional<DeploymentRecord>& previous)
      : o_(o),
        runner_(runner),
        rendered_((check_p4runtime_deploy_inputs(o), check_rendered_dir(o.rendered_dir, DeployTarget::bmv2))),
        p4c_(resolve_tool("p4c-bm2-ss", {}, o.dry_run, log, kHint)),
        grpc_switch_(o.interfaces.empty() ? "" : resolve_tool("simple_switch_grpc", {}, o.dry_run, log, kHint)),
        election_(election_id_for(*o.p4runtime, previous)),
        device_(device_id_for(*o.p4runtime, previous)) {}

  std::string target_name() const override { return "bmv2"; }
  std::string endpoint_label() const override {
    return fmt::format("P4Runtime {}, device {}, election id {}", o_.endpoint.str(), device_,
                       format_election_id(election_));
  }
  const RenderedDir& rendered() const override { return rendered_; }
  std::string config_file() const override { return rendered_.file("runtime.json").string(); }
  std::string who_reports() const override { return "a P4Runtime Read of " + o_.endpoint.str(); }

  std::vector<DeployStep> steps() override {
    return {{"reach", false, [this](DeployContext& ctx) { reach(ctx); }},
            {"build", false, [this](DeployContext& ctx) { build(ctx); }},
            {"load", true, [this](DeployContext& ctx) { load(ctx); }}};
  }

  std::string rollback_promise(const DeployContext& ctx) const override {
    if (start_) return "# on a failure from here on, the simple_switch_grpc started here is stopped again\n";
    if (ctx.previous && ctx.previous->p4runtime.is_object())
      return fmt::format("# on a failure from here on, the previous pipeline and rules in {} are pushed back\n",
                         ctx.state.current_dir().string());
    return "# on a failure from here on, nothing recorded can be restored\n";
  }

  std::vector<std::string> read_back(DeployContext& ctx) override {
    if (ctx.dry_run()) {
      ctx.dry_note("would read back every entity written (P4Runtime Read) and compare");
      return {};
    }
    try {
      return differences(program_->entities, client_->read(filters_for(program_->entities)), program_->index);
    } catch (const P4RuntimeError& e) {
      throw StepFailure("verify", e.what());
    }
  }

  std::string verified_summary() const override {
    if (!program_) return "rules from " + config_file();
    return fmt::format("{}, {}, {}; writes {}", count_of(program_->counts.table_entries, "table entry"),
                       count_of(program_->counts.default_actions, "default action"),
                       count_of(program_->counts.clone_sessions, "clone session"),
                       writer_ ? atomicity_name(writer_->mode()) : std::string("-"));
  }

  void complete_record(DeploymentRecord& record) const override {
    record.bmv2_pid = started_ ? started_->pid : (previous_pid_);
    record.p4runtime = {{"device_id", device_}, {"election_id", format_election_id(election_)}};
    if (writer_) record.p4runtime["atomicity"] = atomicity_name(writer_->mode());
  }

  std::string ok_line(const DeployContext&, const std::string& summary) const override {
    return fmt::format("ok: '{}' runs {} on P4Runtime {}{}, verified ({})", o_.switch_name, rendered_.dir.string(),
                       o_.endpoint.str(), started_ ? fmt::format(" (simple_switch_grpc pid {})", started_->pid) : "",
                       summary);
  }

  std::string roll_back(DeployContext& ctx) override {
    if (start_) {
      if (!started_)
        return fmt::format("rolled back: the simple_switch_grpc this deploy started is not running; nothing listens "
                           "on {}, as before",
                           o_.endpoint.str());
      client_.reset();
      runner_.stop_background(*started_);
      return fmt::format("rolled back: the simple_switch_grpc started by this deploy (pid {}) was stopped; nothing "
                         "listens on {}, as before",
                         started_->pid, o_.endpoint.str());
    }
    if (push_refused_)
      return fmt::format("the switch was not changed: it refused the pipeline push (this controller is not primary) "
                         "and runs what it ran before");
    const auto& previous = ctx.previous;
    const fs::path prev = ctx.state.current_dir();
    if (!previous || !previous->p4runtime.is_object() || !fs::is_regular_file(prev / "main.p4info.txt"))
      return fmt::format("ROLLBACK NOT POSSIBLE: the program that ran on {} before was not deployed by edgep4 over "
                         "P4Runtime (no record in {}); the switch now runs the failed design",
                         o_.endpoint.str(), ctx.state.dir().string());
    try {
      if (!client_) connect(ctx);
      const auto old = load_slot_program(prev);
      client_->set_pipeline(old.index.info(), old.device_config);
      BatchWriter writer(*client_);
      writer.apply(plan_changes({}, old.entities, old.index));
      const auto diffs = differences(old.entities, client_->read(filters_for(old.entities)), old.index);
      if (diffs.empty())
        return fmt::format("rolled back: the previous program (rendered from {}, deployed {}) runs again on {} and "
                           "verified (its registers start from 0)",
                           previous->source_dir, previous->deployed_at, o_.endpoint.str());
      return fmt::format("ROLLBACK INCOMPLETE: the previous pipeline was pushed back, but its read-back differs:\n  {}",
                         fmt::join(diffs, "\n  "));
    } catch (const std::exception& r) {
      return fmt::format("ROLLBACK FAILED, the switch state is unknown: {}\nto restore by hand: edgep4 deploy --target "
                         "bmv2 --p4runtime {} --dir {}/rendered (a copy of the previous design)",
                         r.what(), o_.endpoint.str(), prev.string());
    }
  }

 private:
  void connect(DeployContext& ctx) {
    ctx.act(fmt::format("become the primary controller of device {} on P4Runtime {} (election id {})",
                        device_, o_.endpoint.str(), format_election_id(election_)),
            [&] {
              try {
                client_ = std::make_unique<Client>(o_.endpoint.str(), device_, election_,
                                                   std::max(o_.connect_timeout, std::chrono::milliseconds(5000)));
              } catch (const P4RuntimeError& e) {
                throw StepFailure(ctx.dry_run() ? "reach" : current_step_, e.what());
              }
            });
  }

  void reach(DeployContext& ctx) {
    current_step_ = "reach";
    start_ = bmv2_switch_to_start(ctx, "P4Runtime", "--p4runtime", "simple_switch_grpc");
    const bool listening = !start_;
    previous_pid_ = ctx.previous ? ctx.previous->bmv2_pid : 0;
    // The slot's lock first (another edgep4 on this switch stops us here), then arbitration
    // before anything changes: another controller holding the switch stops us there.
    stage_rendered(ctx, rendered_, root_of_pending(ctx) / "rendered");
    if (listening) connect(ctx);
  }

  void build(DeployContext& ctx) {
    current_step_ = "build";
    compile_bmv2_program(ctx, p4c_, root_of_pending(ctx));
    // The rules against the P4Info just built: a name it lacks is an input error, before the switch changes.
    if (!ctx.dry_run()) program_ = load_slot_program(root_of_pending(ctx));
    // A running switch checks the new pipeline without changing anything (VERIFY), so a config
    // it refuses fails here, not after the switch was touched.
    if (!client_) return;
    try {
      client_->verify_pipeline(program_->index.info(), program_->device_config);
    } catch (const P4RuntimeError& e) {
      if (e.code() != static_cast<int>(grpc::StatusCode::UNIMPLEMENTED)) throw StepFailure("build", e.what());
      ctx.log << "# the switch does not offer VERIFY alone; the pipeline is checked when it is pushed\n";
    }
  }

  void load(DeployContext& ctx) {
    current_step_ = "load";
    const fs::path root = root_of_pending(ctx);
    if (start_) {
      std::vector<std::string> argv = {grpc_switch_, "--device-id", std::to_string(device_)};
      for (const auto& i : o_.interfaces) argv.insert(argv.end(), {"-i", i});
      // The program comes over P4Runtime; target options follow "--".
      argv.insert(argv.end(), {"--no-p4", "--thrift-port", std::to_string(o_.p4runtime->thrift_port), "--",
                               "--grpc-server-addr", o_.endpoint.str()});
      started_ = start_bmv2_process(ctx, argv, o_.endpoint, "P4Runtime");
      connect(ctx);
    }
    ctx.act(fmt::format("push the pipeline {} + {} (SetForwardingPipelineConfig VERIFY_AND_COMMIT)",
                        (root / "main.json").string(), (root / "main.p4info.txt").string()),
            [&] {
              try {
                client_->set_pipeline(program_->index.info(), program_->device_config);
              } catch (const P4RuntimeError& e) {
                // Not primary (another controller took over): the switch refused the push and
                // still runs what it ran; any other failure of a commit may have changed it.
                push_refused_ = e.code() == static_cast<int>(grpc::StatusCode::PERMISSION_DENIED);
                throw StepFailure("load", e.what());
              }
            });
    ctx.act(fmt::format("write the rules of {} in the strongest atomicity the switch accepts (DATAPLANE_ATOMIC, "
                        "else ROLLBACK_ON_ERROR, else CONTINUE_ON_ERROR)",
                        rendered_.file("runtime.json").string()),
            [&] {
              writer_ = std::make_unique<BatchWriter>(*client_);
              try {
                writer_->apply(plan_changes({}, program_->entities, program_->index));
              } catch (const P4RuntimeError& e) {
                throw StepFailure("load", e.what());
              }
              ctx.log << fmt::format("# {} written ({})\n", count_of(program_->entities.size(), "update"),
                                     atomicity_name(writer_->mode()));
            });
  }

  const DeployOptions& o_;
  ProcessRunner& runner_;
  RenderedDir rendered_;
  std::string p4c_, grpc_switch_;
  ElectionId election_;
  std::uint64_t device_;
  std::optional<SlotProgram> program_;
  std::unique_ptr<Client> client_;
  std::unique_ptr<BatchWriter> writer_;
  bool start_ = false;
  bool push_refused_ = false;
  std::optional<BackgroundProcess> started_;
  int previous_pid_ = 0;
  std::string current_step_ = "reach";
};

}  // namespace

DeployResult deploy_switch_p4runtime(const DeployOptions& options, ProcessRunner& runner, std::ostream& log) {
  SwitchState state(options.state_root, DeployTarget::bmv2, options.endpoint);
  const auto previous = state.current_record();
  P4RuntimeDeployment target(options, runner, log, previous);
  DeployContext ctx{options, runner, log, state, previous};
  return run_deployment(target, ctx);
}

}  // namespace edgep4::p4rt
