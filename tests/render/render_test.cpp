// edgep4 render through the real binary: golden files for both targets, determinism, the
// manifest, template overrides, and every class of bad input (exit 2, nothing written).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "bmv2_cli.h"
#include "rte_config.h"
#include "sha256.h"
#include "output_directory.h"
#include "test_support.h"

namespace edgep4 {
namespace {
namespace fs = std::filesystem;
using edgep4::testing::CommandResult;
using edgep4::testing::run_edgep4;
using edgep4::testing::run_shell;
using edgep4::testing::ScratchDir;
using edgep4::testing::shell_quote;
using edgep4::testing::slurp;
using edgep4::testing::source_path;
using edgep4::testing::write_text;

const char* const kTargets[] = {"agilio", "bmv2", "ebpf"};

// The program's files. The output layer's own manifest (.edgep4-output.json) is left out:
// tests/base/output_file_test.cpp and tests/cli/bad_input_test.cpp hold what it does.
std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  names.erase(OutputDirectory::kManifest);
  return names;
}

// A working directory holding a tasks file and the 5x3 pose table it names, so that render
// runs with relative paths (the manifest records paths as given).
class Workspace {
 public:
  explicit Workspace(const fs::path& tasks_fixture) {
    fs::copy_file(tasks_fixture, dir / "tasks.json");
    const auto r = run_edgep4({"gen-table", "--geometry", source_path("examples/fsr-5x3.json").string(), "-o",
                               (dir / "pose-5x3.json").string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  // Runs `edgep4 ARGS` inside the workspace.
  CommandResult edgep4(const std::vector<std::string>& args) const {
    std::string line = fmt::format("cd {} && {}", shell_quote(dir.path().string()), shell_quote(EDGEP4_BINARY));
    for (const auto& a : args) line += fmt::format(" {}", shell_quote(a));
    return run_shell(line);
  }
  CommandResult render(const std::string& target, const std::string& out, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args{"render", "--tasks", "tasks.json", "--target", target, "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return edgep4(args);
  }
  fs::path operator/(const std::string& name) const { return dir / name; }
  ScratchDir dir;
};

fs::path fixture() { return source_path("tests/data/render/tasks-all.json"); }

// Golden files: tests/golden/render/<case>/<target>/<file>. EDGEP4_UPDATE_GOLDEN=1 rewrites
// them from the current output (review the diff before committing).
void check_golden(const fs::path& produced, const fs::path& golden) {
  const char* update = std::getenv("EDGEP4_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    fs::remove_all(golden);
    fs::create_directories(golden);
    for (const auto& name : files_in(produced)) fs::copy_file(produced / name, golden / name);
    return;
  }
  ASSERT_TRUE(fs::is_directory(golden)) << golden << " missing; run with EDGEP4_UPDATE_GOLDEN=1";
  EXPECT_EQ(files_in(produced), files_in(golden));
  for (const auto& name : files_in(golden)) {
    if (!fs::exists(produced / name)) continue;
    EXPECT_TRUE(slurp(produced / name) == slurp(golden / name))
        << (golden / name) << " differs from the rendered file; inspect with\n  diff " << (golden / name) << " "
        << (produced / name) << "\nand regenerate with EDGEP4_UPDATE_GOLDEN=1 if the change is intended";
  }
}

// The shipped examples, rendered from the source tree as a user would (relative paths).
class ExampleGolden : public ::testing::TestWithParam<std::tuple<const char*, const char*>> {};

TEST_P(ExampleGolden, MatchesGoldenFiles) {
  const auto [example, target] = GetParam();
  ScratchDir out;
  const auto r = run_shell(fmt::format("cd {} && {} render --tasks examples/{}.json --target {} --out {}",
                                       shell_quote(EDGEP4_SOURCE_DIR), shell_quote(EDGEP4_BINARY), example, target,
                                       shell_quote((out / "out").string())));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  check_golden(out / "out", source_path(fmt::format("tests/golden/render/{}/{}", example, target)));
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleGolden,
                         ::testing::Combine(::testing::Values("tasks-operator", "tasks-robot"),
                                            ::testing::ValuesIn(kTargets)));

class RenderTarget : public ::testing::TestWithParam<const char*> {};

// Every task kind and a port-bound binding in one configuration.
TEST_P(RenderTarget, MatchesGoldenFiles) {
  Workspace ws(fixture());
  const auto r = ws.render(GetParam(), "out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  check_golden(ws / "out", source_path(fmt::format("tests/golden/render/tasks-all/{}", GetParam())));
}

TEST_P(RenderTarget, WritesTheFilesOfItsTarget) {
  Workspace ws(fixture());
  const auto r = ws.render(GetParam(), "out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string target = GetParam();
  const std::set<std::string> expected =
      target == "agilio" ? std::set<std::string>{"main.p4", "plugin.c", "user_config.json", "edgep4.lua", "manifest.json"}
      : target == "bmv2" ? std::set<std::string>{"main.p4", "runtime.json", "commands.txt", "edgep4.lua", "manifest.json"}
                         : std::set<std::string>{"edgep4.bpf.c", "maps.json", "edgep4.lua", "manifest.json"};
  EXPECT_EQ(files_in(ws / "out"), expected);
  for (const auto& name : expected) EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
}

TEST_P(RenderTarget, IsDeterministic) {
  Workspace ws(fixture());
  ASSERT_EQ(ws.render(GetParam(), "a").exit_code, 0);
  ASSERT_EQ(ws.render(GetParam(), "b").exit_code, 0);
  ASSERT_EQ(files_in(ws / "a"), files_in(ws / "b"));
  for (const auto& name : files_in(ws / "a")) EXPECT_EQ(slurp(ws / "a" / name), slurp(ws / "b" / name)) << name;
}

TEST_P(RenderTarget, ManifestHashesInputsAndOutputs) {
  Workspace ws(fixture());
  ASSERT_EQ(ws.render(GetParam(), "out").exit_code, 0);
  const auto m = nlohmann::json::parse(slurp(ws / "out" / "manifest.json"));
  EXPECT_EQ(m["target"], GetParam());
  EXPECT_EQ(m["edgep4_version"], EDGEP4_VERSION);
  ASSERT_EQ(m["inputs"].size(), 2u);
  EXPECT_EQ(m["inputs"][0]["path"], "tasks.json");
  EXPECT_EQ(m["inputs"][0]["sha256"], sha256_hex(slurp(ws / "tasks.json")));
  EXPECT_EQ(m["inputs"][1]["role"], "pose_table");
  EXPECT_EQ(m["inputs"][1]["sha256"], sha256_hex(slurp(ws / "pose-5x3.json")));
  std::set<std::string> listed;
  for (const auto& f : m["files"]) {
    const std::string name = f["file"];
    listed.insert(name);
    EXPECT_EQ(f["sha256"], sha256_hex(slurp(ws / "out" / name))) << name;
    EXPECT_EQ(f["bytes"], fs::file_size(ws / "out" / name)) << name;
  }
  auto all = files_in(ws / "out");
  all.erase("manifest.json");
  EXPECT_EQ(listed, all);
  for (const auto& t : m["templates"]) EXPECT_EQ(t["origin"].get<std::string>().rfind("embedded:", 0), 0u);
}

TEST_P(RenderTarget, ReplacesItsEarlierOutputWholeAndRefusesAnyOtherDirectory) {
  Workspace ws(fixture());
  const std::string other = std::string(GetParam()) == "bmv2" ? "agilio" : "bmv2";
  ASSERT_EQ(ws.render(other, "out").exit_code, 0);
  ASSERT_EQ(ws.render(GetParam(), "out").exit_code, 0);
  EXPECT_EQ(fs::exists(ws / "out" / "plugin.c"), std::string(GetParam()) == "agilio") << "the other target's files went";
  fs::create_directories(ws / "mine");
  write_text(ws / "mine" / "notes.txt", "the user's");
  const auto r = ws.render(GetParam(), "mine");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not an earlier EdgeP4 output (it holds notes.txt)"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(ws / "mine" / "notes.txt"), "the user's");
  EXPECT_FALSE(fs::exists(ws / "mine" / "main.p4"));
}

INSTANTIATE_TEST_SUITE_P(Targets, RenderTarget, ::testing::ValuesIn(kTargets));

TEST(Render, ConfigsCarryTheBindings) {
  Workspace ws(fixture());
  ASSERT_EQ(ws.render("bmv2", "bmv2").exit_code, 0);
  ASSERT_EQ(ws.render("agilio", "agilio").exit_code, 0);
  const std::string commands = slurp(ws / "bmv2" / "commands.txt");
  // 0.5 mm at 100 units/mm = 50; heartbeat 100 ms = 100000 us; binding index = file order.
  EXPECT_NE(commands.find("table_add ingress.task_binding ingress.bind_tremor 1 => 0 50 1 100000\n"), std::string::npos);
  EXPECT_NE(commands.find("table_add ingress.task_binding ingress.bind_pose 2 => 1 500 500 100\n"), std::string::npos);
  EXPECT_NE(commands.find("table_add ingress.task_binding_port ingress.bind_forward 1 1 => 2\n"), std::string::npos);
  EXPECT_NE(commands.find("table_set_default ingress.task_binding ingress.unknown_tid_drop\n"), std::string::npos);
  EXPECT_NE(commands.find("mirroring_add 100 1\n"), std::string::npos);
  EXPECT_NE(commands.find("table_add ingress.route ingress.route_to 0 => 1\n"), std::string::npos);
  EXPECT_NE(commands.find("table_add ingress.pose_correction_table ingress.pose_correct 9 13 0 =>"), std::string::npos);

  const auto runtime = nlohmann::json::parse(slurp(ws / "bmv2" / "runtime.json"));
  EXPECT_EQ(runtime["clone_session_entries"][0]["clone_session_id"], 100);
  EXPECT_EQ(runtime["clone_session_entries"][0]["replicas"][0]["egress_port"], 1);
  bool found = false;
  for (const auto& e : runtime["table_entries"]) {
    if (e["table"] == "ingress.task_binding_port") {
      EXPECT_EQ(e["match"]["meta.task_id"], 1);
      EXPECT_EQ(e["match"]["standard_metadata.ingress_port"], 1);
      EXPECT_EQ(e["action_name"], "ingress.bind_forward");
      found = true;
    }
  }
  EXPECT_TRUE(found);

  const auto rte = nlohmann::json::parse(slurp(ws / "agilio" / "user_config.json"));
  const auto& tremor = rte["tables"]["ingress::task_binding"]["rules"][0];
  EXPECT_EQ(tremor["name"], "spiral");
  EXPECT_EQ(tremor["action"]["type"], "ingress::bind_tremor");
  EXPECT_EQ(tremor["action"]["data"]["threshold"]["value"], "50");
  EXPECT_EQ(rte["tables"]["ingress::route"]["rules"][0]["action"]["data"]["port"]["value"], "p1");
  // The NFP clones to the port in a clone_spec with bit 31 set, not to a session or a
  // multicast group; the spec is action data of clone_table, a rule per pose binding keyed by
  // it (SDK 6.0.1's generator takes no metadata field for it: docs/agilio-sdk.md row 1).
  EXPECT_FALSE(rte.contains("multicast"));
  bool pose_binding_seen = false;
  for (const auto& table : {"ingress::task_binding", "ingress::task_binding_port"})
    for (const auto& rule : rte["tables"][table]["rules"])
      if (rule["action"]["type"] == "ingress::bind_pose") {
        EXPECT_EQ(rule["action"]["data"].size(), 3u) << rule.dump();  // binding and the two thresholds
        EXPECT_EQ(rule["action"]["data"]["binding"]["value"], "1") << rule.dump();
        pose_binding_seen = true;
      }
  EXPECT_TRUE(pose_binding_seen);
  const auto& clones = rte["tables"]["ingress::clone_table"]["rules"];
  ASSERT_EQ(clones.size(), 1u) << rte["tables"].dump();
  EXPECT_EQ(clones[0]["match"]["scalars.metadata@pose_binding"]["value"], "1");
  EXPECT_EQ(clones[0]["action"]["type"], "ingress::clone_to_robot");
  EXPECT_EQ(clones[0]["action"]["data"]["clone_spec"]["value"], std::to_string(0x80000000u | 1u));  // port 1
  EXPECT_TRUE(rte["tables"].contains("ingress::pose_correction_table"));
  const std::string p4 = slurp(ws / "agilio" / "main.p4");
  EXPECT_NE(p4.find("action clone_to_robot(bit<32> clone_spec) {"), std::string::npos);
  EXPECT_NE(p4.find("clone(CloneType.I2E, clone_spec);"), std::string::npos);
  EXPECT_EQ(p4.find("clone(CloneType.I2E, meta."), std::string::npos) << "no clone spec from metadata";
}

// SDK 6.0.1's generator parses update_checksum's condition only as valid(h) or (h.f) == (v):
// the rewrite flag is a struct field compared with a constant, on both P4 targets.
TEST(Render, TheChecksumConditionHasAShapeTheNfpGeneratorParses) {
  Workspace ws(fixture());
  for (const char* target : {"agilio", "bmv2"}) {
    ASSERT_EQ(ws.render(target, target).exit_code, 0);
    const std::string p4 = slurp(ws / target / "main.p4");
    const auto at = p4.find("update_checksum(");
    ASSERT_NE(at, std::string::npos) << target;
    const std::string condition = p4.substr(at + 16, p4.find(',', at) - at - 16);
    static const std::regex shape(R"(^\s*(\w+(\.\w+)*\.isValid\(\)|\(?\w+(\.\w+)+\)?\s*==\s*\(?\d+\)?)\s*$)");
    EXPECT_TRUE(std::regex_match(condition, shape)) << target << ": " << condition;
    EXPECT_EQ(condition.find("meta.edge.rewritten"), condition.find_first_not_of(" \n")) << condition;
  }
}

TEST(Render, UserConfigIsWhatDeployReadsBack) {
  Workspace ws(fixture());
  ASSERT_EQ(ws.render("agilio", "out").exit_code, 0);
  const RteConfig config = load_rte_config(ws / "out" / "user_config.json");
  std::set<std::string> tables;
  for (const auto& t : config.tables) tables.insert(t.name);
  EXPECT_EQ(tables, (std::set<std::string>{"ingress::clone_table", "ingress::pose_correction_table", "ingress::route",
                                           "ingress::task_binding", "ingress::task_binding_port"}));
  EXPECT_EQ(config.registers.size(), 8u);  // 6 tremor registers + the two halves of the Agilio clock
}

TEST(Render, CommandsAreWhatDeployParses) {
  Workspace ws(fixture());
  ASSERT_EQ(ws.render("bmv2", "out").exit_code, 0);
  const CliProgram program = parse_cli_program(slurp(ws / "out" / "commands.txt"), "commands.txt");
  ASSERT_EQ(program.mirrors.size(), 1u);
  EXPECT_EQ(program.mirrors[0].session, 100u);
  EXPECT_EQ(program.mirrors[0].port, 1u);
  EXPECT_EQ(program.tables(), (std::vector<std::string>{"ingress.pose_correction_table", "ingress.route",
                                                        "ingress.task_binding", "ingress.task_binding_port"}));
  EXPECT_EQ(program.defaults.size(), 3u);  // route, task_binding, pose_correction_table
}

TEST(Render, ProgramFollowsTheGeometryAndPort) {
  Workspace ws(fixture());
  nlohmann::json tasks = nlohmann::json::parse(slurp(ws / "tasks.json"));
  tasks["udp_port"] = 4242;
  write_text(ws / "tasks.json", tasks.dump());
  ASSERT_EQ(ws.render("bmv2", "out").exit_code, 0);
  const std::string p4 = slurp(ws / "out" / "main.p4");
  EXPECT_NE(p4.find("const bit<16> EDGEP4_UDP_PORT = 4242;"), std::string::npos);
  EXPECT_NE(p4.find("bit<16> f14;"), std::string::npos);
  EXPECT_EQ(p4.find("bit<16> f15;"), std::string::npos);
  EXPECT_NE(slurp(ws / "out" / "edgep4.lua").find(":add(4242, edgep4)"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Table memory: the pose table must fit the target's table, checked before anything is written
// (a table too large would otherwise fail at load, on the switch).

TEST(RenderTableMemory, RefusesAPoseTableLargerThanTheTargetHolds) {
  for (const std::string target : kTargets) {
    Workspace ws(fixture());
    const auto r = ws.render(target, "out", {"--pose-table-capacity", "105"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    for (const std::string& m : std::vector<std::string>{
             "tasks.json: field 'bindings[1].table' = pose-5x3.json: binding 'grip': ",
          "pose_correction_table needs 106 entries (C(15, 2) + 1 for 15 FSR cells), more than the 105 the " + target +
              " target holds (--pose-table-capacity 105)"})
      EXPECT_NE(r.err.find(m), std::string::npos) << m << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(ws / "out"));
    // Exactly the entries is enough; the program then declares no more than the target holds.
    const auto fits = ws.render(target, "fits", {"--pose-table-capacity", "106"});
    ASSERT_EQ(fits.exit_code, 0) << fits.err;
    if (target == "ebpf")
      EXPECT_NE(slurp(ws / "fits" / "edgep4.bpf.c").find("    __uint(max_entries, 106);\n    __type(key, struct pose_key);"), std::string::npos);
    else
      EXPECT_NE(slurp(ws / "fits" / "main.p4").find("        size = 106;\n"), std::string::npos);
  }
  EXPECT_EQ(run_edgep4({"render", "--tasks", "t.json", "--target", "bmv2", "-o", "x", "--pose-table-capacity", "0"})
                .exit_code,
            2);
  EXPECT_EQ(run_edgep4({"render", "--tasks", "t.json", "--target", "bmv2", "-o", "x", "--pose-table-capacity", "-5"})
                .exit_code,
            2);
}

// The largest array the wire format allows (16 x 16 cells, 32 641 entries) fits both targets.
TEST(RenderTableMemory, A16x16TableFitsBothTargets) {
  Workspace ws(fixture());
  nlohmann::json g = nlohmann::json::parse(slurp(source_path("examples/fsr-5x3.json")));
  g["rows"] = g["columns"] = 16;
  g["gap_x_mm"] = g["gap_y_mm"] = 3;
  g["base_cell"] = 8;
  write_text(ws / "fsr-16x16.json", g.dump());
  ASSERT_EQ(ws.edgep4({"gen-table", "--geometry", "fsr-16x16.json", "-o", "pose-16x16.json"}).exit_code, 0);
  nlohmann::json tasks = nlohmann::json::parse(slurp(ws / "tasks.json"));
  tasks["bindings"][1]["table"] = "pose-16x16.json";
  write_text(ws / "tasks.json", tasks.dump());
  for (const auto& [target, p4_size, capacity] :
       {std::tuple{"agilio", 65535, 65535}, std::tuple{"bmv2", 65536, 16777215}}) {
    const auto r = ws.render(target, target);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(fmt::format("pose_correction_table: 32641 entries (key 33 bits, action data 112 bits), size "
                                     "{}; the {} target holds {}",
                                     p4_size, target, capacity)),
              std::string::npos)
        << r.out;
    EXPECT_NE(slurp(ws / target / "main.p4").find(fmt::format("        size = {};\n", p4_size)), std::string::npos);
    const auto m = nlohmann::json::parse(slurp(ws / target / "manifest.json"));
    EXPECT_EQ(m["pose_table"]["entries"], 32641);
    EXPECT_EQ(m["pose_table"]["p4_size"], p4_size);
    EXPECT_EQ(m["pose_table"]["target_capacity"], capacity);
  }
  const auto rte = nlohmann::json::parse(slurp(ws / "agilio" / "user_config.json"));
  EXPECT_EQ(rte["tables"]["ingress::pose_correction_table"]["rules"].size(), 32641u);
  const auto runtime = nlohmann::json::parse(slurp(ws / "bmv2" / "runtime.json"));
  std::size_t pose_entries = 0;
  for (const auto& e : runtime["table_entries"]) pose_entries += e["table"] == "ingress.pose_correction_table";
  EXPECT_EQ(pose_entries, 32642u);  // the default action and every entry
}

// ---------------------------------------------------------------------------
// Templates: overrides, export, errors.

TEST(RenderTemplates, OverrideReplacesOneTemplateAndIsRecorded) {
  Workspace ws(fixture());
  fs::create_directories(ws / "custom");
  write_text(ws / "custom" / "edgep4.lua.mustache", "-- custom dissector for port {{wire.udp_port}}\n");
  const auto r = ws.render("bmv2", "out", {"--templates", "custom"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(ws / "out" / "edgep4.lua"), "-- custom dissector for port 18007\n");
  const std::string manifest = slurp(ws / "out" / "manifest.json");
  EXPECT_NE(manifest.find("\"origin\": \"custom/edgep4.lua.mustache\""), std::string::npos) << manifest;
}

TEST(RenderTemplates, ExportedTemplatesRenderTheSameProgram) {
  Workspace ws(fixture());
  const auto e = ws.edgep4({"render", "--export-templates", "exported"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_TRUE(fs::exists(ws / "exported" / "main.p4.mustache"));
  EXPECT_TRUE(fs::exists(ws / "exported" / "p4_carrier_headers.mustache"));
  EXPECT_TRUE(fs::exists(ws / "exported" / "checksums.p4"));
  ASSERT_EQ(ws.render("agilio", "a").exit_code, 0);
  ASSERT_EQ(ws.render("agilio", "b", {"--templates", "exported"}).exit_code, 0);
  for (const auto& name : files_in(ws / "a")) {
    if (name != "manifest.json") {
      EXPECT_EQ(slurp(ws / "a" / name), slurp(ws / "b" / name)) << name;
    }
  }
  // An earlier export is replaced; a directory the user has added a file to is not.
  EXPECT_EQ(ws.edgep4({"render", "--export-templates", "exported"}).exit_code, 0);
  write_text(ws / "exported" / "my-notes.txt", "mine");
  EXPECT_EQ(ws.edgep4({"render", "--export-templates", "exported"}).exit_code, 2);
  EXPECT_EQ(slurp(ws / "exported" / "my-notes.txt"), "mine");
}

// ---------------------------------------------------------------------------
// Bad input: exit 2, one clear line, and no output directory.

struct BadInput {
  const char* name;
  std::function<void(nlohmann::json&)> edit;  // applied to tasks-all.json
  std::string target;
  std::string message;                        // must appear in stderr
  std::function<void(const Workspace&)> prepare = nullptr;
};

// A second, different 5x3 table (other pitch) next to the first.
void add_other_table(const Workspace& ws) {
  nlohmann::json g = nlohmann::json::parse(slurp(source_path("examples/fsr-5x3.json")));
  g["gap_x_mm"] = 7;
  write_text(ws / "fsr-other.json", g.dump());
  const auto r = run_edgep4({"gen-table", "--geometry", (ws / "fsr-other.json").string(), "-o",
                             (ws / "pose-other.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Names the case in ctest's listing instead of dumping the struct's bytes.
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class RenderBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RenderBadInput, ExitsWithTwoAndWritesNothing) {
  const BadInput& c = GetParam();
  Workspace ws(fixture());
  nlohmann::json tasks = nlohmann::json::parse(slurp(ws / "tasks.json"));
  if (c.edit) c.edit(tasks);
  if (c.prepare) c.prepare(ws);
  write_text(ws / "tasks.json", tasks.dump(2));
  const auto r = ws.render(c.target, "out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(ws / "out"));
  for (const auto& name : files_in(ws.dir.path())) EXPECT_EQ(name.find(".out.tmp"), std::string::npos) << name;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RenderBadInput,
    ::testing::Values(
        BadInput{"unknown_target", nullptr, "tofino", "--target: tofino not in {agilio,bmv2,ebpf}"},
        BadInput{"tid_bound_twice",
                 [](nlohmann::json& t) { t["bindings"][3]["tid"] = 2; },
                 "bmv2", "TID 2 is already bound"},
        BadInput{"threshold_out_of_int16",
                 [](nlohmann::json& t) { t["bindings"][0]["threshold_mm"] = 400.0; },
                 "agilio", "more than the int16 maximum 32767"},
        BadInput{"pose_without_table",
                 [](nlohmann::json& t) { t["bindings"][1].erase("table"); },
                 "bmv2", "bindings[1].table"},
        BadInput{"pose_table_missing",
                 [](nlohmann::json& t) { t["bindings"][1]["table"] = "absent.json"; },
                 "bmv2", "absent.json"},
        BadInput{"name_not_identifier",
                 [](nlohmann::json& t) { t["bindings"][0]["name"] = "spiral; drop"; },
                 "agilio", "bindings[0].name"},
        BadInput{"name_is_a_keyword",
                 [](nlohmann::json& t) { t["bindings"][0]["name"] = "table"; },
                 "bmv2", "field 'bindings[0].name' = \"table\": a keyword of P4, C or Lua"},
        BadInput{"bmv2_port_too_wide",
                 [](nlohmann::json& t) { t["bindings"][1]["robot_port"] = 600; },
                 "bmv2", "field 'bindings[1].robot_port' = 600: BMv2 ports are 9 bits"},
        BadInput{"two_pose_tables",
                 [](nlohmann::json& t) {
                   t["bindings"].push_back({{"name", "grip2"}, {"tid", 9}, {"task", "pose_correction"},
                                            {"table", "pose-other.json"}});
                 },
                 "bmv2", "every pose-correction binding of a switch must use the same table", add_other_table}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return std::string(info.param.name); });

TEST(RenderBadInputs, TwoPoseTablesThatAreTheSameFileContentAreFine) {
  Workspace ws(fixture());
  fs::copy_file(ws / "pose-5x3.json", ws / "pose-copy.json");
  nlohmann::json tasks = nlohmann::json::parse(slurp(ws / "tasks.json"));
  tasks["bindings"].push_back({{"name", "grip2"}, {"tid", 9}, {"task", "pose_correction"}, {"table", "pose-copy.json"}});
  write_text(ws / "tasks.json", tasks.dump());
  const auto r = ws.render("bmv2", "out");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(RenderBadInputs, UnwritableOutputDirectory) {
  Workspace ws(fixture());
  write_text(ws / "plain-file", "not a directory");
  const auto r = ws.render("bmv2", "plain-file/out");
  EXPECT_EQ(r.exit_code, 1) << r.err;  // cannot be created: a write failure
  EXPECT_NE(r.err.find("plain-file/out"), std::string::npos) << r.err;
  const auto r2 = ws.render("bmv2", "plain-file");
  EXPECT_EQ(r2.exit_code, 2) << r2.err;
  EXPECT_NE(r2.err.find("exists and is not a directory"), std::string::npos) << r2.err;
  EXPECT_EQ(slurp(ws / "plain-file"), "not a directory");
}

TEST(RenderBadInputs, MissingOptionsAndMissingTasksFile) {
  EXPECT_EQ(run_edgep4({"render", "--target", "bmv2", "--out", "x"}).exit_code, 2);
  const auto r = run_edgep4({"render", "--tasks", "/nonexistent/tasks.json", "--target", "bmv2", "--out", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/tasks.json"), std::string::npos) << r.err;
}

TEST(RenderBadInputs, BrokenTemplateOverrideIsAnInputErrorAndWritesNothing) {
  Workspace ws(fixture());
  fs::create_directories(ws / "custom");
  write_text(ws / "custom" / "main.p4.mustache", "{{#never_closed}}\n");
  auto r = ws.render("bmv2", "out", {"--templates", "custom"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("custom/main.p4.mustache"), std::string::npos) << r.err;
  write_text(ws / "custom" / "main.p4.mustache", "{{undefined_variable}}\n");
  r = ws.render("bmv2", "out", {"--templates", "custom"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("unknown variable 'undefined_variable'"), std::string::npos) << r.err;
  fs::remove(ws / "custom" / "main.p4.mustache");
  write_text(ws / "custom" / "main.p4.mustashe", "typo");
  r = ws.render("bmv2", "out", {"--templates", "custom"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not a template edgep4 knows"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(ws / "out"));
}

}  // namespace
}  // namespace edgep4
