// deploy and task over P4Runtime (--p4runtime) against a live simple_switch_grpc: on veth pairs
// in a network namespace, replayed traffic equals `simulate` before and after a threshold
// change by task, and after the robot side's program replaces the pipeline (its clones); through a proxy that makes the switch reject one rule, a failed task and a
// failed deploy leave the previous entries, checked by a P4Runtime Read of our own; the
// election id is the state slot's, and a controller holding a higher one stops us before
// anything changes.
//
//   netns ep4g-<pid>:  h0 ==veth== sw0 [simple_switch_grpc port 0]  port 1 sw1 ==veth== h1
#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "grpc_switch.h"
#include "live_traffic.h"
#include "p4_tools.h"
#include "p4runtime_changes.h"
#include "p4runtime_client.h"
#include "p4runtime_deploy.h"
#include "p4runtime_entities.h"
#include "rejecting_proxy.h"
#include "target_workspace.h"
#include "test_support.h"

namespace edgep4::testing {
namespace {
namespace fs = std::filesystem;

fs::path slot_of(const fs::path& state, const std::string& address) {
  std::string name = address;
  std::replace(name.begin(), name.end(), ':', '_');
  return state / "bmv2" / name / "current";
}

// What the switch holds against what `rendered`'s runtime.json says, by a Read of our own (a
// reader: no arbitration, so it reads whoever is primary).
std::vector<std::string> read_back(const std::string& address, const fs::path& slot, const fs::path& rendered) {
  const p4rt::P4InfoIndex index(p4rt::load_p4info_text(slot / "main.p4info.txt"), "main.p4info.txt");
  const auto wanted = p4rt::entities_of(p4rt::entities_from_runtime_json(
      nlohmann::json::parse(slurp(rendered / "runtime.json")), index, (rendered / "runtime.json").string()));
  const auto reader = p4rt::Client::reader(address, 0, std::chrono::seconds(10));
  return p4rt::differences(wanted, reader->read(p4rt::filters_for(wanted)), index);
}

fs::path render(const fs::path& tasks, const fs::path& out) {
  const auto r = run_edgep4({"render", "--target", "bmv2", "--tasks", tasks.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

TEST(P4RuntimeDeploy, DryRunNamesEveryStepAndTouchesNothing) {
  TargetWorkspace ws("examples/tasks-operator.json");
  const auto rendered = render(ws.tasks(), ws / "rendered");
  const auto r = run_edgep4({"deploy", "--target", "bmv2", "--dir", rendered.string(), "--p4runtime", "127.0.0.1:1",
                             "--election-id", "3:4", "--state-dir", (ws / "state").string(), "--dry-run"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const std::string line :
       {"(P4Runtime 127.0.0.1:1, device 0, election id 3:4)", "# would become the primary controller of device 0",
        "--p4runtime-files", "# would push the pipeline", "SetForwardingPipelineConfig VERIFY_AND_COMMIT",
        "# would write the rules of", "DATAPLANE_ATOMIC, else ROLLBACK_ON_ERROR, else CONTINUE_ON_ERROR",
        "-- dry run complete"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  EXPECT_FALSE(fs::exists(ws / "state" / "bmv2")) << "a dry run wrote state";
  const auto wrong = run_edgep4({"deploy", "--target", "agilio", "--dir", rendered.string(), "--p4runtime", "127.0.0.1:1"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("--p4runtime: only for --target bmv2"), std::string::npos) << wrong.err;
  const auto zero = run_edgep4({"deploy", "--target", "bmv2", "--dir", rendered.string(), "--p4runtime", "127.0.0.1:1",
                                "--election-id", "0:0", "--dry-run"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.err.find("--election-id = '0:0': the election id must not be 0"), std::string::npos) << zero.err;
  // Options that would be ignored are refused.
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"deploy", "--target", "bmv2", "--dir", rendered.string(), "--device-id", "3", "--dry-run"},
       "--device-id: only with --p4runtime"},
      {{"deploy", "--target", "bmv2", "--dir", rendered.string(), "--election-id", "3", "--dry-run"},
       "--election-id: only with --p4runtime"},
      {{"deploy", "--target", "bmv2", "--dir", rendered.string(), "--p4runtime", "127.0.0.1:1", "--rte", "127.0.0.1:9",
        "--dry-run"},
       "--rte with --p4runtime: only sets the Thrift port of a simple_switch_grpc started with -i"},
      {{"deploy", "--target", "ebpf", "--dir", rendered.string(), "--p4runtime", "127.0.0.1:1", "--dry-run"},
       "--p4runtime: only for --target bmv2"},
      {{"task", "--target", "bmv2", "--tasks", ws.tasks().string(), "--device-id", "1"},
       "--device-id: only with --p4runtime"},
      {{"task", "--target", "bmv2", "--tasks", ws.tasks().string(), "--p4runtime", "127.0.0.1:1", "--rte", "127.0.0.1:9"},
       "--rte: not with --p4runtime"}};
  for (const auto& [args, message] : refused) {
    const auto r2 = run_edgep4(args);
    EXPECT_EQ(r2.exit_code, 2) << args[0] << " " << message;
    EXPECT_NE(r2.err.find(message), std::string::npos) << r2.err;
  }
}

TEST(LiveP4RuntimeDeploy, DeployReplayAndTaskOnVethPairs) {
  EDGEP4_REQUIRE_P4_TOOL(ssg, "simple_switch_grpc");
  EDGEP4_REQUIRE_P4_TOOL(cli, "simple_switch_CLI");
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  if (::geteuid() != 0) GTEST_SKIP() << "network namespaces and veth pairs need root: live P4Runtime test skipped";
  VethNamespace ns(fmt::format("ep4g-{}", ::getpid()), {{"sw0", "h0"}, {"sw1", "h1"}});
  if (!ns.ok()) {
    if (p4_tools_expected()) FAIL() << "cannot create a network namespace with veth pairs: " << ns.problem();
    GTEST_SKIP() << "cannot create a network namespace with veth pairs: " << ns.problem();
  }
  TargetWorkspace ws("examples/tasks-operator.json");
  const fs::path state = ws / "state";
  const auto rendered = render(ws.tasks(), ws / "rendered");
  const auto d = run_shell(ns.in(edgep4_cmd({"deploy", "--target", "bmv2", "--dir", rendered.string(), "--p4runtime",
                                             "127.0.0.1:9559", "-i", "0@sw0", "-i", "1@sw1", "--state-dir",
                                             state.string()})));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("verified (4 table entries, 2 default actions, 0 clone sessions; writes "), std::string::npos)
      << d.out;
  EXPECT_EQ(d.out.find("simple_switch_CLI"), std::string::npos) << "the P4Runtime path used the CLI:\n" << d.out;
  // Room in BMv2's egress queues for a 1 kHz trace on a loaded machine (see live_bmv2_test.cpp).
  const auto depth = run_shell(ns.in(fmt::format(
      "sh -c {}", shell_quote("echo 'set_queue_depth 10000' | " + shell_quote(cli.string()) + " --thrift-port 9090"))));
  ASSERT_EQ(depth.exit_code, 0) << depth.err;
  const auto pid_of_switch = [&] { return run_shell(ns.in("pgrep -x simple_switch_g")).out; };
  const std::string pid = pid_of_switch();
  ASSERT_FALSE(pid.empty());

  const fs::path spiral = ws / "spiral.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "spiral", "--seconds", "3", "--seed", "7", "-o", spiral.string()}).exit_code, 0);
  ASSERT_NO_FATAL_FAILURE(expect_traffic_equals_model(ns, ws, ws.tasks(), spiral, "deployed"));

  const fs::path tasks2 = with_threshold(ws, 1.5, "tasks-1.5mm.json");
  const auto t = run_shell(ns.in(edgep4_cmd({"task", "--target", "bmv2", "--tasks", tasks2.string(), "--p4runtime",
                                             "127.0.0.1:9559", "--state-dir", state.string()})));
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  EXPECT_NE(t.out.find("ok: 1 change applied and verified on P4Runtime 127.0.0.1:9559"), std::string::npos) << t.out;
  EXPECT_EQ(pid_of_switch(), pid) << "task restarted the switch";
  const fs::path line = ws / "line.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seconds", "3", "--seed", "8", "-o", line.string()}).exit_code, 0);
  ASSERT_NO_FATAL_FAILURE(shift_x_by_100mm(line, ws / "line-far.pcap"));
  ASSERT_NO_FATAL_FAILURE(expect_traffic_equals_model(ns, ws, tasks2, ws / "line-far.pcap", "after-task"));

  // The robot side on the same running switch: its pipeline replaced over P4Runtime, the
  // clone session written as a PacketReplicationEngineEntry; a tilted grip sent in on port 1
  // comes back on port 1 as exactly the corrections `simulate` sends.
  TargetWorkspace robot("examples/tasks-robot.json");
  const auto rendered_robot = render(robot.tasks(), robot / "rendered");
  const auto r = run_shell(ns.in(edgep4_cmd({"deploy", "--target", "bmv2", "--dir", rendered_robot.string(),
                                             "--p4runtime", "127.0.0.1:9559", "--state-dir", state.string()})));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("1 clone session"), std::string::npos) << r.out;
  EXPECT_EQ(pid_of_switch(), pid) << "deploy restarted a running switch";
  const fs::path grip = robot / "grip.pcap";
  ASSERT_EQ(run_edgep4({"synth", "grip", "--case", "tilted", "--angle", "30", "--seconds", "2", "--rate", "250", "--tid",
                        "2", "--seed", "5", "-o", grip.string()})
                .exit_code,
            0);
  ASSERT_NO_FATAL_FAILURE(expect_traffic_equals_model(ns, robot, robot.tasks(), grip, "corrections", "h1", "h1", 1));
}

TEST(LiveP4RuntimeDeploy, RejectedRulesLeaveThePreviousEntriesAndTheElectionIdIsKept) {
  EDGEP4_REQUIRE_P4_TOOL(ssg, "simple_switch_grpc");
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  TargetWorkspace ws("examples/tasks-operator.json");
  ScratchDir work;
  GrpcSwitch sw(work);
  ASSERT_TRUE(sw.ready()) << "simple_switch_grpc did not open its gRPC port: " << sw.problem();
  RejectingProxy proxy(sw.address());
  const std::string at = proxy.address();
  const fs::path state = ws / "state";
  const auto edgep4 = [&](std::vector<std::string> args) {
    args.insert(args.end(), {"--p4runtime", at, "--state-dir", state.string()});
    return run_edgep4(args);
  };

  const auto rendered = render(ws.tasks(), ws / "rendered");
  const auto d = edgep4({"deploy", "--target", "bmv2", "--dir", rendered.string(), "--election-id", "7"});
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  const auto record = nlohmann::json::parse(slurp(slot_of(state, at) / "deployment.json"));
  EXPECT_EQ(record["p4runtime"]["election_id"], "0:7") << record.dump(2);
  EXPECT_EQ(record["p4runtime"]["device_id"], 0);

  // task, with no --election-id: the slot's 0:7 speaks.
  const fs::path tasks2 = with_threshold(ws, 1.5, "tasks-1.5mm.json");
  const auto t = edgep4({"task", "--target", "bmv2", "--tasks", tasks2.string()});
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  const auto rendered2 = render(tasks2, ws / "rendered-1.5mm");
  EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered2), std::vector<std::string>{});

