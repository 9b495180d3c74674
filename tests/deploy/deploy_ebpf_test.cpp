// deploy --target ebpf without a kernel: what a dry run says it would do, and the input
// errors found before anything runs (the real load, attach, task and unload are
// tests/target/live_ebpf_test.cpp).
#include <gtest/gtest.h>

#include "test_support.h"

namespace edgep4::testing {
namespace {
namespace fs = std::filesystem;

class EbpfDeploy : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r = run_edgep4({"render", "--target", "ebpf", "--tasks", source_path("examples/tasks-operator.json").string(),
                               "--out", rendered().string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  fs::path rendered() const { return dir_.path() / "rendered"; }
  fs::path state() const { return dir_.path() / "state"; }
  ScratchDir dir_;
};

TEST_F(EbpfDeploy, DryRunNamesEveryStepAndTouchesNothing) {
  const auto r = run_edgep4({"deploy", "--target", "ebpf", "--dir", rendered().string(), "-i", "0@eth1", "-i", "1@eth2",
                             "--name", "edge1", "--state-dir", state().string(), "--dry-run"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* line : {"== deploy ", "to ebpf switch 'edge1' (tc ingress of 0@eth1, 1@eth2), dry run",
                           "$ clang -O2 -g -target bpf", "# would load ", "pin its maps and program in /sys/fs/bpf/edgep4/edge1/",
                           "# would attach it at tc ingress of eth1 (port 0)", "# would attach it at tc ingress of eth2 (port 1)",
                           "# on a failure from here on, the new program is detached again"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  EXPECT_FALSE(fs::exists(state() / "ebpf" / "edge1_0" / "current"));
}

TEST_F(EbpfDeploy, BadPortsAndOptionsAreInputErrors) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"-i", "eth1"}, "--interface = 'eth1': expected PORT@IFACE"},
      {{"-i", "0@eth1", "-i", "0@eth2"}, "port 0 is given twice"},
      {{"-i", "70000@eth1"}, "PORT 0..65535"},
      {{}, "--target ebpf needs the switch ports"},
      {{"-i", "0@no-such-if0", "-i", "1@lo"}, "no interface no-such-if0 on this host"},
      {{"-i", "0@lo"}, "port 1 is a route's out port but no -i 1@IFACE gives it an interface"},
      {{"-i", "0@eth1", "--rte", "10.0.0.1:9090"}, "--rte: not used with --target ebpf"},
      {{"-i", "0@eth1", "--name", "two words"}, "--name"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"deploy", "--target", "ebpf", "--dir", rendered().string(), "--state-dir",
                                     state().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = run_edgep4(args);
    EXPECT_EQ(r.exit_code, 2) << message << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  // A rendered directory of another target.
  const auto bmv2 = dir_.path() / "bmv2";
  ASSERT_EQ(run_edgep4({"render", "--target", "bmv2", "--tasks", source_path("examples/tasks-operator.json").string(), "--out",
                        bmv2.string()})
                .exit_code,
            0);
  const auto r = run_edgep4({"deploy", "--target", "ebpf", "--dir", bmv2.string(), "-i", "0@lo", "--state-dir", state().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing edgep4.bpf.c"), std::string::npos) << r.err;
}

TEST_F(EbpfDeploy, UnloadAndTaskWithoutADeploymentSaySo) {
  const auto u = run_edgep4({"deploy", "--target", "ebpf", "--unload", "--name", "edge9", "--state-dir", state().string()});
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_NE(u.err.find("no eBPF deployment named 'edge9'"), std::string::npos) << u.err;
  const auto t = run_edgep4({"task", "--target", "ebpf", "--tasks", source_path("examples/tasks-operator.json").string(),
                             "--name", "edge9", "--state-dir", state().string()});
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find("no deployment recorded for the ebpf switch"), std::string::npos) << t.err;
}

}  // namespace
}  // namespace edgep4::testing
