// BMv2: p4c-bm2-ss → simple_switch (started here, or the running one reprogrammed with
// load_new_config_file + swap_configs) → commands.txt through simple_switch_CLI → read back
// with table_dump / mirroring_get / register_read.
#include <fmt/format.h>

#include <ostream>
#include <sstream>

#include "bmv2_cli.h"
#include "deploy_driver.h"
#include "deploy_targets.h"
#include "json_input.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

const char* kBmv2Hint =
    "install BMv2 (simple_switch, simple_switch_CLI) and the P4 compiler p4c (p4c-bm2-ss), or put them on PATH";

struct Bmv2Tools {
  std::string p4c;
  std::string cli;
  std::string simple_switch;  // only needed to start one
};

Bmv2Tools find_bmv2_tools(const DeployOptions& o, std::ostream& log) {
  Bmv2Tools t;
  t.p4c = resolve_tool("p4c-bm2-ss", {}, o.dry_run, log, kBmv2Hint);
  t.cli = resolve_tool("simple_switch_CLI", {}, o.dry_run, log, kBmv2Hint);
  if (!o.interfaces.empty()) t.simple_switch = resolve_tool("simple_switch", {}, o.dry_run, log, kBmv2Hint);
  return t;
}


struct Bmv2Files {
  fs::path root;
  fs::path json() const { return root / "main.json"; }
  fs::path p4info() const { return root / "main.p4info.txt"; }
  fs::path rendered() const { return root / "rendered"; }
  fs::path commands() const { return root / "rendered" / "commands.txt"; }
};

class Cli {
 public:
  Cli(ProcessRunner& runner, std::string tool, Endpoint ep, std::chrono::milliseconds timeout)
      : runner_(runner), tool_(std::move(tool)), ep_(std::move(ep)), timeout_(timeout) {}

  // Sends `commands` in one CLI session; StepFailure on a non-zero exit or on the first
  // command that printed an error (named with its source line).
  std::vector<std::string> run(const std::string& step, const std::vector<CliCommand>& commands,
                               const std::string& label, const std::string& origin) {
    ProcessRequest req;
    req.argv = {tool_, "--thrift-ip", ep_.host, "--thrift-port", std::to_string(ep_.port)};
    for (const auto& c : commands) req.stdin_data = req.stdin_data.value_or("") + c.text + "\n";
    req.stdin_label = label;
    req.timeout = timeout_;
    const auto argv = req.argv;
    const auto r = run_step(runner_, step, std::move(req));
    if (!runner_.executes()) return std::vector<std::string>(commands.size());
    const auto parts = split_cli_output(r.out, commands.size());
    for (std::size_t i = 0; i < commands.size(); ++i)
      if (auto err = cli_error(parts[i]))
        throw StepFailure(step, fmt::format("simple_switch_CLI rejected {}:{}: '{}': {}\n  command: {}", origin,
                                            commands[i].line, commands[i].text, *err, format_command(argv, label).substr(2)));
    return parts;
  }

 private:
  ProcessRunner& runner_;
  std::string tool_;
  Endpoint ep_;
  std::chrono::milliseconds timeout_;
};

std::vector<CliCommand> numbered(const std::vector<std::string>& lines) {
  std::vector<CliCommand> out;
  for (std::size_t i = 0; i < lines.size(); ++i) out.push_back({lines[i], i + 1});
  return out;
}

