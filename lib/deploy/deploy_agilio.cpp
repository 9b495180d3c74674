// Agilio: nfp4build → rtecli design-load → read-back through rtecli -j, with the previous
// design put back when anything fails after the card was touched.
#include <fmt/format.h>

#include <algorithm>
#include <ostream>
#include <sstream>

#include "deploy_driver.h"
#include "deploy_targets.h"
#include "json_input.h"
#include "p4_names.h"
#include "rte_client.h"
#include "rte_design.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

const char* kSdkHint =
    "install the Netronome Agilio SDK 6.x or pass --sdk DIR (the directory holding p4/bin/nfp4build; default "
    "/opt/netronome), or put the SDK's p4/bin on PATH";

struct AgilioTools {
  std::string nfp4build;
  std::string rtecli;
};

AgilioTools find_agilio_tools(const DeployOptions& o, std::ostream& log) {
  const auto dirs = sdk_tool_dirs(o.sdk);
  return {resolve_tool("nfp4build", dirs, o.dry_run, log, kSdkHint), resolve_tool("rtecli", dirs, o.dry_run, log, kSdkHint)};
}

// Where a design lives inside a state slot (pending/ while deploying, current/ after).
struct DesignFiles {
  fs::path root;
  fs::path nffw() const { return root / "edgep4.nffw"; }
  fs::path pif() const { return root / "pif"; }
  fs::path design_json() const { return root / "pif" / "pif_design.json"; }
  fs::path rendered() const { return root / "rendered"; }
  fs::path user_config() const { return root / "rendered" / "user_config.json"; }
};

std::vector<std::string> nfp4build_argv(const std::string& tool, const DesignFiles& d, const DeployOptions& o,
                                        const RenderedDir& rendered) {
  std::vector<std::string> argv = {tool,
                                   "-o", d.nffw().string(),
                                   "-p", d.pif().string(),
                                   "-4", (d.rendered() / "main.p4").string(),
                                   "-c", (d.rendered() / "plugin.c").string(),
                                   "-l", o.platform,
                                   "--nfp4c_p4_version", "16",
                                   "--nfp4c_I", (o.sdk / "p4" / "include" / "16" / "p4include").string()};
  // The program's own requirements first, so a user's flag can still override one.
  argv.insert(argv.end(), rendered.program_build_flags.begin(), rendered.program_build_flags.end());
  // With the flow cache disabled, the SDK's fc.c still includes <flow_cache_global_c.h>, and
  // public builds that disable it add the component's headers (Team-P4RROT/P4RROT test_builds:
  // "-I /opt/netronome/p4/components/flowcache/me/lib/flowcache/"; its template copies them,
  // "workaround for missing include"). Harmless where the SDK finds them itself.
  const auto& f = rendered.program_build_flags;
  for (std::size_t i = 0; i + 1 < f.size(); ++i)
    if (f[i] == "--disable-component" && f[i + 1] == "flowcache") {
      argv.push_back("-I");
      argv.push_back((o.sdk / "p4" / "components" / "flowcache" / "me" / "lib" / "flowcache").string());
      break;
    }
  argv.insert(argv.end(), o.build_flags.begin(), o.build_flags.end());
  return argv;
}

std::string manual_restore_hint(const std::string& rtecli, const Endpoint& ep, const DesignFiles& d) {
  return fmt::format("to restore by hand: {} -r {} -p {} design-load -f {} -p {} -c {}", rtecli, ep.host, ep.port,
                     d.nffw().string(), d.design_json().string(), d.user_config().string());
}

nlohmann::json build_options(const DeployOptions& o, const RenderedDir& rendered) {
  return {{"platform", o.platform}, {"program_flags", rendered.program_build_flags}, {"flags", o.build_flags}};
}

bool same_bytes(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (!fs::is_regular_file(a, ec) || !fs::is_regular_file(b, ec)) return false;
  return read_text_file(a) == read_text_file(b);
}

