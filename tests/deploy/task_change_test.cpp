// edgep4 task end to end: render a design with the real render library, deploy it to the
// fake RTE / fake BMv2, then change the tasks file and check that only the minimal rule
// changes run, that they are verified, undone on failure, and refused when the program
// itself would have to change.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <set>

#include "deploy_fakes.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;

nlohmann::json operator_tasks() { return nlohmann::json::parse(slurp(source_path("examples/tasks-operator.json"))); }

class AgilioTask : public ::testing::Test {
 protected:
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;

  void SetUp() override {
    write_text(work / "tasks.json", operator_tasks().dump(2));
    const auto r = run_edgep4({"render", "--tasks", (work / "tasks.json").string(), "--target", "agilio", "--out",
                               (work / "rendered").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto d = fakes.run({"deploy", "--target", "agilio", "--dir", (work / "rendered").string(), "--rte", rte.endpoint(),
                              "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string()});
    ASSERT_EQ(d.exit_code, 0) << d.err << d.out;
    fakes.clear_log();
  }

  CommandResult task(const nlohmann::json& tasks, bool dry = false) {
    write_text(work / "new-tasks.json", tasks.dump(2));
    std::vector<std::string> a = {"task", "--target", "agilio", "--tasks", (work / "new-tasks.json").string(), "--rte",
                                  rte.endpoint(), "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string()};
    if (dry) a.push_back("--dry-run");
    return fakes.run(a);
  }

  // rtecli calls that change the card (everything but reads), as "verb rule".
  std::vector<std::string> mutations() const {
    std::vector<std::string> out;
    for (const auto& c : fakes.calls()) {
      const auto& a = c.argv;
      for (const std::string verb : {"add", "edit", "delete", "design-load", "design-unload", "config-reload"}) {
        const auto v = std::find(a.begin(), a.end(), verb);
        if (v == a.end()) continue;
        const auto r = std::find(v, a.end(), "-r");
        out.push_back(r != a.end() && r + 1 != a.end() ? verb + " " + *(r + 1) : verb);
        break;
      }
    }
    return out;
  }

  nlohmann::json tremor_rule() const {
    const auto tables = fakes.rte(rte.port())["tables"];
    for (auto t = tables.begin(); t != tables.end(); ++t)
      for (const auto& r : t.value()["rules"])
        if (r["action"]["type"].get<std::string>().find("bind_tremor") != std::string::npos) return r;
    return nlohmann::json();
  }
};

TEST_F(AgilioTask, ThresholdChangeIsOneRuleEditVerifiedAndRecorded) {
  const auto before = tremor_rule();
  ASSERT_FALSE(before.is_null());
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  const auto r = task(t);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(mutations(), (std::vector<std::string>{"edit tremor"}));
  EXPECT_NE(r.out.find("ok: 1 change applied and verified"), std::string::npos) << r.out;
  const auto after = tremor_rule();
  EXPECT_NE(after["action"], before["action"]);
  EXPECT_NE(after["action"].dump().find("\"100\""), std::string::npos) << after.dump();  // 1.0 mm = 100 units
  // The record follows: the same file again needs nothing.
  fakes.clear_log();
  const auto again = task(t);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("the switch already runs this configuration"), std::string::npos);
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioTask, FailureHalfwayUndoesTheAppliedChanges) {
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  t["bindings"][1]["tid"] = 3;  // rebind the feedback task: a second rule edit
  fakes.set("FAKE_FAIL", "rtecli:edit#2");
  const auto before = fakes.rte(rte.port())["tables"];
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'apply' failed: rtecli exited with code 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rolled back: 1 change undone; the switch runs the recorded configuration again (verified)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(fakes.rte(rte.port())["tables"], before);
}

// The switch has been forwarding: its tremor registers hold live positions. That is not
// drift from the recorded deployment, and a threshold change still goes through.
TEST_F(AgilioTask, ARunningSwitchWhoseRegistersMovedStillTakesAChange) {
  fakes.set("FAKE_TRAFFIC", "1");
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  const auto r = task(t);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(mutations(), (std::vector<std::string>{"edit tremor"}));
  for (const auto& c : fakes.calls())
    EXPECT_EQ(std::find(c.argv.begin(), c.argv.end(), "registers"), c.argv.end()) << "task read a register";
}

TEST_F(AgilioTask, DryRunListsTheChangesAndRunsNothing) {
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  const auto r = task(t, true);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("#   edit ingress::"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" tables edit -t ingress::"), std::string::npos) << r.out;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioTask, AChangeThatNeedsAnotherProgramIsRefusedBeforeAnythingRuns) {
  auto t = operator_tasks();
  t["udp_port"] = 18010;  // the parser's UDP port is compiled into main.p4
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("needs a different main.p4 than the one running on " + rte.endpoint()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run edgep4 render and edgep4 deploy instead. Nothing was changed."), std::string::npos) << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioTask, BadTasksFileAndUnknownSwitchAreInputErrors) {
  auto t = operator_tasks();
  t["bindings"][0]["task"] = "juggling";
  auto r = task(t);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("new-tasks.json"), std::string::npos) << r.err;
  r = fakes.run({"task", "--target", "agilio", "--tasks", source_path("examples/tasks-operator.json").string(), "--rte",
                 "127.0.0.1:1", "--state-dir", fakes.deploy_state().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no deployment recorded for the agilio switch at 127.0.0.1:1"), std::string::npos) << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioTask, ASwitchThatDriftedFromTheRecordIsNotTouched) {
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  fakes.set("FAKE_CORRUPT", "1");
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the switch no longer matches the recorded deployment"), std::string::npos) << r.err;
  EXPECT_TRUE(mutations().empty());
}

// A card whose build spells metadata keys "ingress::scalars.metadata@f": task edits rules in
// that spelling (the fake rtecli rejects any other). The record maps the keys; a table the
// record lacks (here removed by hand, as after a deploy by an edgep4 that did not record it)
// is looked up in the running design's pif_design.json.
TEST(AgilioTaskKeys, RuleEditsUseTheBuildsSpellingOfMetadataKeys) {
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;
  fakes.set("FAKE_NFP_META", "ingress");
  write_text(work / "tasks.json", operator_tasks().dump(2));
  ASSERT_EQ(run_edgep4({"render", "--tasks", (work / "tasks.json").string(), "--target", "agilio", "--out",
                        (work / "rendered").string()})
                .exit_code,
            0);
  const std::vector<std::string> where = {"--rte", rte.endpoint(), "--state-dir", fakes.deploy_state().string(),
                                          "--sdk", fakes.sdk().string()};
  auto args = std::vector<std::string>{"deploy", "--target", "agilio", "--dir", (work / "rendered").string()};
  args.insert(args.end(), where.begin(), where.end());
  const auto d = fakes.run(args);
  ASSERT_EQ(d.exit_code, 0) << d.err << d.out;
  const fs::path slot = fakes.deploy_state() / "agilio" / ("127.0.0.1_" + std::to_string(rte.port())) / "current";
  auto record = nlohmann::json::parse(slurp(slot / "deployment.json"));
  EXPECT_EQ(record["rte_keys"]["ingress::task_binding"]["scalars.metadata@task_id"], "ingress::scalars.metadata@task_id");
  ASSERT_TRUE(record["rte_keys"].contains("ingress::task_binding_port")) << record.dump();
  record["rte_keys"].erase("ingress::task_binding_port");
  write_text(slot / "deployment.json", record.dump(2));

  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;  // the tremor rule of task_binding_port
  write_text(work / "new-tasks.json", t.dump(2));
  args = {"task", "--target", "agilio", "--tasks", (work / "new-tasks.json").string()};
  args.insert(args.end(), where.begin(), where.end());
  const auto r = fakes.run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto rules = fakes.rte(rte.port())["tables"]["ingress::task_binding_port"]["rules"];
  ASSERT_EQ(rules.size(), 1u) << rules.dump();
  EXPECT_TRUE(rules[0]["match"].contains("ingress::scalars.metadata@task_id")) << rules.dump();
  std::string edit;
  for (const auto& c : fakes.calls())
    if (std::find(c.argv.begin(), c.argv.end(), "edit") != c.argv.end()) edit = call_line(c, fakes.root());
  EXPECT_NE(edit.find("\"ingress::scalars.metadata@task_id\""), std::string::npos) << edit;
  record = nlohmann::json::parse(slurp(slot / "deployment.json"));
  EXPECT_EQ(record["rte_keys"]["ingress::task_binding_port"]["scalars.metadata@task_id"],
            "ingress::scalars.metadata@task_id");
  EXPECT_NE(slurp(slot / "rendered" / "user_config.json").find("\"ingress::scalars.metadata@task_id\""),
            std::string::npos);

  // Again: the slot's configuration (card spelling) is the new rendering mapped, so no change.
  const auto again = fakes.run(args);
  ASSERT_EQ(again.exit_code, 0) << again.err << again.out;
  EXPECT_NE(again.out.find("ok: the switch already runs this configuration"), std::string::npos) << again.out;
}

// Replacing the pose table (the robot switch recalibrated for another FSR pitch) is a set of
// rule edits of that table only: exactly the rules whose correction changed, and afterwards
// the card holds the new table's rules.
TEST(AgilioTaskPose, ReplacingThePoseTableEditsExactlyTheChangedRules) {
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;
  const auto robot_tasks = [&](const fs::path& table) {
    auto t = nlohmann::json::parse(slurp(source_path("examples/tasks-robot.json")));
    t["bindings"][0]["table"] = table.string();
    return t;
  };
  const auto render = [&](const nlohmann::json& tasks, const std::string& name) {
    write_text(work / (name + ".json"), tasks.dump(2));
    const auto r = run_edgep4({"render", "--tasks", (work / (name + ".json")).string(), "--target", "agilio", "--out",
                               (work / name).string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  };
  render(robot_tasks(source_path("examples/fsr-5x3.table.json")), "rendered");
  const auto d = fakes.run({"deploy", "--target", "agilio", "--dir", (work / "rendered").string(), "--rte", rte.endpoint(),
                            "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string()});
  ASSERT_EQ(d.exit_code, 0) << d.err << d.out;

  auto geometry = nlohmann::json::parse(slurp(source_path("examples/fsr-5x3.json")));
  geometry["gap_x_mm"] = 7;
  write_text(work / "fsr-7mm.json", geometry.dump());
  ASSERT_EQ(run_edgep4({"gen-table", "--geometry", (work / "fsr-7mm.json").string(), "-o",
                        (work / "pose-7mm.json").string()}).exit_code, 0);
  const auto new_tasks = robot_tasks(work / "pose-7mm.json");
  render(new_tasks, "expected");

  const std::string table = "ingress::pose_correction_table";
  const auto rules_by_name = [&](const nlohmann::json& rules) {
    std::map<std::string, nlohmann::json> out;
    for (const auto& r : rules) out[r["name"].get<std::string>()] = r["action"];
    return out;
  };
  const auto old_rules = rules_by_name(nlohmann::json::parse(slurp(work / "rendered" / "user_config.json"))["tables"][table]["rules"]);
  const auto new_rules = rules_by_name(nlohmann::json::parse(slurp(work / "expected" / "user_config.json"))["tables"][table]["rules"]);
  ASSERT_EQ(old_rules.size(), 106u);
  ASSERT_EQ(new_rules.size(), 106u);  // same (se, es) keys: only the corrections move
  std::set<std::string> changed;
  for (const auto& [name, action] : new_rules)
    if (old_rules.at(name) != action) changed.insert(name);
  // Contacts along one column have no x component: those corrections stay as they were.
  ASSERT_GT(changed.size(), 0u);
  ASSERT_LT(changed.size(), 106u);

  fakes.clear_log();
  write_text(work / "new-tasks.json", new_tasks.dump(2));
  const auto r = fakes.run({"task", "--target", "agilio", "--tasks", (work / "new-tasks.json").string(), "--rte",
                            rte.endpoint(), "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::set<std::string> edited;
  for (const auto& c : fakes.calls()) {
    const auto& a = c.argv;
    const auto verb = std::find_if(a.begin(), a.end(), [](const std::string& v) { return v == "add" || v == "edit" || v == "delete"; });
    if (verb == a.end()) continue;
    EXPECT_EQ(*verb, "edit");
    const auto t = std::find(std::find(a.begin(), a.end(), "tables"), a.end(), "-t");  // -r/-p before "tables" are the RTE address
    ASSERT_NE(t, a.end());
    EXPECT_EQ(*(t + 1), table);
    const auto rule = std::find(verb, a.end(), "-r");
    ASSERT_NE(rule, a.end());
    edited.insert(*(rule + 1));
  }
  EXPECT_EQ(edited, changed);
  EXPECT_EQ(rules_by_name(fakes.rte(rte.port())["tables"][table]["rules"]), new_rules);
}

// The clone's destination is action data of clone_table (docs/agilio-sdk.md row 1): moving
// the robot to another port is one rule edit there, with the new clone_spec, and no rebuild.
TEST(AgilioTaskPose, MovingTheRobotToAnotherPortEditsItsCloneRule) {
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;
  auto tasks = nlohmann::json::parse(slurp(source_path("examples/tasks-robot.json")));
  tasks["bindings"][0]["table"] = source_path("examples/fsr-5x3.table.json").string();
  write_text(work / "tasks.json", tasks.dump(2));
  ASSERT_EQ(run_edgep4({"render", "--tasks", (work / "tasks.json").string(), "--target", "agilio", "--out",
                        (work / "rendered").string()}).exit_code, 0);
  const std::vector<std::string> where = {"--rte", rte.endpoint(), "--state-dir", fakes.deploy_state().string(), "--sdk",
                                          fakes.sdk().string()};
  std::vector<std::string> deploy = {"deploy", "--target", "agilio", "--dir", (work / "rendered").string()};
  deploy.insert(deploy.end(), where.begin(), where.end());
  ASSERT_EQ(fakes.run(deploy).exit_code, 0);
  const auto clone_rule = [&] { return fakes.rte(rte.port())["tables"]["ingress::clone_table"]["rules"][0]["action"]; };
  EXPECT_EQ(clone_rule()["data"]["clone_spec"]["value"], std::to_string(0x80000000u | 1u));

  tasks["ports"]["robot"] = 2;  // the robot's commands and corrections now leave on port 2
  write_text(work / "moved.json", tasks.dump(2));
  fakes.clear_log();
  std::vector<std::string> task = {"task", "--target", "agilio", "--tasks", (work / "moved.json").string()};
  task.insert(task.end(), where.begin(), where.end());
  const auto r = fakes.run(task);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(clone_rule()["data"]["clone_spec"]["value"], std::to_string(0x80000000u | 2u));
  EXPECT_NE(r.out.find("ingress::clone_table"), std::string::npos) << r.out;
  for (const auto& c : fakes.calls()) EXPECT_NE(c.tool, "nfp4build") << "a rule change, not a rebuild";
}

class Bmv2Task : public ::testing::Test {
 protected:
  FakeToolchain fakes;
  ScratchDir work;
  int port = unused_loopback_port();
  std::string ep = "127.0.0.1:" + std::to_string(port);
  int pid = 0;

  void SetUp() override {
    write_text(work / "tasks.json", operator_tasks().dump(2));
    ASSERT_EQ(run_edgep4({"render", "--tasks", (work / "tasks.json").string(), "--target", "bmv2", "--out",
                          (work / "rendered").string()}).exit_code, 0);
    const auto d = fakes.run({"deploy", "--target", "bmv2", "--dir", (work / "rendered").string(), "--rte", ep, "-i",
                              "0@veth0", "--state-dir", fakes.deploy_state().string()});
    ASSERT_EQ(d.exit_code, 0) << d.err << d.out;
    const auto record = fakes.deploy_state() / "bmv2" / ("127.0.0.1_" + std::to_string(port)) / "current" / "deployment.json";
    pid = nlohmann::json::parse(slurp(record)).value("bmv2_pid", 0);
    fakes.clear_log();
  }
  void TearDown() override {
    if (pid > 0) ::kill(pid, SIGTERM);
  }

  CommandResult task(const nlohmann::json& tasks) {
    write_text(work / "new.json", tasks.dump(2));
    return fakes.run({"task", "--target", "bmv2", "--tasks", (work / "new.json").string(), "--rte", ep, "--state-dir",
                      fakes.deploy_state().string()});
  }
};

TEST_F(Bmv2Task, ThresholdChangeIsOneTableModifyByHandle) {
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto calls = fakes.calls();
  ASSERT_EQ(calls.size(), 3u);  // read (dump), apply, verify (dump)
  EXPECT_EQ(calls[1].stdin_text.rfind("table_modify ingress.task_binding_port ingress.bind_tremor ", 0), 0u)
      << calls[1].stdin_text;
  EXPECT_EQ(std::count(calls[1].stdin_text.begin(), calls[1].stdin_text.end(), '\n'), 1);
  EXPECT_NE(calls[1].stdin_text.find(" 100 "), std::string::npos) << calls[1].stdin_text;
}

// simple_switch_CLI carries on after a rejected line, so the changes before and after it
// did apply: all of those are undone, and the read-back shows the recorded tables again.
TEST_F(Bmv2Task, RejectedChangeUndoesTheOthersAndVerifiesTheRollback) {
  const auto before = fakes.bmv2(port)["tables"];
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;  // a table_modify: the fake rejects it
  t["bindings"][1]["tid"] = 3;             // a table_delete and a table_add: both apply
  fakes.set("FAKE_FAIL", "simple_switch_CLI:table_modify#1");
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("step 'apply' failed: simple_switch_CLI rejected 'table_modify "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rolled back: 2 changes undone; the switch runs the recorded configuration again (verified)"),
            std::string::npos)
      << r.err;
  // Same entries (handles may differ after a delete + add: compare by content).
  const auto entries = [](const nlohmann::json& tables) {
    std::multiset<std::string> out;
    for (auto t = tables.begin(); t != tables.end(); ++t)
      for (const auto& e : t.value()) out.insert(t.key() + " " + e.dump());
    return out;
  };
  EXPECT_EQ(entries(fakes.bmv2(port)["tables"]), entries(before));
}

TEST_F(Bmv2Task, ASessionThatDiesIsCheckedByReadBackAndNothingIsUndoneBlindly) {
  auto t = operator_tasks();
  t["bindings"][0]["threshold_mm"] = 1.0;
  fakes.set("FAKE_CLI_DIE", "table_modify");
  const auto r = task(t);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("step 'apply' failed: simple_switch_CLI exited with code 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was applied: the switch runs the recorded configuration (verified)"), std::string::npos)
      << r.err;
  const auto calls = fakes.calls();
  ASSERT_EQ(calls.size(), 3u);  // read, the apply that died, the read-back
  EXPECT_EQ(calls[2].stdin_text.rfind("table_dump ", 0), 0u) << calls[2].stdin_text;
}

}  // namespace
}  // namespace edgep4::testing
