// Frames per second of the eBPF target's pipeline: the rendered program run by the kernel on
// one frame `repeat` times (BPF_PROG_TEST_RUN; the kernel reports the mean per run), for each
// kind of frame the two example switches see. Needs root and clang; built, never run by tests.
//   sudo build/bench/ebpf_bench [repeat]
//
// It runs in a network namespace of its own with one veth pair, so a pose correction's clone is
// really sent (bpf_clone_redirect), as on a host. With repeat > 1 the kernel runs the program
// on the same buffer: from the second run on the frame already carries telemetry, which is
// replaced in place (the first run grew it by 24 bytes); the "1 run per call" line measures the
// growing path, syscall included.
#include <net/if.h>
#include <sched.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "codec.h"
#include "ebpf_maps.h"
#include "ebpf_object.h"
#include "frame.h"
#include "process_runner.h"
#include "render.h"

using namespace edgep4;
namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kIngressBase = 1000;

struct Case {
  const char* name;
  std::vector<std::uint8_t> frame;
  std::uint16_t port;
};

std::vector<std::uint8_t> frame_with(std::uint16_t tid, const std::vector<std::uint16_t>& fsr, std::int16_t x) {
  CoordinateMetadata m;
  m.sid = 1;
  m.tid = tid;
  m.x = x;
  m.qw = 10000;
  m.fsr_count = 15;
  for (std::size_t i = 0; i < fsr.size(); ++i) m.fsr[i] = fsr[i];
  FrameAddressing a;
  a.vlan_tci = 0xC064;
  return build_edgep4_frame(a, m);
}