// Reads back every table, mirroring session and register commands.txt sets.
std::vector<std::string> verify_bmv2(Cli& cli, const std::string& step, const CliProgram& program,
                                     const std::string& origin, bool executes) {
  std::vector<std::string> reads;
  const auto tables = program.tables();
  for (const auto& t : tables) reads.push_back("table_dump " + t);
  for (const auto& m : program.mirrors) reads.push_back(fmt::format("mirroring_get {}", m.session));
  for (const auto& r : program.registers) reads.push_back(fmt::format("register_read {} {}", r.name, r.index));
  if (reads.empty()) return {};
  const auto parts = cli.run(step, numbered(reads), "", "read-back");
  if (!executes) return {};
  std::vector<std::string> diffs;
  std::size_t i = 0;
  for (const auto& t : tables) {
    const auto dumped = parse_table_dump(parts[i++], "simple_switch_CLI table_dump " + t);
    const auto d = diff_cli_table(t, program, dumped);
    diffs.insert(diffs.end(), d.begin(), d.end());
  }
  for (const auto& m : program.mirrors) {
    const auto port = parse_mirroring_port(parts[i++]);
    if (port != m.port)
      diffs.push_back(fmt::format("mirroring session {} ({}:{}): port {} expected, {} read back", m.session, origin,
                                  m.line, m.port, port ? std::to_string(*port) : std::string("no session")));
  }
  for (const auto& r : program.registers) {
    const auto value = parse_register_read(parts[i++]);
    if (value != canonical_cli_value(r.value))
      diffs.push_back(fmt::format("register {}[{}] ({}:{}): {} expected, {} read back", r.name, r.index, origin, r.line,
                                  r.value, value ? "0x" + *value : std::string("nothing")));
  }
  return diffs;
}

void swap_program(Cli& cli, const std::string& step, const fs::path& json) {
  cli.run(step, numbered({"load_new_config_file " + json.string(), "swap_configs"}), "", "program swap");
}

}  // namespace

void check_bmv2_inputs(const DeployOptions& o) {
  const auto rendered = check_rendered_dir(o.rendered_dir, DeployTarget::bmv2);
  parse_cli_program(read_text_file(rendered.file("commands.txt")), rendered.file("commands.txt").string());
  if (!o.interfaces.empty() && !is_local_host(o.endpoint.host))
    throw InputError(fmt::format("--interface starts simple_switch on this machine, but --rte {} is not local; drop "
                                 "--interface to reprogram a switch running there",
                                 o.endpoint.str()));
  for (const auto& i : o.interfaces)
    if (i.find('@') == std::string::npos || i.front() == '@' || i.back() == '@')
      throw InputError(fmt::format("--interface = '{}': expected PORT@IFACE, e.g. 0@veth0", i));
  if (!o.dry_run) {
    std::ostringstream ignored;
    find_bmv2_tools(o, ignored);
  }
}

bool is_local_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

bool bmv2_switch_to_start(DeployContext& ctx, const std::string& channel, const std::string& option,
                          const std::string& tool) {
  const auto& o = ctx.options;
  bool listening = false;
  std::string why;
  ctx.act(fmt::format("check whether a switch answers on {} {}", channel, o.endpoint.str()), [&] {
    auto err = tcp_connect_error(o.endpoint, o.connect_timeout);
    listening = !err;
    if (err) why = *err;
  });
  // A dry run cannot ask: it shows the plan for a switch that answers unless -i asks to start one.
  if (ctx.dry_run()) listening = o.interfaces.empty();
  const bool start = !o.interfaces.empty() && !listening;
  if (!listening && !start)
    throw StepFailure("reach", fmt::format("no BMv2 switch answers on {} {} ({}); start one with -i PORT@IFACE "
                                           "(repeatable), or point {} at a running {}",
                                           channel, o.endpoint.str(), why, option, tool));
  if (listening && !o.interfaces.empty())
    ctx.log << fmt::format("# a switch already answers on {}: its program is replaced in place, -i is ignored\n",
                           o.endpoint.str());
  return start;
}

void compile_bmv2_program(DeployContext& ctx, const std::string& p4c, const fs::path& root) {
  const Bmv2Files n{root};
  ProcessRequest build;
  build.argv = {p4c, "--p4v", "16", "--p4runtime-files", n.p4info().string(), "-o", n.json().string()};
  build.argv.insert(build.argv.end(), ctx.options.p4c_flags.begin(), ctx.options.p4c_flags.end());
  build.argv.push_back((n.rendered() / "main.p4").string());
  build.cwd = n.root;
  build.timeout = ctx.options.build_timeout;
  run_step(ctx.runner, "build", std::move(build));
  if (ctx.runner.executes() && !fs::is_regular_file(n.json()))
    throw StepFailure("build", fmt::format("p4c-bm2-ss exited 0 but did not write {}", n.json().string()));
}

