// deploy and task against a live simple_switch on veth pairs, in a network namespace this
// test creates and removes: the switch verifies by read-back, replayed traffic comes out
// with exactly the frames `simulate` forwards, `task` changes the traffic without a
// restart, and a change the switch rejects leaves the previous tables (read back).
//
//   netns ep4t-<pid>:  h0 ==veth== sw0 [simple_switch port 0]  port 1 sw1 ==veth== h1
#include <gtest/gtest.h>
#include <signal.h>
#include <cstdlib>
#include <unistd.h>

#include <fmt/format.h>

#include "bmv2_cli.h"
#include "bmv2_files.h"
#include "live_traffic.h"
#include "p4_tools.h"
#include "pcap_io.h"
#include "target_workspace.h"
#include "test_support.h"
#include "wire_format.h"

namespace edgep4::testing {
namespace {
namespace fs = std::filesystem;

CommandResult sh(const std::string& command) { return run_shell(command); }

// The table entries the switch reports now equal those of `commands` (render's commands.txt).
std::vector<std::string> read_back(const VethNamespace& ns, const fs::path& cli, const fs::path& commands) {
  const auto program = parse_cli_program(slurp(commands), commands.string());
  std::vector<std::string> diffs;
  for (const auto& table : program.tables()) {
    const auto r = sh(ns.in(fmt::format("sh -c {}", shell_quote("echo 'table_dump " + table + "' | " +
                                                              shell_quote(cli.string()) + " --thrift-port 9090"))));
    if (r.exit_code != 0) return {"table_dump " + table + " failed: " + r.err};
    const auto d = diff_cli_table(table, program, parse_table_dump(r.out, "table_dump " + table));
    diffs.insert(diffs.end(), d.begin(), d.end());
  }
  return diffs;
}

TEST(LiveBmv2, DeployReplayTaskAndRejectedChangeOnVethPairs) {
  EDGEP4_REQUIRE_P4_TOOL(simple_switch, "simple_switch");
  EDGEP4_REQUIRE_P4_TOOL(cli, "simple_switch_CLI");
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  if (::geteuid() != 0) GTEST_SKIP() << "network namespaces and veth pairs need root: live BMv2 test skipped";
  VethNamespace ns(fmt::format("ep4t-{}", ::getpid()), {{"sw0", "h0"}, {"sw1", "h1"}});
  if (!ns.ok()) {
    if (p4_tools_expected()) FAIL() << "cannot create a network namespace with veth pairs: " << ns.problem();
    GTEST_SKIP() << "cannot create a network namespace with veth pairs: " << ns.problem();
  }
  TargetWorkspace ws("examples/tasks-operator.json");
  const fs::path state = ws / "state";

  // Deploy (simple_switch started by deploy on the veth ends), verified by read-back.
  const auto rendered = ws / "rendered";
  ASSERT_EQ(run_edgep4({"render", "--target", "bmv2", "--tasks", ws.tasks().string(), "--out", rendered.string()}).exit_code, 0);
  const auto d = sh(ns.in(edgep4_cmd({"deploy", "--target", "bmv2", "--dir", rendered.string(), "--rte", "127.0.0.1:9090",
                                      "-i", "0@sw0", "-i", "1@sw1", "--state-dir", state.string()})));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE((d.out + d.err).find("verified"), std::string::npos) << d.out << d.err;
  // BMv2's egress queues hold 64 frames and drop the rest; on a loaded CI machine the
  // switch falls behind a 1 kHz stream for a moment, so the queues get room for the trace.
  const auto depth = sh(ns.in(fmt::format("sh -c {}", shell_quote("echo 'set_queue_depth 10000' | " +
                                                                 shell_quote(cli.string()) + " --thrift-port 9090"))));
  ASSERT_EQ(depth.exit_code, 0) << depth.err;
  const auto pid_of_switch = [&] { return sh(ns.in("pgrep -x simple_switch")).out; };
  const std::string pid = pid_of_switch();
  ASSERT_FALSE(pid.empty());

  // Traffic at the capture's own pace: 3 s of spiral, 3000 frames.
  const fs::path spiral = ws / "spiral.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "spiral", "--seconds", "3", "--seed", "7", "-o", spiral.string()}).exit_code, 0);
  expect_traffic_equals_model(ns, ws, ws.tasks(), spiral, "deployed");

  // task: a higher threshold, applied live. The second trace starts 100 mm away from where
  // the first ended, so the switch's registers and a fresh model agree from its first frame.
  const fs::path tasks2 = with_threshold(ws, 1.5, "tasks-1.5mm.json");
  const auto t = sh(ns.in(edgep4_cmd({"task", "--target", "bmv2", "--tasks", tasks2.string(), "--rte", "127.0.0.1:9090",
                                      "--state-dir", state.string()})));
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  EXPECT_EQ(pid_of_switch(), pid) << "task restarted the switch";
  const fs::path line = ws / "line.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seconds", "3", "--seed", "8", "-o", line.string()}).exit_code, 0);
  shift_x_by_100mm(line, ws / "line-far.pcap");
  expect_traffic_equals_model(ns, ws, tasks2, ws / "line-far.pcap", "after-task");
  const auto rendered2 = ws / "rendered-1.5mm";
  ASSERT_EQ(run_edgep4({"render", "--target", "bmv2", "--tasks", tasks2.string(), "--out", rendered2.string()}).exit_code, 0);
  EXPECT_EQ(read_back(ns, cli, rendered2 / "commands.txt"), std::vector<std::string>{});

  // A change the switch rejects: a simple_switch_CLI in front of the real one turns the first
  // session that modifies an entry into an unknown command; task must undo what it applied
  // and leave the 1.5 mm tables, which the real CLI reads back.
  const fs::path shim = ws / "shim";
  fs::create_directories(shim);
  write_text(shim / "simple_switch_CLI",
             "#!/bin/sh\n"
             "in=$(cat)\n"
             "if [ ! -e " + shell_quote((ws / "injected").string()) + " ] && printf '%s' \"$in\" | grep -q table_modify; then\n"
             "  touch " + shell_quote((ws / "injected").string()) + "\n"
             "  in=$(printf '%s\\n' \"$in\" | sed 's/^table_modify /table_modify_rejected /')\n"
             "fi\n"
             "printf '%s\\n' \"$in\" | exec " + shell_quote(cli.string()) + " \"$@\"\n");
  fs::permissions(shim / "simple_switch_CLI", fs::perms::owner_all);
  const fs::path tasks3 = with_threshold(ws, 2.5, "tasks-2.5mm.json");
  const auto rejected = sh(ns.in(edgep4_cmd({"task", "--target", "bmv2", "--tasks", tasks3.string(), "--rte",
                                              "127.0.0.1:9090", "--state-dir", state.string()}),
                                  shim.string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin")));
  EXPECT_NE(rejected.exit_code, 0) << rejected.out << rejected.err;
  EXPECT_TRUE(fs::exists(ws / "injected")) << "the failure was never injected: " << rejected.out << rejected.err;
  EXPECT_EQ(read_back(ns, cli, rendered2 / "commands.txt"), std::vector<std::string>{})
      << rejected.out << rejected.err;
  EXPECT_EQ(pid_of_switch(), pid);
}

}  // namespace
}  // namespace edgep4::testing
