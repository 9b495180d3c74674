// edgep4 deploy --target agilio, end to end through the binary against fake nfp4build and
// rtecli (tests/deploy/fake_tools.py) and a loopback listener standing in for the RTE port.
#include <gtest/gtest.h>

#include "deploy_fakes.h"
#include "rte_design.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;

class AgilioDeploy : public ::testing::Test {
 protected:
  FakeToolchain fakes;
  LoopbackListener rte;
  ScratchDir work;

  fs::path slot() const { return fakes.deploy_state() / "agilio" / ("127.0.0.1_" + std::to_string(rte.port())); }

  std::vector<std::string> deploy_args(const fs::path& dir) const {
    return {"deploy", "--target", "agilio", "--dir", dir.string(), "--rte", rte.endpoint(),
            "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string()};
  }

  // The commands one clean deploy of sample_user_config() runs, in order.
  std::vector<std::string> expected_deploy_calls(bool unload_first) const {
    const std::string rtecli = "rtecli -r 127.0.0.1 -p " + std::to_string(rte.port());
    const std::string pending = "<root>/edgep4-state/agilio/127.0.0.1_" + std::to_string(rte.port()) + "/pending";
    std::vector<std::string> calls = {
        rtecli + " -j status",
        "nfp4build -o " + pending + "/edgep4.nffw -p " + pending + "/pif -4 " + pending + "/rendered/main.p4 -c " +
            pending + "/rendered/plugin.c -l lithium --nfp4c_p4_version 16 --nfp4c_I <root>/sdk/p4/include/16/p4include"};
    if (unload_first) calls.push_back(rtecli + " design-unload");
    const std::vector<std::string> rest = {
        rtecli + " design-load -f " + pending + "/edgep4.nffw -p " + pending + "/pif/pif_design.json -c " + pending +
            "/rendered/user_config.json",
        rtecli + " -j status",
        rtecli + " -j tables list",
        rtecli + " -j tables -t ingress::pose_correction_table list-rules",
        rtecli + " -j tables -t ingress::tid_table list-rules",
        rtecli + " -j registers get -r old_x -i 0 -c 2"};
    calls.insert(calls.end(), rest.begin(), rest.end());
    return calls;
  }

  std::string loaded_threshold() const {
    const auto st = fakes.rte(rte.port());
    return st["tables"]["ingress::tid_table"]["rules"][0]["action"]["data"]["threshold"]["value"];
  }
};

TEST_F(AgilioDeploy, SuccessRunsBuildLoadVerifyInOrderAndRecordsTheDeployment) {
  write_agilio_rendered(work / "r");
  const auto r = fakes.run(deploy_args(work / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(call_lines(fakes), expected_deploy_calls(false));
  EXPECT_NE(r.out.find("ok: '127.0.0.1:" + std::to_string(rte.port()) + "' runs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verified (2 tables, 3 rules, 1 register setting)"), std::string::npos) << r.out;
  // The transcript shows every command it ran.
  EXPECT_NE(r.out.find("-- build\n$ cd "), std::string::npos) << r.out;

  const auto card = fakes.rte(rte.port());
  EXPECT_TRUE(card["loaded"].get<bool>());
  EXPECT_EQ(loaded_threshold(), "50");
  const auto record = nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"));
  EXPECT_EQ(record["target"], "agilio");
  EXPECT_EQ(record["endpoint"], rte.endpoint());
  EXPECT_EQ(record["manifest"]["target"], "agilio");
  EXPECT_TRUE(fs::exists(slot() / "current" / "edgep4.nffw"));
  EXPECT_TRUE(fs::exists(slot() / "current" / "rendered" / "user_config.json"));
  EXPECT_FALSE(fs::exists(slot() / "pending"));
}

TEST_F(AgilioDeploy, RedeployUnloadsTheRunningDesignFirst) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70), "another program");
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.clear_log();
  const auto r = fakes.run(deploy_args(work / "b"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(call_lines(fakes), expected_deploy_calls(true));
  EXPECT_EQ(loaded_threshold(), "70");
  const auto record = nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"));
  EXPECT_EQ(record["source_dir"], (work / "b").string());
}

TEST_F(AgilioDeploy, BuildFailureReportsTheCompilerErrorAndLeavesTheCardAlone) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70), "another program");
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.clear_log();
  fakes.set("FAKE_FAIL", "nfp4build");
  const auto r = fakes.run(deploy_args(work / "b"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'build' failed: nfp4build exited with code 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("command: " + fakes.bin().string() + "/nfp4build -o "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nfp4c: main.p4(12): error: syntax error"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("The switch was not changed."), std::string::npos) << r.err;
  for (const auto& line : call_lines(fakes)) EXPECT_EQ(line.find("design-"), std::string::npos) << line;
  EXPECT_EQ(loaded_threshold(), "50");
  EXPECT_FALSE(fs::exists(slot() / "pending"));
  EXPECT_EQ(nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"))["source_dir"], (work / "a").string());
}

TEST_F(AgilioDeploy, LoadFailureRestoresThePreviousDesign) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70), "another program");
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.clear_log();
  fakes.set("FAKE_FAIL", "rtecli:design-load#1");  // the new design fails, the restore succeeds
  const auto r = fakes.run(deploy_args(work / "b"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'load' failed: rtecli exited with code 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Error: RTE call failed: design-load"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rolled back: the previous design (rendered from " + (work / "a").string()), std::string::npos)
      << r.err;

  const auto calls = call_lines(fakes);
  const std::string current = "<root>/edgep4-state/agilio/127.0.0.1_" + std::to_string(rte.port()) + "/current";
  const std::string restore = "rtecli -r 127.0.0.1 -p " + std::to_string(rte.port()) + " design-load -f " + current +
                              "/edgep4.nffw -p " + current + "/pif/pif_design.json -c " + current +
                              "/rendered/user_config.json";
  EXPECT_NE(std::find(calls.begin(), calls.end(), restore), calls.end());
  EXPECT_TRUE(fakes.rte(rte.port())["loaded"].get<bool>());
  EXPECT_EQ(loaded_threshold(), "50");
  EXPECT_EQ(nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"))["source_dir"], (work / "a").string());
}

TEST_F(AgilioDeploy, ReadBackMismatchFailsWithADiffAndRollsBack) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70), "another program");
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.set("FAKE_CORRUPT", "once");
  const auto r = fakes.run(deploy_args(work / "b"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'verify' failed: 1 difference between"), std::string::npos) << r.err;
  // dx = -100 in the config; the fake read back -99.
  EXPECT_NE(r.err.find("table ingress::pose_correction_table rule 'se9_es13': action parameter 'dx' expected -100, "
                       "read back -99"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("rolled back: the previous design"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("and verified"), std::string::npos) << r.err;
  EXPECT_EQ(loaded_threshold(), "50");
}

// Same main.p4 and plugin.c, same build options, only user_config.json differs: no build, no
// design-load (tens of seconds, the datapath restarts), just config-reload and the read-back.
TEST_F(AgilioDeploy, ConfigurationChangeReloadsTheConfigurationAndKeepsTheFirmware) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70));
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  const auto firmware = fakes.rte(rte.port())["design"];
  fakes.clear_log();
  const auto r = fakes.run(deploy_args(work / "b"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto expected = expected_deploy_calls(false);
  const std::string rtecli = "rtecli -r 127.0.0.1 -p " + std::to_string(rte.port());
  const std::string pending = "<root>/edgep4-state/agilio/127.0.0.1_" + std::to_string(rte.port()) + "/pending";
  expected.erase(expected.begin() + 1, expected.begin() + 3);  // nfp4build, design-load
  expected.insert(expected.begin() + 1, rtecli + " config-reload -c " + pending + "/rendered/user_config.json");
  EXPECT_EQ(call_lines(fakes), expected);
  EXPECT_NE(r.out.find("configuration reloaded, firmware kept"), std::string::npos) << r.out;
  EXPECT_EQ(loaded_threshold(), "70");
  EXPECT_EQ(fakes.rte(rte.port())["design"], firmware);
  // The new slot carries the firmware, so a later rollback to it can load it.
  EXPECT_TRUE(fs::is_regular_file(slot() / "current" / "edgep4.nffw"));
  EXPECT_TRUE(fs::is_regular_file(slot() / "current" / "pif" / "pif_design.json"));
  EXPECT_EQ(nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"))["source_dir"], (work / "b").string());
}

TEST_F(AgilioDeploy, FullReloadOrOtherBuildOptionsBuildAndLoadAgain) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70));
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.clear_log();
  auto args = deploy_args(work / "b");
  args.push_back("--full-reload");
  ASSERT_EQ(fakes.run(args).exit_code, 0);
  EXPECT_EQ(call_lines(fakes), expected_deploy_calls(true));

  fakes.clear_log();
  args = deploy_args(work / "a");
  args.push_back("--build-flag=-DPIF_PLUGIN_INIT");
  ASSERT_EQ(fakes.run(args).exit_code, 0);
  const auto calls = call_lines(fakes);
  ASSERT_GT(calls.size(), 2u);
  EXPECT_EQ(calls[1].rfind("nfp4build ", 0), 0u) << calls[1];
  EXPECT_EQ(loaded_threshold(), "50");
}

