// deploy, task and unload of the eBPF target on veth pairs in a network namespace this test
// creates and removes: replayed traffic comes out with exactly the frames `simulate`
// forwards, `task` changes it by map writes without reloading, a second deploy replaces the
// program in place, and unload leaves the interfaces as they were (no clsact qdisc, no pins).
//
//   netns ep4l-<pid>:  h0 ==veth== sw0 [tc ingress: edgep4.bpf.o]  sw1 ==veth== h1
//
// `ip netns exec` mounts a fresh /sys, without the host's bpffs, so the pins go to a BPF
// filesystem the test mounts in its scratch directory (deploy --pin-root).
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <fmt/format.h>

#include "ebpf_switch.h"
#include "frame_compare.h"
#include "model_run.h"
#include "pcap_io.h"
#include "target_workspace.h"
#include "test_support.h"
#include "wire_format.h"

namespace edgep4::testing {
namespace {
namespace fs = std::filesystem;

std::string edgep4_cmd(const std::vector<std::string>& args) {
  std::string line = shell_quote(EDGEP4_BINARY);
  for (const auto& a : args) {
    line += ' ';  // not " " + shell_quote(a): GCC 12 warns falsely (-Wrestrict) on that
    line += shell_quote(a);
  }
  return line;
}

class BpfMount {
 public:
  explicit BpfMount(const fs::path& dir) : dir_(dir) {
    fs::create_directories(dir);
    ok_ = ::mount("bpf", dir.c_str(), "bpf", 0, nullptr) == 0;
  }
  ~BpfMount() {
    if (ok_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool ok() const { return ok_; }

 private:
  fs::path dir_;
  bool ok_ = false;
};

void expect_replay_equals_model(const VethNamespace& ns, const TargetWorkspace& ws, const fs::path& tasks,
                                const fs::path& trace, const std::string& label) {
  const fs::path sim = ws / (label + "-sim");
  const auto s = run_edgep4({"simulate", "--tasks", tasks.string(), "--in", trace.string(), "--out", sim.string()});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const fs::path got = ws / (label + "-h1.pcap");
  const auto r = run_shell(ns.in(edgep4_cmd({"replay", "--in", trace.string(), "-i", "h0", "--capture", "h1", "-o", got.string()})));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto model = read_capture(sim / "port-1.pcap");
  ASSERT_FALSE(model.empty());
  DecodeOptions options{{wire::kDefaultUdpPort}, 15};
  const auto c = compare_port(model, read_capture(got), options, wire::TelemetryClockKind::linux_mono);
  EXPECT_EQ(c.differing, 0u) << label << ": " << c.report;
}

TEST(LiveEbpf, DeployReplayTaskRedeployAndUnloadOnVethPairs) {
  EDGEP4_REQUIRE_EBPF();
  VethNamespace ns(fmt::format("ep4l-{}", ::getpid()), {{"sw0", "h0"}, {"sw1", "h1"}});
  ASSERT_TRUE(ns.ok()) << ns.problem();
  TargetWorkspace ws("examples/tasks-operator.json");
  BpfMount bpffs(ws / "bpf");
  ASSERT_TRUE(bpffs.ok()) << "cannot mount a BPF filesystem";
  const std::vector<std::string> where = {"--state-dir", (ws / "state").string(), "--name", "edge1"};
  const std::string pin_root = (ws / "bpf" / "edgep4").string();

  const auto rendered = ws / "rendered";
  ASSERT_EQ(run_edgep4({"render", "--target", "ebpf", "--tasks", ws.tasks().string(), "--out", rendered.string()}).exit_code, 0);
  std::vector<std::string> deploy = {"deploy", "--target", "ebpf", "--dir", rendered.string(), "-i", "0@sw0", "-i", "1@sw1",
                                     "--pin-root", pin_root};
  deploy.insert(deploy.end(), where.begin(), where.end());
  const auto d = run_shell(ns.in(edgep4_cmd(deploy)));
  ASSERT_EQ(d.exit_code, 0) << d.out << d.err;
  EXPECT_NE(d.out.find("verified"), std::string::npos) << d.out;

  const fs::path spiral = ws / "spiral.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "spiral", "--seconds", "2", "--seed", "7", "-o", spiral.string()}).exit_code, 0);
  expect_replay_equals_model(ns, ws, ws.tasks(), spiral, "deployed");

  // task: 1.5 mm by a map write. A trace far from the spiral's end starts both the switch's
  // state and a fresh model with a forward.
  std::string text = slurp(ws.tasks());
  text.replace(text.find("\"threshold_mm\": 0.5"), 19, "\"threshold_mm\": 1.5");
  const fs::path tasks2 = ws / "tasks-1.5mm.json";
  write_text(tasks2, text);
  std::vector<std::string> task = {"task", "--target", "ebpf", "--tasks", tasks2.string()};
  task.insert(task.end(), where.begin(), where.end());
  const auto t = run_shell(ns.in(edgep4_cmd(task)));
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  EXPECT_NE(t.out.find("1 change applied and verified"), std::string::npos) << t.out;
  const fs::path line = ws / "line.pcap", far = ws / "far.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "line", "--seconds", "2", "--seed", "8", "-o", line.string()}).exit_code, 0);
  {
    // Every position +100 mm (10 000 units) in x.
    PcapReader reader(line);
    PcapWriter w(far);
    CapturedFrame f;
    while (reader.next(f)) {
      Frame frame(f.bytes.begin(), f.bytes.end());
      DecodedFrame dec;
      ASSERT_EQ(decode_edgep4_frame(frame, DecodeOptions{{wire::kDefaultUdpPort}, 15}, dec), FrameStatus::ok);
      const std::size_t x = dec.udp.payload_offset + wire::coordinate_field_offset(wire::CoordField::x);
      const auto v = static_cast<std::uint16_t>((frame[x] << 8 | frame[x + 1]) + 10000);
      frame[x] = static_cast<std::uint8_t>(v >> 8);
      frame[x + 1] = static_cast<std::uint8_t>(v);
      w.write(f.timestamp_ns, frame);
    }
    w.commit();
  }
  expect_replay_equals_model(ns, ws, tasks2, far, "after-task");

  // A second deploy replaces the program at the same tc filter while commands flow (the new
  // program's tremor state changes under the read-back); the first one's pins go.
  // 100 000 commands/s for 3 s: several frames reach the new program between its attach and
  // the read-back.
  const fs::path stream = ws / "stream.pcap";
  ASSERT_EQ(run_edgep4({"synth", "operator", "--task", "spiral", "--seconds", "300", "--seed", "9", "-o", stream.string()})
                .exit_code,
            0);
  const std::string traffic =
      ns.in(edgep4_cmd({"replay", "--in", stream.string(), "-i", "h0", "--speed", "100"})) + " >/dev/null 2>&1 & sleep 0.5; ";
  const auto again = run_shell(traffic + ns.in(edgep4_cmd(deploy)) + "; status=$?; wait; exit $status");
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  std::size_t deployments = 0;
  for (const auto& e : fs::directory_iterator(fs::path(pin_root) / "edge1")) deployments += e.is_directory() ? 1 : 0;
  EXPECT_EQ(deployments, 1u) << "the previous deployment's pins were not removed";

  // A deploy that fails after it changed the switch: a "clang" that compiles the program and
  // then, as another tool might, puts its own BPF program at edgep4's filter on sw1. The new
  // program is attached on sw0 before sw1 refuses it; the rollback must attach the previous
  // one on sw0 again, leave sw1's foreign program alone, remove the new pins and keep the
  // record.
  {
    const auto before = run_shell(ns.in("tc filter show dev sw0 ingress")).out;
    const fs::path fake = ws / "clang-and-intruder";
    write_text(ws / "intruder.c",
               "#include <linux/bpf.h>\n#include <linux/pkt_cls.h>\n#include <bpf/bpf_helpers.h>\n"
               "SEC(\"tc\") int intruder(struct __sk_buff *skb) { return TC_ACT_OK; }\n"
               "char LICENSE[] SEC(\"license\") = \"GPL\";\n");
    write_text(fake, "#!/bin/sh\nclang \"$@\" || exit $?\n"
                     "clang -O2 -target bpf -I /usr/include/x86_64-linux-gnu -I /usr/include/aarch64-linux-gnu -c " +
                         shell_quote((ws / "intruder.c").string()) + " -o " + shell_quote((ws / "intruder.o").string()) +
                         " && tc filter replace dev sw1 ingress handle 1 pref 1 bpf da obj " +
                         shell_quote((ws / "intruder.o").string()) + " sec tc\n");
    fs::permissions(fake, fs::perms::owner_all);
    std::vector<std::string> failing = deploy;
    failing.insert(failing.end(), {"--clang", fake.string()});
    const auto f = run_shell(ns.in(edgep4_cmd(failing)));
    EXPECT_EQ(f.exit_code, 1) << f.out << f.err;
    EXPECT_NE(f.err.find("sw0: previous program attached again"), std::string::npos) << f.out << f.err;
    EXPECT_EQ(run_shell(ns.in("tc filter show dev sw0 ingress")).out, before) << "sw0 does not run the previous program";
    EXPECT_NE(run_shell(ns.in("tc filter show dev sw1 ingress")).out.find("intruder"), std::string::npos);
    std::size_t pinned = 0;
    for (const auto& e : fs::directory_iterator(fs::path(pin_root) / "edge1")) pinned += e.is_directory() ? 1 : 0;
    EXPECT_EQ(pinned, 1u) << "the failed deployment's pins were left";
    run_shell(ns.in("tc filter del dev sw1 ingress handle 1 pref 1 bpf"));
  }

  std::vector<std::string> unload = {"deploy", "--target", "ebpf", "--unload", "--pin-root", pin_root};
  unload.insert(unload.end(), where.begin(), where.end());
  const auto u = run_shell(ns.in(edgep4_cmd(unload)));
  ASSERT_EQ(u.exit_code, 0) << u.out << u.err;
  for (const char* dev : {"sw0", "sw1"}) {
    const auto q = run_shell(ns.in(fmt::format("tc qdisc show dev {}", dev)));
    EXPECT_EQ(q.out.find("clsact"), std::string::npos) << dev << " still has the clsact qdisc: " << q.out;
  }
  EXPECT_FALSE(fs::exists(fs::path(pin_root) / "edge1")) << "pins left after unload";
  const auto none = run_shell(ns.in(edgep4_cmd(task)));
  EXPECT_NE(none.exit_code, 0) << "task after unload must find no deployment: " << none.out;
}

}  // namespace
}  // namespace edgep4::testing