// A design-load takes tens of seconds and restarts the datapath; when the program is the
// one running (same main.p4 and plugin.c, built with the same options by an edgep4 deploy
// whose firmware is still in the slot), reloading user_config.json is enough.
bool firmware_reusable(const DeployOptions& o, const SwitchState& state, const std::optional<DeploymentRecord>& previous,
                       const RenderedDir& rendered) {
  const fs::path& rendered_dir = rendered.dir;
  if (o.full_reload || !previous || previous->build != build_options(o, rendered)) return false;
  const DesignFiles prev{state.current_dir()};
  std::error_code ec;
  return fs::is_regular_file(prev.nffw(), ec) && fs::is_regular_file(prev.design_json(), ec) &&
         same_bytes(prev.rendered() / "main.p4", rendered_dir / "main.p4") &&
         same_bytes(prev.rendered() / "plugin.c", rendered_dir / "plugin.c");
}

// Puts the card back to what it ran before; returns the sentence that tells the user.
std::string rollback(RteClient& rte, const AgilioTools& tools, const DeployOptions& o, SwitchState& state,
                     const std::optional<DeploymentRecord>& previous, bool loaded_before, bool config_only,
                     std::ostream& log) {
  const DesignFiles prev{state.current_dir()};
  std::error_code ec;
  const bool restorable = previous && fs::is_regular_file(prev.nffw(), ec) && fs::is_regular_file(prev.design_json(), ec) &&
                          fs::is_regular_file(prev.user_config(), ec);
  try {
    if (restorable && config_only) {
      // The firmware was never replaced: putting the old configuration back is enough, and
      // when even that does not verify, the full reload below still can.
      try {
        rte.run("rollback", {"config-reload", "-c", prev.user_config().string()}, false, o.load_timeout);
        if (rte.verify("rollback", load_rte_config(prev.user_config()), RteClient::Registers::note_changes).empty())
          return fmt::format("rolled back: the previous configuration (rendered from {}, deployed {}) is reloaded on "
                             "RTE {} and verified; the firmware was not changed",
                             previous->source_dir, previous->deployed_at, o.endpoint.str());
      } catch (const std::exception& e) {
        log << fmt::format("# reloading the previous configuration failed ({}); loading the previous design\n", e.what());
      }
    }
    if (restorable) {
      rte.design_load("rollback", prev.nffw(), prev.design_json(), prev.user_config(), o.load_timeout);
      const auto diffs = rte.verify("rollback", load_rte_config(prev.user_config()), RteClient::Registers::note_changes);
      if (!diffs.empty())
        return fmt::format("ROLLBACK INCOMPLETE: the previous design (rendered from {}, deployed {}) was loaded again, "
                           "but its read-back differs:\n  {}\n{}",
                           previous->source_dir, previous->deployed_at, fmt::join(diffs, "\n  "),
                           manual_restore_hint(tools.rtecli, o.endpoint, prev));
      return fmt::format("rolled back: the previous design (rendered from {}, deployed {}) is loaded again on RTE {} "
                         "and verified",
                         previous->source_dir, previous->deployed_at, o.endpoint.str());
    }
    rte.design_unload("rollback", o.load_timeout);
    if (loaded_before)
      return fmt::format("rolled back as far as possible: the design loaded before was not deployed by edgep4 (no record "
                         "in {}), so it cannot be restored; the failed design was unloaded and the card has no design now",
                         state.dir().string());
    return "rolled back: the failed design was unloaded; the card has no design loaded, as before";
  } catch (const std::exception& e) {
    return fmt::format("ROLLBACK FAILED, the switch state is unknown: {}\n{}", e.what(),
                       restorable ? manual_restore_hint(tools.rtecli, o.endpoint, prev)
                                  : std::string("no earlier edgep4 design is recorded for this switch"));
  }
}

}  // namespace

void check_agilio_inputs(const DeployOptions& o) {
  const auto rendered = check_rendered_dir(o.rendered_dir, DeployTarget::agilio);
  load_rte_config(rendered.file("user_config.json"));
  if (!o.dry_run) {
    std::ostringstream ignored;
    find_agilio_tools(o, ignored);
  }
}

