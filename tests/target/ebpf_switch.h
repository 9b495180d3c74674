#pragma once
// The rendered eBPF program as a switch under test: rendered and compiled from a tasks file,
// loaded with libbpf and filled from maps.json (the code deploy uses), its ports veth
// interfaces in a network namespace the test creates and removes. Every frame goes through
// BPF_PROG_TEST_RUN: the original leaves as the run's output (its port in skb->cb), the
// clone is really sent by bpf_clone_redirect on the port's veth and read at its peer.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <net/if.h>
#include <pcap/pcap.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bmv2_files.h"
#include "ebpf_object.h"
#include "error.h"
#include "frame.h"
#include "pcap_io.h"
#include "process_runner.h"
#include "target_workspace.h"
#include "test_support.h"

namespace edgep4::testing {

// Why this machine cannot run the eBPF target (empty: it can): not root, no clang, or a
// kernel that refuses BPF programs.
inline std::string ebpf_unavailable_reason() {
  if (::geteuid() != 0) return "not root (BPF programs need CAP_BPF and CAP_NET_ADMIN)";
  if (run_shell("command -v clang >/dev/null").exit_code != 0) return "clang not found";
  if (!std::filesystem::exists("/sys/fs/bpf")) return "no /sys/fs/bpf (bpffs)";
  return "";
}

#define EDGEP4_REQUIRE_EBPF()                                                      \
  do {                                                                              \
    const std::string why = ::edgep4::testing::ebpf_unavailable_reason();           \
    if (!why.empty()) GTEST_SKIP() << "eBPF target not testable here: " << why;     \
  } while (0)

// Enters a named network namespace (ip netns) for this thread; leaves on destruction.
class EnteredNetns {
 public:
  explicit EnteredNetns(const std::string& name) {
    home_ = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
    const int ns = ::open(("/var/run/netns/" + name).c_str(), O_RDONLY | O_CLOEXEC);
    ok_ = home_ >= 0 && ns >= 0 && ::setns(ns, CLONE_NEWNET) == 0;
    if (ns >= 0) ::close(ns);
  }
  ~EnteredNetns() {
    if (home_ >= 0) {
      if (ok_) ::setns(home_, CLONE_NEWNET);
      ::close(home_);
    }
  }
  bool ok() const { return ok_; }

 private:
  int home_ = -1;
  bool ok_ = false;
};

inline std::uint64_t monotonic_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::uint64_t>(t.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(t.tv_nsec);
}

struct EbpfFrameResult {
  std::string reason;  // the model's reason name; frame statuses are reported as not_edgep4
  std::uint64_t before_ns = 0;  // CLOCK_MONOTONIC just before the run (bpf_ktime_get_ns's clock)
};

class EbpfTestSwitch {
 public:
  // Renders `ws`'s tasks for the eBPF target, compiles and loads it; `ports` are the switch
  // ports (veth sw<port>, peer sw<port>p, in a namespace of its own).
  EbpfTestSwitch(const TargetWorkspace& ws, const std::set<unsigned>& ports)
      : veth_(fmt::format("ep4e-{}", ::getpid()), pairs(ports)) {
    if (!veth_.ok()) {
      problem_ = "creating the namespace failed: " + veth_.problem();
      return;
    }
    entered_.emplace(veth_.name());
    if (!entered_->ok()) {
      problem_ = "cannot enter the namespace";
      return;
    }
    const auto out = ws / "rendered-ebpf";
    const auto r = run_edgep4({"render", "--tasks", ws.tasks().string(), "--target", "ebpf", "--out", out.string()});
    if (r.exit_code != 0) {
      problem_ = "render failed: " + r.err;
      return;
    }
    rendered_ = out;
    try {
      SystemProcessRunner runner;
      ebpf::compile_program(runner, out / std::string(ebpf::kProgramFile), ws / std::string(ebpf::kObjectFile));
      maps_ = ebpf::load_maps_file(out / std::string(ebpf::kMapsFile));
      program_.emplace(ws / std::string(ebpf::kObjectFile));
      program_->check_layouts(maps_.layouts);
      program_->maps().write_entries(maps_.layouts, maps_.entries);
      const auto bad = program_->maps().verify_entries(maps_.layouts, maps_.entries);
      if (!bad.empty()) problem_ = "read-back after filling the maps: " + bad.front();
      for (unsigned port : ports) {
        const std::string dev = fmt::format("sw{}", port), peer = dev + "p";
        const unsigned ifindex = ::if_nametoindex(dev.c_str());
        ifindex_[port] = ifindex;
        program_->maps().write_entries(maps_.layouts, ebpf::port_map_entries({{static_cast<std::uint16_t>(port), ifindex}}));
        open_capture(port, peer);
      }
    } catch (const std::exception& e) {
      problem_ = e.what();
    }
  }
  ~EbpfTestSwitch() {
    for (auto& [port, p] : captures_) pcap_close(p);
  }
  EbpfTestSwitch(const EbpfTestSwitch&) = delete;
  EbpfTestSwitch& operator=(const EbpfTestSwitch&) = delete;

