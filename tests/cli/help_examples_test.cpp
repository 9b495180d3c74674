// Every subcommand's --help ends with one example; this runs each of them, in the order a
// user would (later examples read what earlier ones wrote), from a copy of the examples
// folder, and checks that it succeeds. The examples' card address (10.0.0.12:20206) is
// replaced by a stand-in RTE on loopback served by the fake Agilio toolchain, and `task`
// runs after a real (fake-toolchain) deploy, because it changes a deployed switch.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "deploy_fakes.h"
#include "test_support.h"

namespace edgep4::testing {
namespace {

std::string example_of(const std::vector<std::string>& command) {
  std::vector<std::string> args = command;
  args.push_back("--help");
  const auto r = run_edgep4(args);
  const std::string marker = "\nExample:\n  ";
  const auto at = r.out.find(marker);
  if (r.exit_code != 0 || at == std::string::npos) return "";
  const auto start = at + marker.size();
  return r.out.substr(start, r.out.find('\n', start) - start);
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

TEST(HelpExamples, EveryExampleRunsFromACheckout) {
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;
  ASSERT_EQ(run_shell("cp -r " + shell_quote(source_path("examples").string()) + " " +
                      shell_quote((work / "examples").string()))
                .exit_code,
            0);
  const std::string env = "cd " + shell_quote(work.path().string()) + " && env PATH=" +
                          shell_quote(fakes.bin().string() + ":" + std::getenv("PATH")) +
                          " FAKE_LOG=" + shell_quote(fakes.log().string()) +
                          " FAKE_STATE=" + shell_quote(fakes.state().string()) +
                          " XDG_STATE_HOME=" + shell_quote((work / "state").string()) + " ";
  auto run_example = [&](const std::string& example) {
    std::string line = replaced(example, "10.0.0.12:20206", rte.endpoint());
    line = shell_quote(EDGEP4_BINARY) + line.substr(std::string("edgep4").size());
    return run_shell(env + line);
  };

  const std::vector<std::vector<std::string>> in_order = {
      {"gen-table"}, {"calibrate"}, {"calibrate", "fsr"}, {"calibrate", "scale"}, {"synth"}, {"synth", "operator"},
      {"calibrate", "tremor"}, {"evaluate"}, {"evaluate", "pose"}, {"synth", "grip"}, {"simulate"}, {"analyze"}, {"render"}, {"deploy"}, {"task"},
      {"replay"}};
  for (const auto& command : in_order) {
    const std::string example = example_of(command);
    ASSERT_EQ(example.rfind("edgep4 " + command[0], 0), 0u) << "no example for " << command[0] << ": " << example;
    if (command[0] == "task") {
      // The deploy the task example changes: the deploy example, for real.
      const auto d = run_example(replaced(example_of({"deploy"}), " --dry-run", "") + " --sdk " +
                                 shell_quote(fakes.sdk().string()));
      ASSERT_EQ(d.exit_code, 0) << d.err << d.out;
    }
    if (command[0] == "replay") {
      if (::geteuid() != 0) continue;  // sending on an interface needs root; the rest of the suite says so
      VethNamespace ns("edgep4-help-example", {{"h0", "h1"}});
      ASSERT_TRUE(ns.ok()) << ns.problem();
      const auto r = run_shell(env + ns.in(shell_quote(EDGEP4_BINARY) + example.substr(6)));
      EXPECT_EQ(r.exit_code, 0) << example << "\n" << r.err << r.out;
      continue;
    }
    const auto r = run_example(example);
    EXPECT_EQ(r.exit_code, 0) << example << "\n" << r.err << r.out;
  }
}

}  // namespace
}  // namespace edgep4::testing