  // Both bindings move to new TIDs and the threshold changes: two deletes, then two inserts of
  // which the switch rejects the second. The deletes and the first insert went in, and must
  // be undone.
  const fs::path tasks3 =
      with_threshold(ws, 2.5, "tasks-moved.json", {{"\"tid\": 1", "\"tid\": 6"}, {"\"tid\": 2", "\"tid\": 5"}});
  proxy.reject_in_next_batch_of(2);
  const auto rejected = edgep4({"task", "--target", "bmv2", "--tasks", tasks3.string()});
  EXPECT_NE(rejected.exit_code, 0) << rejected.out << rejected.err;
  EXPECT_EQ(proxy.rejected(), 1) << "the failure was never injected: " << rejected.out << rejected.err;
  EXPECT_NE(rejected.err.find("update 1:"), std::string::npos) << rejected.err;
  EXPECT_NE(rejected.err.find("rolled back: the switch holds the recorded configuration again (read back)"),
            std::string::npos)
      << rejected.out << rejected.err;
  EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered2), std::vector<std::string>{}) << rejected.err;

  // A deploy whose rules are rejected after its pipeline went in: the previous pipeline and
  // rules are pushed back.
  const auto rendered3 = render(tasks3, ws / "rendered-moved");
  proxy.reject_in_next_batch_of(2);
  const auto failed = edgep4({"deploy", "--target", "bmv2", "--dir", rendered3.string()});
  EXPECT_NE(failed.exit_code, 0) << failed.out << failed.err;
  EXPECT_EQ(proxy.rejected(), 2);
  EXPECT_NE(failed.err.find("rolled back: the previous program"), std::string::npos) << failed.out << failed.err;
  EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered2), std::vector<std::string>{}) << failed.err;

  // Unhindered, the same task goes in.
  const auto ok = edgep4({"task", "--target", "bmv2", "--tasks", tasks3.string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.out << ok.err;
  EXPECT_NE(ok.out.find("4 changes"), std::string::npos) << ok.out;
  EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered3), std::vector<std::string>{});

  // Another controller holds a higher election id: task is refused before it changes anything.
  {
    p4rt::Client other(sw.address(), 0, {0, 9}, std::chrono::seconds(10));
    const auto refused = edgep4({"task", "--target", "bmv2", "--tasks", tasks2.string()});
    EXPECT_NE(refused.exit_code, 0);
    EXPECT_NE(refused.err.find("the primary holds 0:9"), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("Nothing was changed."), std::string::npos) << refused.err;
    const auto refused_deploy = edgep4({"deploy", "--target", "bmv2", "--dir", rendered.string()});
    EXPECT_NE(refused_deploy.exit_code, 0);
    EXPECT_NE(refused_deploy.err.find("the primary holds 0:9"), std::string::npos) << refused_deploy.err;
    EXPECT_NE(refused_deploy.err.find("The switch was not changed."), std::string::npos) << refused_deploy.err;
    EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered3), std::vector<std::string>{});
  }
  EXPECT_EQ(read_back(sw.address(), slot_of(state, at), rendered3), std::vector<std::string>{});
}