std::unique_ptr<ebpf::LoadedProgram> load(const fs::path& tasks, const fs::path& dir, std::uint32_t ifindex) {
  RenderRequest request;
  request.tasks_file = tasks;
  request.target = RenderTarget::ebpf;
  const auto program = render_program(request);
  fs::create_directories(dir);
  for (const auto& [name, text] : program.files) {
    std::FILE* f = std::fopen((dir / name).c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  SystemProcessRunner runner;
  ebpf::compile_program(runner, dir / std::string(ebpf::kProgramFile), dir / std::string(ebpf::kObjectFile));
  auto loaded = std::make_unique<ebpf::LoadedProgram>(dir / std::string(ebpf::kObjectFile));
  const auto maps = ebpf::load_maps_file(dir / std::string(ebpf::kMapsFile));
  loaded->maps().write_entries(maps.layouts, maps.entries);
  // Port p arrives as ingress ifindex kIngressBase + p (BPF_PROG_TEST_RUN takes any number);
  // every port leaves on the one veth, so routes and clones are really sent.
  const auto& to_port = ebpf::find_layout(maps.layouts, ebpf::kPortOfIfindexMap);
  const auto& to_ifindex = ebpf::find_layout(maps.layouts, ebpf::kIfindexOfPortMap);
  for (std::int64_t p = 0; p < 3; ++p) {
    loaded->maps().update(to_port, ebpf::encode_fields(to_port.key, {{{"ifindex", kIngressBase + p}}}, "port"),
                         ebpf::encode_fields(to_port.value, {{{"valid", 1}, {"port", p}}}, "port"));
    loaded->maps().update(to_ifindex, ebpf::encode_fields(to_ifindex.key, {{{"port", p}}}, "port"),
                         ebpf::encode_fields(to_ifindex.value, {{{"ifindex", ifindex}}}, "port"));
  }
  return loaded;
}

// The floor every figure stands on, measured in the same run: a tc program that only returns
// (BPF_PROG_TEST_RUN's own loop and the skb it builds), and one that also reads the clock
// once (bpf_ktime_get_ns, slow on some VMs). Two hosts are compared by what lies above them.
// LoadedProgram takes the program named edgep4_ingress; each baseline is an object of its own.
std::unique_ptr<ebpf::LoadedProgram> load_baseline(const fs::path& dir, const char* name, const char* body) {
  fs::create_directories(dir);
  const fs::path source = dir / (std::string(name) + ".bpf.c"), object = dir / (std::string(name) + ".bpf.o");
  std::FILE* f = std::fopen(source.c_str(), "wb");
  std::fprintf(f,
               "#include <linux/bpf.h>\n#include <bpf/bpf_helpers.h>\n"
               "SEC(\"tc\") int edgep4_ingress(struct __sk_buff *skb) { %s }\n"
               "char LICENSE[] SEC(\"license\") = \"GPL\";\n",
               body);
  std::fclose(f);
  SystemProcessRunner runner;
  ebpf::compile_program(runner, source, object);
  return std::make_unique<ebpf::LoadedProgram>(object);
}

double empty_ns = 0;  // the empty program's mean per run, once measured

void measure(const ebpf::LoadedProgram& program, const Case& c, std::uint32_t repeat) {
  const auto r = program.test_run(c.frame, kIngressBase + c.port, repeat);
  const double ns = r.duration_ns;
  std::printf("  %-48s %7.1f ns/frame  %6.2f M frames/s  %7.1f ns above empty  (reason %u)\n", c.name, ns,
              ns > 0 ? 1e3 / ns : 0.0, ns - empty_ns, r.reason);
}

void measure_single_calls(const ebpf::LoadedProgram& program, const Case& c, std::uint32_t calls) {
  const auto start = std::chrono::steady_clock::now();
  for (std::uint32_t i = 0; i < calls; ++i) program.test_run(c.frame, kIngressBase + c.port, 1);
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / calls;
  std::printf("  %-48s %7.1f ns/frame  %6.2f M frames/s  (1 run per call, syscall included)\n", c.name, ns, 1e3 / ns);
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint32_t repeat = argc > 1 ? static_cast<std::uint32_t>(std::atol(argv[1])) : 1000000;
  if (::unshare(CLONE_NEWNET) != 0) {
    std::perror("unshare(CLONE_NEWNET) (run as root)");
    return 1;
  }
  if (std::system("ip link set lo up && ip link add b0 type veth peer name b1 && ip link set b0 up && ip link set b1 up") != 0)
    return 1;
  const std::uint32_t ifindex = ::if_nametoindex("b0");
  const fs::path scratch = fs::temp_directory_path() / ("edgep4-ebpf-bench-" + std::to_string(::getpid()));
  const fs::path source = fs::path(EDGEP4_SOURCE_DIR) / "examples";
  try {
    std::printf("eBPF target, BPF_PROG_TEST_RUN x %u on one CPU (kernel's mean per run)\n", repeat);
    {
      const Case any{"", frame_with(1, {}, 0), 0};
      const auto empty = load_baseline(scratch / "baseline", "empty", "return 0;");
      empty_ns = empty->test_run(any.frame, kIngressBase, repeat).duration_ns;
      const auto clock = load_baseline(scratch / "baseline", "clock",
                                       "skb->cb[0] = (__u32)bpf_ktime_get_ns(); return 0;");
      const double clock_ns = clock->test_run(any.frame, kIngressBase, repeat).duration_ns;
      std::printf("baseline\n  %-48s %7.1f ns/frame  %6.2f M frames/s\n", "empty tc program (returns at once)", empty_ns,
                  empty_ns > 0 ? 1e3 / empty_ns : 0.0);
      std::printf("  %-48s %7.1f ns/frame  %6.2f M frames/s  %7.1f ns above empty\n", "one bpf_ktime_get_ns()", clock_ns,
                  clock_ns > 0 ? 1e3 / clock_ns : 0.0, clock_ns - empty_ns);
    }
    {
      const auto program_ptr = load(source / "tasks-operator.json", scratch / "operator", ifindex);
      const auto& program = *program_ptr;
      std::printf("edge switch 1 (examples/tasks-operator.json)\n");
      const Case tremor{"tremor command, below threshold (dropped)", frame_with(1, {}, 100), 0};
      program.test_run(tremor.frame, kIngressBase + tremor.port, 1);  // the binding's first frame is forwarded
      measure(program, tremor, repeat);
      measure(program, {"feedback, forward task (+ telemetry)", frame_with(2, {}, 0), 1}, repeat);
      measure_single_calls(program, {"feedback, forward task (+ telemetry)", frame_with(2, {}, 0), 1}, 200000);
    }
    {
      const auto program_ptr = load(source / "tasks-robot.json", scratch / "robot", ifindex);
      const auto& program = *program_ptr;
      std::printf("edge switch 2 (examples/tasks-robot.json, 5x3 FSR)\n");
      std::vector<std::uint16_t> straight(15, 0), tilted(15, 0);
      for (int i : {1, 4, 7, 10, 13}) straight[i] = 900;  // the base column, fully pressed
      for (int i : {0, 4, 8}) tilted[i] = 900;            // a diagonal contact
      measure(program, {"grip feedback, grip_ok (scan + lookup)", frame_with(2, straight, 0), 1}, repeat);
      measure(program, {"grip feedback, correct (scan + lookup + clone)", frame_with(2, tilted, 0), 1}, repeat);
      measure_single_calls(program, {"grip feedback, correct (scan + lookup + clone)", frame_with(2, tilted, 0), 1},
                           200000);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ebpf_bench: %s\n", e.what());
    fs::remove_all(scratch);
    return 1;
  }
  fs::remove_all(scratch);
  return 0;
}
