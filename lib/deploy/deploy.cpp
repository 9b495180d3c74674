#include "deploy.h"

#include <fmt/format.h>

#include <ostream>

#include "deploy_driver.h"
#include "deploy_targets.h"

namespace edgep4 {

namespace {
std::string last_lines(const std::string& text, std::size_t max_lines) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    auto nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t\r") == std::string::npos) lines.pop_back();
  std::string out;
  const std::size_t from = lines.size() > max_lines ? lines.size() - max_lines : 0;
  if (from > 0) out += fmt::format("    ({} earlier lines omitted)\n", from);
  for (std::size_t i = from; i < lines.size(); ++i) out += "    " + lines[i] + "\n";
  if (!out.empty()) out.pop_back();
  return out;
}

// "30 min", "15 s", "200 ms": as the timeout was most likely written.
std::string format_timeout(std::chrono::milliseconds timeout) {
  const auto ms = timeout.count();
  if (ms % 60000 == 0) return fmt::format("{} min", ms / 60000);
  if (ms % 1000 == 0) return fmt::format("{} s", ms / 1000);
  return fmt::format("{} ms", ms);
}

std::string failure_text(const std::string& step, const std::vector<std::string>& argv, const ProcessResult& result,
                         std::chrono::milliseconds timeout) {
  const std::string tool = argv.empty() ? "command" : std::filesystem::path(argv[0]).filename().string();
  std::string text =
      result.timed_out
          ? fmt::format("step '{}' failed: {} did not finish within {}: {} after the timeout", step, tool,
                        format_timeout(timeout), describe_end(result))
          : fmt::format("step '{}' failed: {} {}", step, tool, describe_end(result));
  text += "\n  command: " + format_command(argv).substr(2);
  if (!result.err.empty()) text += "\n  stderr:\n" + last_lines(result.err, 20);
  else if (!result.out.empty()) text += "\n  stdout (stderr was empty):\n" + last_lines(result.out, 20);
  else text += "\n  stderr: (empty)";
  return text;
}
}  // namespace

StepFailure::StepFailure(std::string step, const std::vector<std::string>& argv, const ProcessResult& result,
                         std::chrono::milliseconds timeout)
    : RuntimeError(failure_text(step, argv, result, timeout)), step_(std::move(step)) {}

StepFailure::StepFailure(std::string step, std::string message)
    : RuntimeError(fmt::format("step '{}' failed: {}", step, message)), step_(std::move(step)) {}

ProcessResult run_step(ProcessRunner& runner, const std::string& step, ProcessRequest request) {
  ProcessResult r = runner.run(request);
  if (!r.ok()) throw StepFailure(step, request.argv, r, request.timeout);
  return r;
}

std::string resolve_tool(const std::string& name, const std::vector<std::filesystem::path>& dirs, bool dry_run,
                         std::ostream& log, const std::string& how_to_fix) {
  if (auto found = find_executable(name, dirs)) return found->string();
  std::string where = "on PATH";
  for (const auto& d : dirs) where += ", in " + d.string();
  if (!dry_run) throw InputError(fmt::format("{} not found ({}): {}", name, where, how_to_fix));
  log << fmt::format("# note: {} not found ({}); a real run would stop here: {}\n", name, where, how_to_fix);
  return name;
}

std::string count_of(std::size_t n, const std::string& noun) {
  if (n == 1) return fmt::format("1 {}", noun);
  if (!noun.empty() && noun.back() == 'y') return fmt::format("{} {}ies", n, noun.substr(0, noun.size() - 1));
  return fmt::format("{} {}s", n, noun);
}

std::vector<std::filesystem::path> sdk_tool_dirs(const std::filesystem::path& sdk) {
  return {sdk / "p4" / "bin", sdk / "bin"};
}

void check_deploy_inputs(const DeployOptions& options) {
  switch (options.target) {
    case DeployTarget::agilio: check_agilio_inputs(options); break;
    case DeployTarget::bmv2: check_bmv2_inputs(options); break;
    case DeployTarget::ebpf: check_ebpf_inputs(options); break;
  }
}

DeployResult deploy_switch(const DeployOptions& options, ProcessRunner& runner, std::ostream& log) {
  if (options.target == DeployTarget::ebpf && options.unload) return unload_ebpf(options, log);
  auto target = options.target == DeployTarget::agilio ? make_agilio_deployment(options, runner, log)
                : options.target == DeployTarget::bmv2 ? make_bmv2_deployment(options, runner, log)
                                                       : make_ebpf_deployment(options, runner, log);
  SwitchState state(options.state_root, options.target, options.endpoint);
  const auto previous = state.current_record();
  DeployContext ctx{options, runner, log, state, previous};
  return run_deployment(*target, ctx);
}

}  // namespace edgep4