// The robot side moved to another port: the clone session is modified with the routes and the
// binding. A clone session the recording does not know (written by another controller) is
// drift: task refuses before it changes anything.
TEST(LiveP4RuntimeDeploy, CloneSessionsAreChangedAndAForeignOneIsDrift) {
  EDGEP4_REQUIRE_P4_TOOL(ssg, "simple_switch_grpc");
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  TargetWorkspace ws("examples/tasks-robot.json");
  ScratchDir work;
  GrpcSwitch sw(work);
  ASSERT_TRUE(sw.ready()) << "simple_switch_grpc did not open its gRPC port: " << sw.problem();
  const fs::path state = ws / "state";
  const auto edgep4 = [&](std::vector<std::string> args) {
    args.insert(args.end(), {"--p4runtime", sw.address(), "--state-dir", state.string()});
    return run_edgep4(args);
  };
  const auto d = edgep4({"deploy", "--target", "bmv2", "--dir", render(ws.tasks(), ws / "rendered").string()});
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("1 clone session"), std::string::npos) << d.out;

  std::string text = slurp(ws.tasks());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"\"robot\": 1}", "\"robot\": 2}"}, {"\"default_ingress_port\": 1", "\"default_ingress_port\": 2"},
           {"\"ingress_port\": 1,", "\"ingress_port\": 2,"}}) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const fs::path moved = ws / "tasks-robot-port2.json";
  write_text(moved, text);
  const auto t = edgep4({"task", "--target", "bmv2", "--tasks", moved.string()});
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  EXPECT_NE(t.out.find("#   modify clone_session 100 -> 2.1 (was 1.1)"), std::string::npos) << t.out;
  const auto rendered_moved = render(moved, ws / "rendered-port2");
  const fs::path slot = slot_of(state, sw.address());
  EXPECT_EQ(read_back(sw.address(), slot, rendered_moved), std::vector<std::string>{});

  {
    p4rt::Client other(sw.address(), 0, {0, 50}, std::chrono::seconds(10));
    p4::v1::Update u;
    u.set_type(p4::v1::Update::INSERT);
    auto* session = u.mutable_entity()->mutable_packet_replication_engine_entry()->mutable_clone_session_entry();
    session->set_session_id(555);
    auto* replica = session->add_replicas();
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
    replica->set_egress_port(3);
#pragma GCC diagnostic pop
    other.write({u}, p4::v1::WriteRequest::CONTINUE_ON_ERROR);
  }
  const auto drift = edgep4({"task", "--target", "bmv2", "--tasks", ws.tasks().string()});
  EXPECT_NE(drift.exit_code, 0);
  EXPECT_NE(drift.err.find("the switch no longer matches the recorded deployment"), std::string::npos) << drift.err;
  EXPECT_NE(drift.err.find("unexpected: clone_session 555 -> 3.0"), std::string::npos) << drift.err;
  EXPECT_NE(drift.err.find("Nothing was changed."), std::string::npos) << drift.err;
  EXPECT_EQ(read_back(sw.address(), slot, rendered_moved),
            std::vector<std::string>{"unexpected: clone_session 555 -> 3.0"});
}

}  // namespace
}  // namespace edgep4::testing