namespace {

class AgilioDeployment : public TargetDeployment {
 public:
  AgilioDeployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log)
      : o_(o),
        runner_(runner),
        rendered_(check_rendered_dir(o.rendered_dir, DeployTarget::agilio)),
        config_(load_rte_config(rendered_.file("user_config.json"))),
        tools_(find_agilio_tools(o, log)),
        rte_(runner, tools_.rtecli, o.endpoint, o.query_timeout) {}

  std::string target_name() const override { return "agilio"; }
  std::string endpoint_label() const override { return "RTE " + o_.endpoint.str(); }
  const RenderedDir& rendered() const override { return rendered_; }
  std::string config_file() const override { return rendered_.file("user_config.json").string(); }
  std::string who_reports() const override { return "RTE " + o_.endpoint.str(); }

  std::vector<DeployStep> steps() override {
    return {{"reach", false, [this](DeployContext& ctx) { reach(ctx); }},
            {"build", false, [this](DeployContext& ctx) { build(ctx); }},
            {"load", true, [this](DeployContext& ctx) { load(ctx); }}};
  }

  std::string rollback_promise(const DeployContext& ctx) const override {
    if (ctx.previous)
      return fmt::format("# on a failure from here on, the previous design in {} is loaded again\n",
                         ctx.state.current_dir().string());
    return "# on a failure from here on, the new design is unloaded again\n";
  }

  std::vector<std::string> read_back(DeployContext& ctx) override {
    std::vector<std::string> notes;
    auto diffs = rte_.verify("verify", config_, RteClient::Registers::note_changes, &notes);
    for (const auto& n : notes) ctx.log << "# note: " << n << "\n";
    if (diffs.empty()) clone_check(ctx);
    return diffs;
  }

  std::string verified_summary() const override {
    std::size_t rules = 0;
    for (const auto& t : config_.tables) rules += t.rules.size();
    return fmt::format("{}, {}, {}", count_of(config_.tables.size(), "table"), count_of(rules, "rule"),
                       count_of(config_.registers.size(), "register setting"));
  }

  void complete_record(DeploymentRecord& record) const override {
    record.build = build_options(o_, rendered_);
    record.rte_keys = rte_key_map_to_json(key_map_);
  }

  std::string ok_line(const DeployContext&, const std::string& summary) const override {
    return fmt::format("ok: '{}' runs {} on RTE {}, verified ({}{})", o_.switch_name, rendered_.dir.string(),
                       o_.endpoint.str(), summary, reload_config_ ? "; configuration reloaded, firmware kept" : "");
  }

  std::string roll_back(DeployContext& ctx) override {
    return rollback(rte_, tools_, o_, ctx.state, ctx.previous, loaded_before_, reload_config_, ctx.log);
  }

 private:
  void reach(DeployContext& ctx) {
    ctx.act(fmt::format("check that {} accepts TCP connections", o_.endpoint.str()), [&] {
      if (auto why = tcp_connect_error(o_.endpoint, o_.connect_timeout))
        throw StepFailure("reach", fmt::format("RTE {} is not reachable: {}. Is nfp-sdk6-rte running on that host "
                                               "(RTE Thrift port, default {})? Set the address with --rte HOST:PORT",
                                               o_.endpoint.str(), *why, kRteDefaultPort));
    });
    loaded_before_ = rte_.is_loaded("reach");
    // A dry run cannot ask the card; it shows the plan for the recorded state (a design loaded).
    reload_config_ = firmware_reusable(o_, ctx.state, ctx.previous, rendered_) && (loaded_before_ || ctx.dry_run());
    stage_rendered(ctx, rendered_, DesignFiles{ctx.state.pending()}.rendered());
  }

