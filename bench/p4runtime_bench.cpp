// Rules per second into a live simple_switch_grpc: the 16x16 pose table (examples/tasks-16x16.json,
// 32 641 pose entries plus the bindings) written over P4Runtime (one Write batch, as deploy
// --p4runtime sends it) against the same rules piped through simple_switch_CLI (commands.txt,
// as deploy over Thrift sends it), each into a freshly pushed pipeline, and each read back the
// way its deploy verifies (a P4Runtime Read; table_dump). Needs p4c-bm2-ss, simple_switch_grpc
// and simple_switch_CLI on PATH; built only with the P4Runtime client, never run by tests.
//   build/bench/p4runtime_bench
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "bmv2_cli.h"
#include "output_file.h"
#include "p4runtime_changes.h"
#include "p4runtime_client.h"
#include "p4runtime_entities.h"
#include "pose_generator.h"
#include "pose_table_formats.h"
#include "process_runner.h"
#include "render.h"
#include "tcp_probe.h"
#include "geometry.h"
#include "json_input.h"

using namespace edgep4;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

ProcessResult run(SystemProcessRunner& runner, std::vector<std::string> argv, std::string input = "") {
  ProcessRequest r;
  r.argv = std::move(argv);
  if (!input.empty()) r.stdin_data = std::move(input);
  r.timeout = std::chrono::minutes(30);
  auto result = runner.run(r);
  if (!result.ok()) throw std::runtime_error(r.argv[0] + " failed: " + result.err);
  return result;
}

std::uint16_t free_port(std::uint16_t from) {
  for (std::uint16_t p = from;; ++p)
    if (tcp_connect_error({"127.0.0.1", p}, std::chrono::milliseconds(200))) return p;
}
}  // namespace

int main() {
  const fs::path work = fs::temp_directory_path() / ("edgep4-p4rt-bench-" + std::to_string(::getpid()));
  fs::create_directories(work);
  SystemProcessRunner runner;
  const fs::path source = EDGEP4_SOURCE_DIR;
  const auto table = generate_pose_table(load_geometry(source / "examples" / "fsr-16x16.json"));
  write_output_file(work / "fsr-16x16.table.json", render_pose_table(table, PoseTableFormat::json), "table");
  fs::copy_file(source / "examples" / "tasks-16x16.json", work / "tasks-16x16.json");
  RenderRequest request;
  request.tasks_file = work / "tasks-16x16.json";
  request.target = RenderTarget::bmv2;
  const auto program = render_program(request);
  for (const auto& [name, text] : program.files) write_output_file(work / name, text, name);
  try {
    run(runner, {"p4c-bm2-ss", "--p4v", "16", "--p4runtime-files", (work / "main.p4info.txt").string(), "-o",
                 (work / "main.json").string(), (work / "main.p4").string()});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "p4runtime_bench: %s\n", e.what());
    fs::remove_all(work);
    return 1;
  }

  const std::uint16_t grpc_port = free_port(static_cast<std::uint16_t>(40000 + ::getpid() % 10000));
  const std::uint16_t thrift_port = free_port(static_cast<std::uint16_t>(grpc_port + 1));
  const std::string address = "127.0.0.1:" + std::to_string(grpc_port);
  const auto sw = runner.start_background({"simple_switch_grpc", "--no-p4", "--thrift-port", std::to_string(thrift_port),
                                           "--", "--grpc-server-addr", address},
                                          work / "ssg.log");
  if (!wait_for_tcp({"127.0.0.1", grpc_port}, std::chrono::seconds(60), [&] { return runner.has_exited(sw); })) {
    std::fprintf(stderr, "simple_switch_grpc did not start (log %s)\n", (work / "ssg.log").c_str());
    runner.stop_background(sw);
    return 1;
  }
  int status = 0;
  try {
    const p4rt::P4InfoIndex index(p4rt::load_p4info_text(work / "main.p4info.txt"), "main.p4info.txt");
    const std::string device_config = read_text_file(work / "main.json");
    const auto entities = p4rt::entities_of(p4rt::entities_from_runtime_json(
        nlohmann::json::parse(read_text_file(work / "runtime.json")), index, "runtime.json"));
    p4rt::Client client(address, 0, {0, 1}, std::chrono::seconds(20));

    client.set_pipeline(index.info(), device_config);
    auto t0 = Clock::now();
    p4rt::BatchWriter writer(client);
    writer.apply(p4rt::plan_changes({}, entities, index));
    const double write_s = seconds_since(t0);
    t0 = Clock::now();
    const auto read = client.read(p4rt::filters_for(entities));
    const double read_s = seconds_since(t0);
    const auto diffs = p4rt::differences(entities, read, index);
    std::printf("%zu rules (16x16 pose table and bindings)\n", entities.size());
    std::printf("P4Runtime  write %7.2f s  %8.0f rules/s (%s)   read back %6.2f s  %8.0f rules/s%s\n", write_s,
                entities.size() / write_s, p4rt::atomicity_name(writer.mode()).c_str(), read_s, read.size() / read_s,
                diffs.empty() ? "" : "  READ-BACK DIFFERS");

    // The same rules through the CLI into a fresh pipeline (a push empties every table).
    client.set_pipeline(index.info(), device_config);
    const auto cli = parse_cli_program(read_text_file(work / "commands.txt"), "commands.txt");
    const std::vector<std::string> base = {"simple_switch_CLI", "--thrift-port", std::to_string(thrift_port)};
    t0 = Clock::now();
    run(runner, base, read_text_file(work / "commands.txt"));
    const double cli_write_s = seconds_since(t0);
    std::string dumps;
    for (const auto& t : cli.tables()) dumps += "table_dump " + t + "\n";
    t0 = Clock::now();
    const auto dumped = run(runner, base, dumps);
    const double cli_read_s = seconds_since(t0);
    std::printf("CLI        write %7.2f s  %8.0f rules/s (%zu commands)     table_dump %6.2f s  %8.0f rules/s (%zu bytes)\n",
                cli_write_s, cli.commands.size() / cli_write_s, cli.commands.size(), cli_read_s,
                cli.entries.size() / cli_read_s, dumped.out.size());
    if (!diffs.empty()) status = 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "p4runtime_bench: %s\n", e.what());
    status = 1;
  }
  runner.stop_background(sw);
  fs::remove_all(work);
  return status;
}