BackgroundProcess start_bmv2_process(DeployContext& ctx, const std::vector<std::string>& argv, const Endpoint& listens,
                                     const std::string& port_kind) {
  const std::string tool = fs::path(argv.front()).filename().string();
  auto started = ctx.runner.start_background(argv, ctx.state.dir() / (tool + ".log"));
  const auto wait_s = std::chrono::duration_cast<std::chrono::seconds>(ctx.options.ready_timeout).count();
  ctx.act(fmt::format("wait up to {} s for {} {} to accept connections", wait_s, port_kind, listens.str()), [&] {
    std::string last;
    if (wait_for_tcp(listens, ctx.options.ready_timeout, [&] { return ctx.runner.has_exited(started); }, &last)) return;
    std::string log_text;
    try {
      log_text = read_text_file(started.log);
    } catch (const std::exception&) {
    }
    const bool exited = ctx.runner.has_exited(started);
    // Left running, it would hold the interfaces and the port the next attempt needs.
    if (!exited) ctx.runner.stop_background(started);
    throw StepFailure("load", fmt::format("{} (pid {}) {} its {} port {} opened ({}); its log {}:\n{}", tool, started.pid,
                                          exited ? "exited before" : fmt::format("was still not listening {} s after", wait_s),
                                          port_kind, listens.port, last, started.log.string(),
                                          log_text.empty() ? "    (empty)" : log_text));
  });
  return started;
}

namespace {

class Bmv2Deployment : public TargetDeployment {
 public:
  Bmv2Deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log)
      : o_(o),
        runner_(runner),
        rendered_((check_bmv2_inputs(o), check_rendered_dir(o.rendered_dir, DeployTarget::bmv2))),
        commands_origin_(rendered_.file("commands.txt").string()),
        program_(parse_cli_program(read_text_file(rendered_.file("commands.txt")), commands_origin_)),
        tools_(find_bmv2_tools(o, log)),
        cli_(runner, tools_.cli, o.endpoint, o.query_timeout) {}

  std::string target_name() const override { return "bmv2"; }
  std::string endpoint_label() const override { return "Thrift " + o_.endpoint.str(); }
  const RenderedDir& rendered() const override { return rendered_; }
  std::string config_file() const override { return commands_origin_; }
  std::string who_reports() const override { return "the switch on " + o_.endpoint.str(); }

  std::vector<DeployStep> steps() override {
    return {{"reach", false, [this](DeployContext& ctx) { reach(ctx); }},
            {"build", false, [this](DeployContext& ctx) { build(ctx); }},
            {"load", true, [this](DeployContext& ctx) { load(ctx); }}};
  }

  std::string rollback_promise(const DeployContext& ctx) const override {
    if (start_) return "# on a failure from here on, the simple_switch started here is stopped again\n";
    if (ctx.previous)
      return fmt::format("# on a failure from here on, the previous program in {} is swapped back in\n",
                         Bmv2Files{ctx.state.current_dir()}.root.string());
    return "# on a failure from here on, nothing recorded can be restored\n";
  }

  std::vector<std::string> read_back(DeployContext&) override {
    return verify_bmv2(cli_, "verify", program_, commands_origin_, runner_.executes());
  }

  std::string verified_summary() const override {
    return fmt::format("{}, {}, {}", count_of(program_.entries.size(), "table entry"),
                       count_of(program_.defaults.size(), "default action"),
                       count_of(program_.mirrors.size(), "mirroring session"));
  }

  void complete_record(DeploymentRecord& record) const override { record.bmv2_pid = keep_pid_; }

  std::string ok_line(const DeployContext&, const std::string& summary) const override {
    return fmt::format("ok: '{}' runs {} on Thrift {}{}, verified ({})", o_.switch_name, rendered_.dir.string(),
                       o_.endpoint.str(), started_ ? fmt::format(" (simple_switch pid {})", started_->pid) : "",
                       summary);
  }