TEST_F(AgilioDeploy, ConfigurationReloadThatDoesNotVerifyReloadsThePreviousConfiguration) {
  write_agilio_rendered(work / "a");
  write_agilio_rendered(work / "b", sample_user_config(70));
  ASSERT_EQ(fakes.run(deploy_args(work / "a")).exit_code, 0);
  fakes.clear_log();
  fakes.set("FAKE_CORRUPT", "once");
  const auto r = fakes.run(deploy_args(work / "b"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'verify' failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rolled back: the previous configuration (rendered from " + (work / "a").string()),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("verified; the firmware was not changed"), std::string::npos) << r.err;
  for (const auto& line : call_lines(fakes)) EXPECT_EQ(line.find("design-"), std::string::npos) << line;
  EXPECT_EQ(loaded_threshold(), "50");
  EXPECT_EQ(nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"))["source_dir"], (work / "a").string());
}

// Packets arrive from the moment the design is loaded, and the tremor filter's registers
// change with them: a register that reads other than its initial value is reported, and
// the deploy still verifies (the tables are what decide it).
TEST_F(AgilioDeploy, RegistersTheDataPlaneRewroteAreANoteNotAFailure) {
  write_agilio_rendered(work / "a");
  fakes.set("FAKE_TRAFFIC", "1");
  const auto r = fakes.run(deploy_args(work / "a"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("# note: register old_x[0] reads 5, not its initial 0: the data plane has written it"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("verified (2 tables, 3 rules, 1 register setting)"), std::string::npos) << r.out;
}

TEST_F(AgilioDeploy, FailureWithNoEarlierDeploymentUnloadsTheFailedDesign) {
  write_agilio_rendered(work / "b");
  fakes.set("FAKE_CORRUPT", "1");
  const auto r = fakes.run(deploy_args(work / "b"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("step 'verify' failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rolled back: the failed design was unloaded; the card has no design loaded, as before"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fakes.rte(rte.port())["loaded"].get<bool>());
  EXPECT_FALSE(fs::exists(slot() / "current"));
}

TEST_F(AgilioDeploy, DryRunPrintsEveryCommandInOrderAndExecutesNothing) {
  write_agilio_rendered(work / "r");
  auto args = deploy_args(work / "r");
  args.push_back("--dry-run");
  const auto r = fakes.run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fakes.calls().empty());
  EXPECT_FALSE(fs::exists(fakes.deploy_state()));
  // The printed commands are the ones a real run executes (tool paths resolved on PATH).
  std::vector<std::string> printed;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("$ ", 0) != 0) continue;
    if (line.rfind("$ cd ", 0) == 0) line = "$" + line.substr(line.find(" && ") + 3);
    std::string s = line.substr(2);
    const std::string bin = fakes.bin().string() + "/";
    for (std::size_t p; (p = s.find(bin)) != std::string::npos;) s.erase(p, bin.size());
    for (std::size_t p; (p = s.find(fakes.root().string())) != std::string::npos;)
      s.replace(p, fakes.root().string().size(), "<root>");
    printed.push_back(s);
  }
  // A dry run cannot know whether the card has a design, so it shows the unload too.
  EXPECT_EQ(printed, expected_deploy_calls(true));
  EXPECT_NE(r.out.find("# if status reported a design loaded, it is unloaded first:"), std::string::npos);
  EXPECT_NE(r.out.find("# a dry run cannot read the build: a real run takes the metadata match keys' spelling from "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("dry run complete: nothing was executed"), std::string::npos);
}

TEST_F(AgilioDeploy, DryRunWithoutTheSdkStillShowsThePlanAndSaysWhatIsMissing) {
  write_agilio_rendered(work / "r");
  const auto r = run_edgep4({"deploy", "--target", "agilio", "--dir", (work / "r").string(), "--dry-run", "--state-dir",
                             (work / "state").string(), "--sdk", (work / "no-sdk").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("# note: nfp4build not found"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("$ rtecli -r 127.0.0.1 -p 20206 design-load -f "), std::string::npos) << r.out;
}

TEST_F(AgilioDeploy, UnreachableRteNamesTheAddressAndRunsNothing) {
  write_agilio_rendered(work / "r");
  const int port = unused_loopback_port();
  auto args = deploy_args(work / "r");
  args[6] = "127.0.0.1:" + std::to_string(port);
  const auto r = fakes.run(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("RTE 127.0.0.1:" + std::to_string(port) + " is not reachable: Connection refused"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("The switch was not changed."), std::string::npos);
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioDeploy, MissingRenderedFileIsAnInputError) {
  write_agilio_rendered(work / "r");
  fs::remove(work / "r" / "plugin.c");
  const auto r = fakes.run(deploy_args(work / "r"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing plugin.c"), std::string::npos) << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioDeploy, MissingDirectoryAndWrongTargetAreInputErrors) {
  auto r = fakes.run(deploy_args(work / "nope"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rendered directory does not exist"), std::string::npos) << r.err;

  write_agilio_rendered(work / "r");
  write_text(work / "r" / "manifest.json", R"({"target": "bmv2"})");
  r = fakes.run(deploy_args(work / "r"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("manifest.json: field 'target' = \"bmv2\": rendered for bmv2, but deploying to agilio"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioDeploy, ManifestListingAMissingFileIsAnInputError) {
  write_agilio_rendered(work / "r");
  fs::remove(work / "r" / "edgep4.lua");
  const auto r = fakes.run(deploy_args(work / "r"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("field 'files[3]' = \"edgep4.lua\": listed in the manifest but missing"), std::string::npos)
      << r.err;
}

TEST_F(AgilioDeploy, MissingSdkSaysHowToPointAtIt) {
  write_agilio_rendered(work / "r");
  const auto r = run_shell("env PATH=/usr/bin:/bin " + shell_quote(EDGEP4_BINARY) + " deploy --target agilio --dir " +
                           shell_quote((work / "r").string()) + " --sdk " + shell_quote((work / "no-sdk").string()) +
                           " --state-dir " + shell_quote((work / "state").string()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nfp4build not found (on PATH, in " + (work / "no-sdk" / "p4" / "bin").string()),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--sdk DIR"), std::string::npos) << r.err;
}

TEST_F(AgilioDeploy, ToolsInsideTheSdkTreeAreFoundWithoutPath) {
  write_agilio_rendered(work / "r");
  fs::create_directories(fakes.sdk() / "p4" / "bin");
  for (const char* tool : {"nfp4build", "rtecli"}) fs::copy_file(fakes.bin() / tool, fakes.sdk() / "p4" / "bin" / tool);
  fakes.set("PATH", "/usr/bin:/bin");
  const auto r = fakes.run(deploy_args(work / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("$ cd "), std::string::npos);
  EXPECT_NE(r.out.find((fakes.sdk() / "p4" / "bin" / "nfp4build").string()), std::string::npos) << r.out;
}

TEST_F(AgilioDeploy, ExtraBuildFlagsAndPlatformPassThrough) {
  write_agilio_rendered(work / "r");
  auto args = deploy_args(work / "r");
  args.insert(args.end(), {"--platform", "hydrogen", "--build-flag=-DPIF_PLUGIN_INIT", "--build-flag=--nfirc_mac_ingress_timestamp"});
  const auto r = fakes.run(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto calls = fakes.calls();
  ASSERT_GE(calls.size(), 2u);
  ASSERT_EQ(calls[1].tool, "nfp4build");
  const auto& a = calls[1].argv;
  EXPECT_EQ(std::find(a.begin(), a.end(), "-l")[1], "hydrogen");
  EXPECT_EQ(a[a.size() - 2], "-DPIF_PLUGIN_INIT");
  EXPECT_EQ(a.back(), "--nfirc_mac_ingress_timestamp");
}

// What a rendered program needs built in (manifest "nfp4build_flags": the MAC ingress
// timestamp, no flow cache) goes to nfp4build before the user's own flags; a change of
// those flags alone is a rebuild, never a config-reload onto firmware built without them.
TEST_F(AgilioDeploy, TheProgramsBuildFlagsFromTheManifestComeFirst) {
  write_agilio_rendered(work / "r");
  auto manifest = nlohmann::json::parse(slurp(work / "r" / "manifest.json"));
  manifest["nfp4build_flags"] = {"--nfirc_mac_ingress_timestamp", "--disable-component", "flowcache"};
  write_text(work / "r" / "manifest.json", manifest.dump(2));
  auto args = deploy_args(work / "r");
  args.push_back("--build-flag=-DPIF_PLUGIN_INIT");
  ASSERT_EQ(fakes.run(args).exit_code, 0);
  auto calls = fakes.calls();
  ASSERT_GE(calls.size(), 2u);
  ASSERT_EQ(calls[1].tool, "nfp4build");
  // With the flow cache disabled, its headers' directory under the SDK (docs/agilio-sdk.md row 19).
  const std::vector<std::string> tail(calls[1].argv.end() - 6, calls[1].argv.end());
  EXPECT_EQ(tail, (std::vector<std::string>{"--nfirc_mac_ingress_timestamp", "--disable-component", "flowcache", "-I",
                                            (fakes.sdk() / "p4/components/flowcache/me/lib/flowcache").string(),
                                            "-DPIF_PLUGIN_INIT"}));

  write_agilio_rendered(work / "old");  // same program and config, rendered without the flags
  fakes.clear_log();
  args = deploy_args(work / "old");
  args.push_back("--build-flag=-DPIF_PLUGIN_INIT");
  ASSERT_EQ(fakes.run(args).exit_code, 0);
  calls = fakes.calls();
  ASSERT_GE(calls.size(), 2u);
  EXPECT_EQ(calls[1].tool, "nfp4build");

  manifest["nfp4build_flags"] = {"--nfirc_mac_ingress_timestamp", 7};
  write_text(work / "r" / "manifest.json", manifest.dump(2));
  const auto bad = fakes.run(deploy_args(work / "r"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("nfp4build_flags"), std::string::npos) << bad.err;
}

// The build decides how a metadata match key is spelt; deploy reads it from pif_design.json
// (vendor.tables_info.<table>.matches[].field) and loads, verifies and records the
// configuration so spelt. The fake rtecli rejects a key the design does not list, as a card does.
TEST_F(AgilioDeploy, MetadataKeysAreLoadedAsTheBuildSpellsThemAsRendered) {
  write_agilio_rendered(work / "r");
  const auto r = fakes.run(deploy_args(work / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(r.out.find("# user_config.json: metadata keys"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(slot() / "current" / "rendered" / "user_config.json"), slurp(work / "r" / "user_config.json"));
  const auto record = nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"));
  EXPECT_EQ(record["rte_keys"]["ingress::pose_correction_table"]["scalars.metadata@se"], "scalars.metadata@se");
  EXPECT_FALSE(record["rte_keys"].contains("ingress::tid_table"));  // a header key is loaded as written
}

TEST_F(AgilioDeploy, MetadataKeysAreRewrittenToTheControlPrefixedSpellingOfTheBuild) {
  write_agilio_rendered(work / "r");
  write_agilio_rendered(work / "b", sample_user_config(70));
  fakes.set("FAKE_NFP_META", "ingress");
  const auto r = fakes.run(deploy_args(work / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("# user_config.json: metadata keys as the build spells them: scalars.metadata@all_active -> "
                       "ingress::scalars.metadata@all_active (ingress::pose_correction_table), scalars.metadata@es -> "
                       "ingress::scalars.metadata@es (ingress::pose_correction_table), scalars.metadata@se -> "
                       "ingress::scalars.metadata@se (ingress::pose_correction_table)"),
            std::string::npos)
      << r.out;
  const auto card = fakes.rte(rte.port())["tables"]["ingress::pose_correction_table"]["rules"][0]["match"];
  EXPECT_TRUE(card.contains("ingress::scalars.metadata@se")) << card.dump();
  EXPECT_FALSE(card.contains("scalars.metadata@se")) << card.dump();
  const auto loaded = nlohmann::json::parse(slurp(slot() / "current" / "rendered" / "user_config.json"));
  EXPECT_EQ(loaded["tables"]["ingress::pose_correction_table"]["rules"][0]["match"], card);
  // The hand-written directory itself is untouched; the record has the mapping.
  EXPECT_NE(slurp(work / "r" / "user_config.json").find("\"scalars.metadata@se\""), std::string::npos);
  const auto record = nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"));
  EXPECT_EQ(record["rte_keys"]["ingress::pose_correction_table"]["scalars.metadata@es"], "ingress::scalars.metadata@es");

  // A configuration-only change maps the keys too (from the firmware's pif_design.json).
  fakes.clear_log();
  const auto b = fakes.run(deploy_args(work / "b"));
  ASSERT_EQ(b.exit_code, 0) << b.err << b.out;
  EXPECT_NE(b.out.find("configuration reloaded, firmware kept"), std::string::npos) << b.out;
  EXPECT_EQ(loaded_threshold(), "70");
  EXPECT_TRUE(fakes.rte(rte.port())["tables"]["ingress::pose_correction_table"]["rules"][0]["match"].contains(
      "ingress::scalars.metadata@se"));
}

// smartNIC-upf's build spells a field of its struct metadata_t "scalars.metadata_t@intf".
TEST_F(AgilioDeploy, MetadataKeysAreRewrittenToTheStructTypedSpellingOfTheBuild) {
  write_agilio_rendered(work / "r");
  fakes.set("FAKE_NFP_META", "metadata_t");
  const auto r = fakes.run(deploy_args(work / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto card = fakes.rte(rte.port())["tables"]["ingress::pose_correction_table"]["rules"][0]["match"];
  EXPECT_TRUE(card.contains("scalars.metadata_t@se")) << card.dump();
  const auto record = nlohmann::json::parse(slurp(slot() / "current" / "deployment.json"));
  EXPECT_EQ(record["rte_keys"]["ingress::pose_correction_table"]["scalars.metadata@se"], "scalars.metadata_t@se");
}

// A main.p4 whose clones are made the way render writes them (the destination as action
// data) and the way it once did (from a metadata field).
void write_cloning_program(const fs::path& dir, bool spec_from_metadata) {
  std::string p4 = slurp(dir / "main.p4");
  p4.insert(p4.find("    apply { }"),
            spec_from_metadata
                ? "    action pose_correct() { clone(CloneType.I2E, meta.edge.clone_session); }\n"
                : "    action clone_to_robot(bit<32> clone_spec) { clone(CloneType.I2E, clone_spec); }\n");
  write_text(dir / "main.p4", p4);
}

TEST_F(AgilioDeploy, AGeneratedCloneWhoseDestinationIsNeitherActionDataNorAConstantStopsTheBuild) {
  write_agilio_rendered(work / "ok");
  write_cloning_program(work / "ok", false);
  ASSERT_EQ(fakes.run(deploy_args(work / "ok")).exit_code, 0);
  const auto first = fakes.rte(rte.port());

  write_agilio_rendered(work / "bad", sample_user_config(70), "another design");
  write_cloning_program(work / "bad", true);
  fakes.clear_log();
  const auto r = fakes.run(deploy_args(work / "bad"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("pif_actions.c line "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the generated clone takes its destination from 'scalars_edge_clone_session', neither action "
                       "data nor a constant"),
            std::string::npos)
      << r.err;
  for (const auto& line : call_lines(fakes)) EXPECT_EQ(line.find("design-"), std::string::npos) << line;
  EXPECT_EQ(fakes.rte(rte.port()), first) << "the running design is left alone";
}

TEST(AgilioGeneratedClones, ActionDataAndConstantsAreDestinationsAndBareNamesAreNot) {
  // The shapes of SDK-generated pif_actions.c: a constant (rinku-shah/turboepc
  // out/pif_actions.c), action data, and a bare layout name.
  const auto clones = generated_clones(
      "        /* clone_ingress_pkt_to_egress(0x000001f4,fl) */\n"
      "                unsigned int _pif_clone_spec;\n"
      "                _pif_clone_spec = 0x1f4;\n"
      "                PIF_HEADER_SET_standard_metadata___clone_spec(stdmd, _pif_clone_spec);\n"
      "                _pif_clone_spec = _pif_act_data->clone_spec;\n"
      "    clone_spec = _actdata->spec;\n"
      "                _pif_clone_spec = scalars_edge_clone_session;\n");
  ASSERT_EQ(clones.size(), 4u);
  EXPECT_EQ(clones[0].line, 3u);
  EXPECT_EQ(clones[0].spec, "0x1f4");
  EXPECT_TRUE(clones[0].from_action_data_or_constant);
  EXPECT_TRUE(clones[1].from_action_data_or_constant);
  EXPECT_TRUE(clones[2].from_action_data_or_constant);
  EXPECT_EQ(clones[3].spec, "scalars_edge_clone_session");
  EXPECT_FALSE(clones[3].from_action_data_or_constant);
}

TEST_F(AgilioDeploy, AMetadataKeyTheBuildDoesNotListFailsTheBuildStepAndLeavesTheCardAlone) {
  write_agilio_rendered(work / "r");
  fakes.set("FAKE_NFP_META", "nomatch");
  const auto r = fakes.run(deploy_args(work / "r"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("step 'build' failed: " + (slot() / "pending" / "pif" / "pif_design.json").string() +
                       ": table ingress::pose_correction_table: no match field for our key "
                       "'scalars.metadata@all_active' (looked for a field ending in '@all_active' or '.all_active'); "
                       "the build's match fields are 'scalars.metadata@se_0', 'scalars.metadata@es_0', "
                       "'scalars.metadata@all_active_0'"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("The switch was not changed."), std::string::npos) << r.err;
  for (const auto& line : call_lines(fakes)) EXPECT_EQ(line.find("design-"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(slot() / "current"));
}

// The clone check (p4/README.md): a program that declares clone_requested and clone_seen has
// them read after the tables verified, and what they say is a note, never a failure.
TEST_F(AgilioDeploy, TheCloneCheckReportsWhatTheProgramsCloneRegistersSaw) {
  write_agilio_rendered(work / "r");
  write_text(work / "r" / "main.p4", slurp(work / "r" / "main.p4") +
                                         "// as render declares them (ingress, egress)\n"
                                         "register<bit<32>>(1) clone_requested;\nregister<bit<32>>(2) clone_seen;\n");
  const std::string rtecli = "rtecli -r 127.0.0.1 -p " + std::to_string(rte.port());
  struct Case {
    const char* traffic;
    const char* note;
  };
  const std::vector<Case> cases = {
      {"", "# note: clone check: clone_requested = 0: no pose correction has cloned a frame since the load, so the "
           "clone path is not shown yet on this card; after pose traffic, "},
      {"3:3:8", "# note: clone check: clone_requested = 3, clone_seen = [3, 0x108]: I2E clones reach egress with "
                "instance_type 8, as the program expects"},
      {"3:0:1", "# note: clone check: PROBLEM: clone_requested = 3, but no clone reached egress with instance_type 8; "
                "egress saw instance_type 1"},
      {"3:0:0", "# note: clone check: PROBLEM: clone_requested = 3, but egress saw no packet with an instance_type "
                "other than 0"},
  };
  for (const auto& c : cases) {
    fakes.set("FAKE_CLONES", c.traffic);
    fakes.clear_log();
    const auto r = fakes.run({"deploy", "--target", "agilio", "--dir", (work / "r").string(), "--rte", rte.endpoint(),
                              "--state-dir", fakes.deploy_state().string(), "--sdk", fakes.sdk().string(),
                              "--full-reload"});
    ASSERT_EQ(r.exit_code, 0) << c.traffic << r.err << r.out;
    EXPECT_NE(r.out.find(c.note), std::string::npos) << c.traffic << "\n" << r.out;
    const auto calls = call_lines(fakes);
    const auto reads = std::vector<std::string>(calls.end() - 2, calls.end());
    EXPECT_EQ(reads, (std::vector<std::string>{rtecli + " -j registers get -r clone_requested -i 0 -c 1",
                                               rtecli + " -j registers get -r clone_seen -i 0 -c 2"}));
  }
}

class AgilioInventory : public AgilioDeploy {
 protected:
  LoopbackListener rte2;

  fs::path write_inventory(const std::string& second_dir = "robot", const std::string& second_target = "agilio") {
    write_agilio_rendered(work / "operator");
    write_agilio_rendered(work / "robot", sample_user_config(90));
    const auto inv = work / "inventory.json";
    write_text(inv, nlohmann::json{{"switches",
                                    {{{"name", "edge-switch-1"}, {"target", "agilio"}, {"rte", rte.endpoint()}, {"dir", "operator"}},
                                     {{"name", "edge-switch-2"}, {"target", second_target}, {"rte", rte2.endpoint()},
                                      {"dir", second_dir}}}}}
                        .dump(2));
    return inv;
  }
  std::vector<std::string> inventory_args(const fs::path& inv) const {
    return {"deploy", "--target", "agilio", "--inventory", inv.string(), "--state-dir", fakes.deploy_state().string(),
            "--sdk", fakes.sdk().string()};
  }
};

TEST_F(AgilioInventory, DeploysEverySwitchInOrder) {
  const auto r = fakes.run(inventory_args(write_inventory()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(r.out.find("switch 1/2: edge-switch-1"), r.out.find("switch 2/2: edge-switch-2"));
  EXPECT_NE(r.out.find("ok     edge-switch-1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ok     edge-switch-2"), std::string::npos) << r.out;
  EXPECT_EQ(fakes.rte(rte2.port())["tables"]["ingress::tid_table"]["rules"][0]["action"]["data"]["threshold"]["value"], "90");
  EXPECT_EQ(loaded_threshold(), "50");
}

TEST_F(AgilioInventory, OneFailingSwitchIsReportedAndRolledBackWhileTheOtherDeploys) {
  fakes.set("FAKE_FAIL", "rtecli:design-load#2");  // the second switch's load
  const auto r = fakes.run(inventory_args(write_inventory()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("ok     edge-switch-1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAILED edge-switch-2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step 'load' failed: rtecli exited with code 1; rolled back: the failed design was unloaded"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("switch 'edge-switch-2': step 'load' failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 of 2 switches failed"), std::string::npos) << r.err;
  EXPECT_TRUE(fakes.rte(rte.port())["loaded"].get<bool>());
  EXPECT_FALSE(fakes.rte(rte2.port())["loaded"].get<bool>());
}

TEST_F(AgilioInventory, ASwitchWithAMissingDirectoryStopsEverythingBeforeItRuns) {
  const auto r = fakes.run(inventory_args(write_inventory("robot-typo")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("inventory.json: field 'switches[1].dir' = \"robot-typo\": no such rendered directory"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioInventory, ASwitchWithBrokenInputsStopsEverythingBeforeItRuns) {
  const auto inv = write_inventory();
  fs::remove(work / "robot" / "user_config.json");
  const auto r = fakes.run(inventory_args(inv));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("switch 'edge-switch-2': "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing user_config.json"), std::string::npos) << r.err;
  EXPECT_TRUE(fakes.calls().empty());
}

TEST_F(AgilioInventory, ATargetOtherThanTheCommandsIsAnInputError) {
  const auto r = fakes.run(inventory_args(write_inventory("robot", "bmv2")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("field 'switches[1].target' = \"bmv2\": this inventory entry is for bmv2"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace edgep4::testing