  void build(DeployContext& ctx) {
    const DesignFiles next{ctx.state.pending()};
    if (reload_config_) {
      const DesignFiles running{ctx.state.current_dir()};
      ctx.log << fmt::format("# main.p4 and plugin.c are those of the running design (deployed {}), built with the "
                             "same options: its firmware is kept and only user_config.json is reloaded (--full-reload "
                             "rebuilds)\n",
                             ctx.previous->deployed_at);
      // The slot stays self-contained: a later rollback to it needs its firmware.
      ctx.act(fmt::format("copy the firmware {} and {} into the new slot", running.nffw().string(),
                          running.pif().string()),
              [&] {
                fs::copy_file(running.nffw(), next.nffw());
                copy_tree(running.pif(), next.pif());
              });
      respell_for_build(ctx);
      return;
    }
    ProcessRequest build;
    build.argv = nfp4build_argv(tools_.nfp4build, next, o_, rendered_);
    build.cwd = next.root;  // nfp4build leaves Makefile-nfp4build and friends in its working directory
    build.timeout = o_.build_timeout;
    run_step(runner_, "build", std::move(build));
    std::error_code ec;
    if (runner_.executes())
      for (const auto& f : {next.nffw(), next.design_json()})
        if (!fs::is_regular_file(f, ec))
          throw StepFailure("build", fmt::format("nfp4build exited 0 but did not write {}", f.string()));
    check_generated_clones(ctx, next);
    respell_for_build(ctx);
  }

  // A clone whose destination the generator did not take from action data or a constant
  // goes nowhere (docs/agilio-sdk.md row 1): better refused here than loaded.
  void check_generated_clones(DeployContext& ctx, const DesignFiles& next) const {
    const fs::path actions = next.pif() / "pif_actions.c";
    ctx.act(fmt::format("check in {} that every clone takes its destination from action data or a constant",
                        actions.string()),
            [&] {
              std::error_code ec;
              if (!fs::is_regular_file(actions, ec)) {
                ctx.log << fmt::format("# note: nfp4build wrote no {}: the clones' destination was not checked\n",
                                       actions.string());
                return;
              }
              const auto clones = generated_clones(read_text_file(actions));
              for (const auto& c : clones)
                if (!c.from_action_data_or_constant)
                  throw StepFailure("build", fmt::format("{} line {}: the generated clone takes its destination from "
                                                         "'{}', neither action data nor a constant: its clones would "
                                                         "go nowhere (render the program again with this edgep4)",
                                                         actions.string(), c.line, c.spec));
              if (clones.empty() && rendered_program_clones())
                ctx.log << fmt::format("# note: {} holds no clone the program makes: the clones' destination was not "
                                       "checked\n",
                                       actions.string());
            });
  }

  bool rendered_program_clones() const {
    return read_text_file(rendered_.file("main.p4")).find("clone(CloneType.I2E") != std::string::npos;
  }