  const std::string& problem() const { return problem_; }
  const std::filesystem::path& rendered() const { return rendered_; }
  ebpf::LoadedProgram& program() { return *program_; }
  const ebpf::MapsFile& maps() const { return maps_; }
  unsigned ifindex(unsigned port) const { return ifindex_.at(port); }

  // One frame arriving on `port`: what left (appended to `out` per port) and why.
  EbpfFrameResult run(unsigned port, const Frame& frame, std::map<unsigned, std::vector<Frame>>& out) {
    EbpfFrameResult r;
    r.before_ns = monotonic_ns();
    const auto t = program_->test_run(frame, ifindex_.at(port));
    r.reason = reason_names().at(t.reason);
    if (t.clone_port) {
      auto clone = next_captured(*t.clone_port);
      if (clone) out[*t.clone_port].push_back(std::move(*clone));
      else ADD_FAILURE() << "the program reports a clone to port " << *t.clone_port << " that did not arrive";
    }
    if (t.out_port) {
      EXPECT_EQ(t.retval, 7u) << "an original for port " << *t.out_port << " must be TC_ACT_REDIRECT";
      out[*t.out_port].push_back(t.data);
    }
    return r;
  }

  static const std::vector<std::string>& reason_names() {
    static const std::vector<std::string> names = [] {
      std::vector<std::string> v;
      const auto data = ebpf::ebpf_template_data(TaskConfig{}, 1);
      for (const auto& r : data["reasons"]) v.push_back(r["name"].get<std::string>());
      return v;
    }();
    return names;
  }

 private:
  static std::vector<std::pair<std::string, std::string>> pairs(const std::set<unsigned>& ports) {
    std::vector<std::pair<std::string, std::string>> p;
    for (unsigned port : ports) p.emplace_back(fmt::format("sw{}", port), fmt::format("sw{}p", port));
    return p;
  }

  void open_capture(unsigned port, const std::string& dev) {
    char err[PCAP_ERRBUF_SIZE] = {};
    pcap_t* p = pcap_create(dev.c_str(), err);
    if (!p) throw RuntimeError("pcap_create " + dev + ": " + err);
    pcap_set_immediate_mode(p, 1);
    pcap_set_snaplen(p, 65535);
    if (pcap_activate(p) < 0) throw RuntimeError("pcap_activate " + dev + ": " + pcap_geterr(p));
    pcap_setnonblock(p, 1, err);
    captures_[port] = p;
  }

  // The next frame at port's peer; libpcap puts back the VLAN tag the kernel took out.
  std::optional<Frame> next_captured(unsigned port) {
    pcap_t* p = captures_.at(port);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (std::chrono::steady_clock::now() < deadline) {
      pcap_pkthdr* h = nullptr;
      const u_char* data = nullptr;
      const int n = pcap_next_ex(p, &h, &data);
      if (n == 1) return Frame(data, data + h->caplen);
      if (n < 0) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    return std::nullopt;
  }

  VethNamespace veth_;
  std::optional<EnteredNetns> entered_;
  std::string problem_;
  std::filesystem::path rendered_;
  ebpf::MapsFile maps_;
  std::optional<ebpf::LoadedProgram> program_;
  std::map<unsigned, unsigned> ifindex_;
  std::map<unsigned, pcap_t*> captures_;
};

// Input captures merged as simulate merges them: by timestamp, ties in port order.
struct TimedFrame {
  std::uint64_t ts;
  unsigned port;
  Frame bytes;
};
inline std::vector<TimedFrame> merged_inputs(const std::map<unsigned, std::filesystem::path>& inputs) {
  std::vector<TimedFrame> all;
  for (const auto& [port, file] : inputs) {
    PcapReader reader(file);
    CapturedFrame cf;
    while (reader.next(cf)) all.push_back({cf.timestamp_ns, port, Frame(cf.bytes.begin(), cf.bytes.end())});
  }
  std::stable_sort(all.begin(), all.end(), [](const TimedFrame& a, const TimedFrame& b) { return a.ts < b.ts; });
  return all;
}

}  // namespace edgep4::testing
