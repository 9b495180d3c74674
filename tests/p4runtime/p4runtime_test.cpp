// The P4Runtime client and the rendered control plane as P4Runtime entities: the entities equal
// the simple_switch_CLI commands render writes from the same rules, and on a live
// simple_switch_grpc they go in, read back equal, a refused update is named by its index, and
// a second controller with a lower election id cannot take over.
#include <gtest/gtest.h>
#include <signal.h>

#include <fmt/format.h>

#include <set>
#include <thread>

#include "bmv2_cli.h"
#include "deploy_fakes.h"
#include "error.h"
#include "grpc_switch.h"
#include "p4_tools.h"
#include "process_runner.h"
#include "tcp_probe.h"
#include "p4runtime_client.h"
#include "p4runtime_entities.h"
#include "test_support.h"

namespace edgep4::testing {
namespace {

namespace fs = std::filesystem;
using p4rt::Client;
using p4rt::P4InfoIndex;

struct Rendered {
  fs::path dir;
  P4InfoIndex index;
  nlohmann::json runtime;
};

// render --target bmv2, then p4c-bm2-ss for main.json and the P4Info, as deploy does.
std::optional<Rendered> render_and_compile(const ScratchDir& work, const std::string& tasks, std::string& problem) {
  const fs::path dir = work / "r";
  auto r = run_edgep4({"render", "--tasks", source_path(tasks).string(), "--target", "bmv2", "-o", dir.string()});
  if (r.exit_code != 0) {
    problem = r.err;
    return std::nullopt;
  }
  const auto c = run_shell("p4c-bm2-ss --p4v 16 --p4runtime-files " + shell_quote((dir / "main.p4info.txt").string()) +
                           " -o " + shell_quote((dir / "main.json").string()) + " " +
                           shell_quote((dir / "main.p4").string()));
  if (c.exit_code != 0) {
    problem = c.err;
    return std::nullopt;
  }
  return Rendered{dir, P4InfoIndex(p4rt::load_p4info_text(dir / "main.p4info.txt"), "main.p4info.txt"),
                  nlohmann::json::parse(slurp(dir / "runtime.json"))};
}

std::multiset<std::string> described(const std::vector<p4::v1::Entity>& entities, const P4InfoIndex& index) {
  std::multiset<std::string> out;
  for (const auto& e : entities) out.insert(p4rt::describe_entity(e, index));
  return out;
}

std::multiset<std::string> described(const p4rt::RuntimeEntities& r, const P4InfoIndex& index) {
  std::vector<p4::v1::Entity> entities;
  for (const auto& u : r.updates) entities.push_back(u.entity());
  return described(entities, index);
}

// The CLI commands in the same one-line form (exact matches and parameters are decimal there).
std::multiset<std::string> described(const CliProgram& cli, const P4InfoIndex& index) {
  std::multiset<std::string> out;
  auto params_of = [&](const std::string& action, const std::vector<std::string>& values) {
    const auto& a = index.action(action);
    std::vector<std::string> p;
    for (std::size_t i = 0; i < values.size(); ++i) p.push_back(fmt::format("{}={}", a.params.at(i).name, std::stoull(values[i], nullptr, 0)));
    std::sort(p.begin(), p.end());
    return fmt::format("{}({})", action, fmt::join(p, ","));
  };
  for (const auto& e : cli.entries) {
    const auto& t = index.table(e.table);
    std::vector<std::string> m;
    for (std::size_t i = 0; i < e.match.size(); ++i) m.push_back(fmt::format("{}={}", t.match.at(i).name, std::stoull(e.match[i], nullptr, 0)));
    std::sort(m.begin(), m.end());
    out.insert(fmt::format("{} [{}] -> {}", e.table, fmt::join(m, ","), params_of(e.action, e.params)));
  }
  for (const auto& d : cli.defaults) out.insert(fmt::format("{} (default) -> {}", d.table, params_of(d.action, d.params)));
  for (const auto& m : cli.mirrors) out.insert(fmt::format("clone_session {} -> {}.1", m.session, m.port));
  return out;
}

// What one side has and the other has not, for a readable failure.
std::string difference(const std::multiset<std::string>& want, const std::multiset<std::string>& got) {
  std::string out;
  std::vector<std::string> d;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(d));
  for (const auto& x : d) out += "\n  missing: " + x;
  d.clear();
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(d));
  for (const auto& x : d) out += "\n  extra:   " + x;
  return out;
}