  std::string roll_back(DeployContext& ctx) override {
    if (start_) {
      if (!started_)  // it never came up, and start_bmv2_process stopped it
        return fmt::format("rolled back: the simple_switch this deploy started is not running; nothing listens on {}, "
                           "as before",
                           o_.endpoint.str());
      runner_.stop_background(*started_);
      return fmt::format("rolled back: the simple_switch started by this deploy (pid {}) was stopped; nothing "
                         "listens on {}, as before",
                         started_->pid, o_.endpoint.str());
    }
    const Bmv2Files prev{ctx.state.current_dir()};
    const auto& previous = ctx.previous;
    if (!previous || !fs::is_regular_file(prev.json()) || !fs::is_regular_file(prev.commands()))
      return fmt::format("ROLLBACK NOT POSSIBLE: the program that ran on {} before was not deployed by edgep4 "
                         "(no record in {}); the switch now runs the failed design",
                         o_.endpoint.str(), ctx.state.dir().string());
    try {
      swap_program(cli_, "rollback", prev.json());
      const auto old = parse_cli_program(read_text_file(prev.commands()), prev.commands().string());
      cli_.run("rollback", old.commands, prev.commands().string(), prev.commands().string());
      const auto diffs = verify_bmv2(cli_, "rollback", old, prev.commands().string(), runner_.executes());
      if (diffs.empty())
        return fmt::format("rolled back: the previous program (rendered from {}, deployed {}) runs again on {} "
                           "and verified",
                           previous->source_dir, previous->deployed_at, o_.endpoint.str());
      return fmt::format("ROLLBACK INCOMPLETE: the previous program was swapped back in, but its read-back "
                         "differs:\n  {}",
                         fmt::join(diffs, "\n  "));
    } catch (const std::exception& r) {
      return fmt::format("ROLLBACK FAILED, the switch state is unknown: {}\nto restore by hand: printf "
                         "'load_new_config_file {}\\nswap_configs\\n' | {} --thrift-port {} && {} --thrift-port {} < {}",
                         r.what(), prev.json().string(), tools_.cli, o_.endpoint.port, tools_.cli, o_.endpoint.port,
                         prev.commands().string());
    }
  }

 private:
  void reach(DeployContext& ctx) {
    start_ = bmv2_switch_to_start(ctx, "Thrift", "--rte", "simple_switch");
    keep_pid_ = ctx.previous ? ctx.previous->bmv2_pid : 0;
    stage_rendered(ctx, rendered_, next(ctx).rendered());
  }

  void build(DeployContext& ctx) { compile_bmv2_program(ctx, tools_.p4c, next(ctx).root); }

  void load(DeployContext& ctx) {
    const Bmv2Files n = next(ctx);
    if (start_) start_switch(ctx, n);
    else swap_program(cli_, "load", n.json());
    cli_.run("load", program_.commands, n.commands().string(), commands_origin_);
  }

  void start_switch(DeployContext& ctx, const Bmv2Files& n) {
    std::vector<std::string> argv = {tools_.simple_switch, "--thrift-port", std::to_string(o_.endpoint.port)};
    for (const auto& i : o_.interfaces) argv.insert(argv.end(), {"-i", i});
    argv.push_back(n.json().string());
    // A later deploy reprograms this switch in place (load_new_config_file + swap_configs),
    // which simple_switch refuses without its target option --enable-swap
    // (CONFIG_SWAP_DISABLED); target options follow "--".
    argv.insert(argv.end(), {"--", "--enable-swap"});
    started_ = start_bmv2_process(ctx, argv, o_.endpoint, "Thrift");
    keep_pid_ = started_->pid;
  }

  static Bmv2Files next(const DeployContext& ctx) { return Bmv2Files{ctx.state.pending()}; }

  const DeployOptions& o_;
  ProcessRunner& runner_;
  RenderedDir rendered_;
  std::string commands_origin_;
  CliProgram program_;
  Bmv2Tools tools_;
  Cli cli_;
  bool start_ = false;
  std::optional<BackgroundProcess> started_;
  int keep_pid_ = 0;
};

}  // namespace

std::unique_ptr<TargetDeployment> make_bmv2_deployment(const DeployOptions& o, ProcessRunner& runner, std::ostream& log) {
  return std::make_unique<Bmv2Deployment>(o, runner, log);
}

}  // namespace edgep4