  // Whether the NFP clones as the program expects (clone_spec bit 31 -> port, instance_type 8)
  // cannot be shown without traffic; the program counts what happens (clone_requested in
  // ingress, clone_seen in egress) and deploy reports it. Never a failure: before the first
  // pose frame there is nothing to see, and the tables verified.
  void clone_check(DeployContext& ctx) {
    const std::string requested_reg(p4names::kRegCloneRequested), seen_reg(p4names::kRegCloneSeen);
    if (ctx.dry_run()) {
      ctx.log << fmt::format("# if the build declares registers {} and {}, they are read for the clone check\n",
                             requested_reg, seen_reg);
      return;
    }
    auto declared = [&](const std::string& r) {
      return std::find(design_registers_.begin(), design_registers_.end(), r) != design_registers_.end();
    };
    if (!declared(requested_reg) || !declared(seen_reg)) return;
    std::vector<unsigned long long> requested, seen;
    try {
      auto read = [&](const std::string& reg, unsigned count) {
        const auto r = rte_.run("verify", {"registers", "get", "-r", reg, "-i", "0", "-c", std::to_string(count)}, true);
        std::vector<unsigned long long> out;
        for (const auto& v : parse_rte_register_values(r.out, "rtecli registers get -r " + reg)) out.push_back(std::stoull(v));
        if (out.size() < count) throw RuntimeError(fmt::format("{} read back {} values, not {}", reg, out.size(), count));
        return out;
      };
      requested = read(requested_reg, 1);
      seen = read(seen_reg, 2);
    } catch (const std::exception& e) {
      ctx.log << fmt::format("# note: clone check: the registers could not be read ({}); nothing is known about the "
                             "clone path\n",
                             e.what());
      return;
    }
    const auto calls = requested[0], clones = seen[0], last = seen[1];
    const std::string manual = fmt::format("{} -r {} -p {} -j registers get -r {} -i 0 -c 2", tools_.rtecli,
                                           o_.endpoint.host, o_.endpoint.port, seen_reg);
    if (clones > 0) {
      ctx.log << fmt::format("# note: clone check: {} = {}, {} = [{}, 0x{:x}]: I2E clones reach egress with "
                             "instance_type 8, as the program expects\n",
                             requested_reg, calls, seen_reg, clones, last);
    } else if (calls == 0) {
      ctx.log << fmt::format("# note: clone check: {} = 0: no pose correction has cloned a frame since the load, so "
                             "the clone path is not shown yet on this card; after pose traffic, {} tells\n",
                             requested_reg, manual);
    } else if (last & p4names::kCloneSeenMarker) {
      ctx.log << fmt::format("# note: clone check: PROBLEM: {} = {}, but no clone reached egress with instance_type 8; "
                             "egress saw instance_type {}: the clone's egress branch (the robot's corrected copy) "
                             "does not run on this card (p4/README.md, clone check)\n",
                             requested_reg, calls, last & 0xff);
    } else {
      ctx.log << fmt::format("# note: clone check: PROBLEM: {} = {}, but egress saw no packet with an instance_type "
                             "other than 0: the clones do not reach egress, or arrive marked as originals "
                             "(p4/README.md, clone check)\n",
                             requested_reg, calls);
    }
  }

  // The SDK decides how a metadata match key is spelt: take it from the build's
  // pif_design.json and rewrite the pending user_config.json (what is loaded, verified and
  // recorded) to that spelling.
  void respell_for_build(DeployContext& ctx) {
    const DesignFiles next{ctx.state.pending()};
    if (ctx.dry_run()) {
      ctx.log << fmt::format("# a dry run cannot read the build: a real run takes the metadata match keys' spelling "
                             "from {} and rewrites {} to it before loading\n",
                             next.design_json().string(), next.user_config().string());
      return;
    }
    try {
      const auto design = JsonDocument::load(next.design_json());
      map_rte_metadata_keys(config_, design.raw(), next.design_json().string(), key_map_);
      design_registers_ = rte_design_registers(design.raw());
    } catch (const std::exception& e) {
      throw StepFailure("build", e.what());
    }
    respell_rte_keys_in_file(next.user_config(), key_map_);
    config_ = respell_rte_keys(config_, key_map_);
    const auto changed = describe_respelt_keys(key_map_);
    if (!changed.empty())
      ctx.log << fmt::format("# user_config.json: metadata keys as the build spells them: {}\n", changed);
  }

  void load(DeployContext& ctx) {
    const DesignFiles next{ctx.state.pending()};
    if (reload_config_) {
      rte_.run("load", {"config-reload", "-c", next.user_config().string()}, false, o_.load_timeout);
      return;
    }
    ctx.dry_note("if status reported a design loaded, it is unloaded first:");
    if (loaded_before_ || ctx.dry_run()) rte_.design_unload("load", o_.load_timeout);
    rte_.design_load("load", next.nffw(), next.design_json(), next.user_config(), o_.load_timeout);
  }

  const DeployOptions& o_;
  ProcessRunner& runner_;
  RenderedDir rendered_;
  RteConfig config_;
  AgilioTools tools_;
  RteClient rte_;
  bool loaded_before_ = false;
  bool reload_config_ = false;
  RteKeyMap key_map_;                       // our metadata keys -> the build's spelling
  std::vector<std::string> design_registers_;  // vendor.register_info of the build
};

}  // namespace

std::unique_ptr<TargetDeployment> make_agilio_deployment(const DeployOptions& o, ProcessRunner& runner,
                                                         std::ostream& log) {
  return std::make_unique<AgilioDeployment>(o, runner, log);
}

}  // namespace edgep4