TEST(P4RuntimeEntities, EqualTheCliCommandsRenderWritesFromTheSameRules) {
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  for (const std::string tasks : {"examples/tasks-robot.json", "examples/tasks-operator.json", "tests/data/target/heartbeat.json"}) {
    ScratchDir work;
    std::string problem;
    const auto r = render_and_compile(work, tasks, problem);
    ASSERT_TRUE(r) << tasks << ": " << problem;
    const auto entities = p4rt::entities_from_runtime_json(r->runtime, r->index, "runtime.json");
    const CliProgram cli = parse_cli_program(slurp(r->dir / "commands.txt"), "commands.txt");
    EXPECT_EQ(difference(described(entities, r->index), described(cli, r->index)), "") << tasks;
    EXPECT_EQ(entities.table_entries, cli.entries.size()) << tasks;
    EXPECT_EQ(entities.clone_sessions, cli.mirrors.size()) << tasks;
    EXPECT_GT(entities.table_entries, 2u) << tasks;
    // Every CLI command is one of those entities, except register_reset: a pipeline push
    // (SetForwardingPipelineConfig) starts every register at 0, and this PI build refuses
    // register writes ("Register writes are not supported yet").
    std::size_t covered = 0;
    for (const auto& c : cli.commands)
      if (c.text.rfind("register_reset ", 0) != 0) ++covered;
    EXPECT_EQ(covered, cli.entries.size() + cli.defaults.size() + cli.mirrors.size()) << tasks;
    EXPECT_TRUE(cli.registers.empty()) << tasks;
  }
}

TEST(P4RuntimeEntities, ValuesAreFullWidthBigEndianAndCheckedAgainstTheirWidth) {
  EXPECT_EQ(p4rt::encode_value(0x1ff, 9, "port"), std::string("\x01\xff", 2));
  EXPECT_EQ(p4rt::encode_value(5, 16, "x"), std::string("\x00\x05", 2));
  EXPECT_EQ(p4rt::decode_value(std::string("\x01\xff", 2)), 0x1ffu);
  EXPECT_EQ(p4rt::decode_value(std::string("\x05", 1)), 5u);  // the canonical (shortest) form reads the same
  try {
    p4rt::encode_value(512, 9, "runtime.json: table_entries[1]: ingress.route_to(port)");
    FAIL() << "512 fits in 9 bits?";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("table_entries[1]: ingress.route_to(port) = 512: does not fit in 9 bits"),
              std::string::npos)
        << e.what();
  }
}

TEST(LiveP4Runtime, PipelineEntriesReadBackRefusedUpdateAndArbitration) {
  EDGEP4_REQUIRE_P4_TOOL(p4c, "p4c-bm2-ss");
  EDGEP4_REQUIRE_P4_TOOL(ssg, "simple_switch_grpc");
  ScratchDir work;
  std::string problem;
  const auto r = render_and_compile(work, "examples/tasks-robot.json", problem);
  ASSERT_TRUE(r) << problem;
  GrpcSwitch sw(work);
  ASSERT_TRUE(sw.ready()) << "simple_switch_grpc did not open its gRPC port: " << sw.problem();

  Client primary(sw.address(), 0, {0, 10}, std::chrono::seconds(20));
  EXPECT_EQ(primary.api_version().substr(0, 2), "1.");
  primary.set_pipeline(r->index.info(), slurp(r->dir / "main.json"));
  EXPECT_EQ(primary.get_p4info().tables_size(), r->index.info().tables_size());

  const auto entities = p4rt::entities_from_runtime_json(r->runtime, r->index, "runtime.json");
  primary.write(entities.updates, p4::v1::WriteRequest::CONTINUE_ON_ERROR);
  const auto read = primary.read(p4rt::read_filters_for(entities));
  EXPECT_EQ(difference(described(entities, r->index), described(read, r->index)), "");

  // A batch with one good update and one the switch refuses (the route for port 0 exists).
  p4::v1::Update good = entities.updates.back();  // the last pose rule, moved to a new key
  const auto& pose_table = r->index.table("ingress.pose_correction_table");
  ASSERT_EQ(good.entity().table_entry().table_id(), pose_table.id);
  good.mutable_entity()->mutable_table_entry()->mutable_match(0)->mutable_exact()->set_value(
      p4rt::encode_value(200, pose_table.match[0].bitwidth, "se"));
  p4::v1::Update duplicate;
  for (const auto& u : entities.updates)
    if (u.entity().has_table_entry() && !u.entity().table_entry().is_default_action()) {
      duplicate = u;
      break;
    }
  try {
    primary.write({good, duplicate}, p4::v1::WriteRequest::CONTINUE_ON_ERROR);
    FAIL() << "the duplicate entry was accepted";
  } catch (const p4rt::P4RuntimeError& e) {
    ASSERT_EQ(e.failed_updates().size(), 1u) << e.what();
    EXPECT_EQ(e.failed_updates()[0].index, 1u);
    EXPECT_EQ(e.failed_updates()[0].code, static_cast<int>(grpc::StatusCode::ALREADY_EXISTS)) << e.what();
    EXPECT_NE(std::string(e.what()).find("update 1: ALREADY_EXISTS"), std::string::npos) << e.what();
  }
  // CONTINUE_ON_ERROR: the good one went in.
  const auto after = primary.read(p4rt::read_filters_for(entities));
  EXPECT_EQ(after.size(), read.size() + 1);

  // ROLLBACK_ON_ERROR: a target either offers it (the batch is undone) or answers UNIMPLEMENTED
  // before it changes anything (BMv2's PI does the latter); either way nothing changed.
  p4::v1::Update another = good;
  another.mutable_entity()->mutable_table_entry()->mutable_match(0)->mutable_exact()->set_value(
      p4rt::encode_value(201, pose_table.match[0].bitwidth, "se"));
  try {
    primary.write({another, duplicate}, p4::v1::WriteRequest::ROLLBACK_ON_ERROR);
    FAIL() << "the duplicate entry was accepted";
  } catch (const p4rt::P4RuntimeError& e) {
    EXPECT_TRUE(e.code() == static_cast<int>(grpc::StatusCode::UNIMPLEMENTED) ||
                e.code() == static_cast<int>(grpc::StatusCode::UNKNOWN))
        << e.what();
  }
  EXPECT_EQ(difference(described(after, r->index), described(primary.read(p4rt::read_filters_for(entities)), r->index)), "");

  // Another controller with a lower election id is not primary and is told who is.
  try {
    Client second(sw.address(), 0, {0, 5}, std::chrono::seconds(10));
    FAIL() << "a lower election id became primary";
  } catch (const p4rt::P4RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("the primary holds 0:10"), std::string::npos) << e.what();
    EXPECT_EQ(e.code(), static_cast<int>(grpc::StatusCode::PERMISSION_DENIED));
  }
  // The refused controller changed nothing: the primary still writes.
  p4::v1::Update again = good;
  again.mutable_entity()->mutable_table_entry()->mutable_match(0)->mutable_exact()->set_value(
      p4rt::encode_value(202, pose_table.match[0].bitwidth, "se"));
  EXPECT_NO_THROW(primary.write({again}, p4::v1::WriteRequest::CONTINUE_ON_ERROR));

  // Every update of a batch refused, its errors all reported (the whole loaded program again:
  // more than gRPC's default 8 KiB of trailing metadata).
  try {
    primary.write(entities.updates, p4::v1::WriteRequest::CONTINUE_ON_ERROR);
    FAIL() << "the program was accepted twice";
  } catch (const p4rt::P4RuntimeError& e) {
    std::size_t inserts = 0;
    for (const auto& u : entities.updates) inserts += u.type() == p4::v1::Update::INSERT;
    EXPECT_EQ(e.failed_updates().size(), inserts) << e.what();
  }

  // Registers: a cell written and read back where the target offers it; BMv2's P4Runtime
  // server answers UNIMPLEMENTED for both (its PI has no register support), which the error
  // names. Either way the request was well-formed: no INVALID_ARGUMENT.
  const auto& tremor_x = r->index.register_array("ingress.tremor_x");
  EXPECT_EQ(tremor_x.bitwidth, 16);
  try {
    primary.write({[&] {
                     p4::v1::Update u;
                     u.set_type(p4::v1::Update::MODIFY);
                     *u.mutable_entity() = p4rt::register_cell(tremor_x, 0, 1234);
                     return u;
                   }()},
                  p4::v1::WriteRequest::CONTINUE_ON_ERROR);
    const auto cells = primary.read({p4rt::register_cell(tremor_x, 0)});
    ASSERT_EQ(cells.size(), 1u);
    EXPECT_EQ(p4rt::register_cell_value(cells[0]), 1234u);
    RecordProperty("registers", "written and read back");
  } catch (const p4rt::P4RuntimeError& e) {
    RecordProperty("registers", e.what());
    const bool refused = e.code() == static_cast<int>(grpc::StatusCode::UNIMPLEMENTED) ||
                         (e.failed_updates().size() == 1 &&
                          e.failed_updates()[0].code == static_cast<int>(grpc::StatusCode::UNIMPLEMENTED));
    EXPECT_TRUE(refused) << e.what();
  }
  EXPECT_THROW(p4rt::register_cell(tremor_x, tremor_x.size), InputError);
  EXPECT_THROW(p4rt::register_cell(tremor_x, 0, 0x10000), InputError);

  // A controller with a higher election id takes the role: the switch tells the old primary
  // on its stream, and the old primary's next write is refused and says why.
  EXPECT_TRUE(primary.is_primary());
  Client higher(sw.address(), 0, {0, 20}, std::chrono::seconds(10));
  for (int i = 0; i < 100 && primary.is_primary(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(primary.is_primary());
  p4::v1::Update late = good;
  late.mutable_entity()->mutable_table_entry()->mutable_match(0)->mutable_exact()->set_value(
      p4rt::encode_value(203, pose_table.match[0].bitwidth, "se"));
  try {
    primary.write({late}, p4::v1::WriteRequest::CONTINUE_ON_ERROR);
    FAIL() << "a controller that lost the primary role wrote";
  } catch (const p4rt::P4RuntimeError& e) {
    EXPECT_EQ(e.code(), static_cast<int>(grpc::StatusCode::PERMISSION_DENIED)) << e.what();
    EXPECT_NE(std::string(e.what()).find("is no longer primary"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(higher.is_primary());
}

TEST(LiveP4Runtime, NoServerIsAClearErrorNotAHang) {
  const int port = unused_loopback_port();
  try {
    Client c(fmt::format("127.0.0.1:{}", port), 0, {0, 1}, std::chrono::milliseconds(500));
    FAIL() << "connected to nothing";
  } catch (const p4rt::P4RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("no server answered within 500 ms"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edgep4::testing
