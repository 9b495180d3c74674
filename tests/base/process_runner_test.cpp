// The process seam every deploy command goes through, and the TCP readiness probe.
#include <gtest/gtest.h>

#include <csignal>
#include <thread>

#include "deploy_fakes.h"
#include "error.h"
#include "process_runner.h"
#include "tcp_probe.h"

namespace edgep4 {
namespace {

using namespace std::chrono_literals;
using testing::LoopbackListener;
using testing::ScratchDir;

ProcessRequest cmd(std::vector<std::string> argv) {
  ProcessRequest r;
  r.argv = std::move(argv);
  return r;
}

TEST(SystemProcessRunner, CapturesStdoutStderrAndExitCode) {
  SystemProcessRunner runner;
  const auto r = runner.run(cmd({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_FALSE(r.timed_out);
  EXPECT_FALSE(r.ok());
}

TEST(SystemProcessRunner, FeedsStdinAndClosesIt) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/cat"});
  req.stdin_data = "table_add t a 1 => 2\ntable_dump t\n";
  const auto r = runner.run(req);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.out, *req.stdin_data);
}

TEST(SystemProcessRunner, LargeOutputOnBothStreamsDoesNotDeadlock) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/sh", "-c", "head -c 1000000 /dev/zero; head -c 700000 /dev/zero >&2"});
  const auto r = runner.run(req);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.out.size(), 1000000u);
  EXPECT_EQ(r.err.size(), 700000u);
}

TEST(SystemProcessRunner, ChildThatIgnoresStdinStillFinishes) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/true"});
  req.stdin_data = std::string(4 << 20, 'x');  // more than a pipe holds: the write must hit EPIPE, not kill us
  const auto r = runner.run(req);
  EXPECT_EQ(r.exit_code, 0);
}

TEST(SystemProcessRunner, TimeoutStopsTheWholeProcessGroup) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/sh", "-c", "sleep 30 & sleep 30; echo never"});
  req.timeout = 200ms;
  const auto start = std::chrono::steady_clock::now();
  const auto r = runner.run(req);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.out, "");
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

// The child is reaped once, by whoever sees it end: the exit code is the signal that ended it.
TEST(SystemProcessRunner, AChildKilledAfterItsTimeoutReportsTheSignal) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/sleep", "30"});
  req.timeout = 200ms;
  const auto r = runner.run(req);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.exit_code, 128 + SIGTERM);
  EXPECT_EQ(r.signal, SIGTERM);
  EXPECT_EQ(describe_end(r), "killed by signal 15 (SIGTERM)");
}

TEST(SystemProcessRunner, AChildThatIgnoresSigtermIsKilledAfterTheGracePeriod) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/sh", "-c", "trap '' TERM; sleep 30"});  // sleep inherits the ignored TERM
  req.timeout = 200ms;
  const auto r = runner.run(req);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.exit_code, 128 + SIGKILL);
  EXPECT_EQ(describe_end(r), "killed by signal 9 (SIGKILL)");
}

TEST(SystemProcessRunner, AChildThatExitsOnSigtermReportsItsExitCode) {
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/sh", "-c", "trap 'exit 0' TERM; sleep 30 & wait"});
  req.timeout = 200ms;
  const auto r = runner.run(req);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(describe_end(r), "exited with code 0");
}

TEST(SystemProcessRunner, MissingProgramIs127WithAMessage) {
  SystemProcessRunner runner;
  const auto r = runner.run(cmd({"/nonexistent/tool", "x"}));
  EXPECT_EQ(r.exit_code, 127);
  EXPECT_NE(r.err.find("cannot start /nonexistent/tool"), std::string::npos) << r.err;
}

TEST(SystemProcessRunner, RunsInTheRequestedDirectory) {
  ScratchDir dir;
  SystemProcessRunner runner;
  ProcessRequest req = cmd({"/bin/pwd"});
  req.cwd = dir.path();
  EXPECT_EQ(runner.run(req).out, std::filesystem::canonical(dir.path()).string() + "\n");
}

TEST(SystemProcessRunner, BackgroundProcessOutlivesTheCallAndCanBeStopped) {
  ScratchDir dir;
  SystemProcessRunner runner;
  const auto p = runner.start_background({"/bin/sh", "-c", "echo started; exec sleep 30"}, dir / "log");
  ASSERT_GT(p.pid, 0);
  for (int i = 0; i < 100 && testing::slurp(dir / "log").empty(); ++i) std::this_thread::sleep_for(50ms);
  EXPECT_FALSE(runner.has_exited(p));
  runner.stop_background(p);
  EXPECT_TRUE(runner.has_exited(p));
  EXPECT_EQ(testing::slurp(dir / "log"), "started\n");
}

TEST(DryRunProcessRunner, PrintsCommandsInOrderAndExecutesNothing) {
  ScratchDir dir;
  std::ostringstream out;
  DryRunProcessRunner runner(out);
  ProcessRequest a = cmd({"/bin/touch", (dir / "made").string()});
  ProcessRequest b = cmd({"simple_switch_CLI", "--thrift-port", "9090"});
  b.stdin_data = "table_dump t\n";
  b.stdin_label = "/r/commands.txt";
  ProcessRequest c = cmd({"nfp4build", "-o", "x y.nffw"});
  c.cwd = "/tmp/out";
  EXPECT_TRUE(runner.run(a).ok());
  EXPECT_TRUE(runner.run(b).ok());
  EXPECT_TRUE(runner.run(c).ok());
  EXPECT_FALSE(runner.executes());
  EXPECT_FALSE(std::filesystem::exists(dir / "made"));
  EXPECT_EQ(out.str(), "$ /bin/touch " + (dir / "made").string() +
                           "\n$ simple_switch_CLI --thrift-port 9090 < /r/commands.txt\n"
                           "$ cd /tmp/out && nfp4build -o 'x y.nffw'\n");
}

TEST(FormatCommand, QuotesOnlyWhatTheShellWouldSplit) {
  EXPECT_EQ(format_command({"rtecli", "-r", "10.0.0.1", "-p", "20206", "tables", "-t", "ingress::t", "add", "-m",
                            R"({"f": {"value": "1"}})"}),
            R"($ rtecli -r 10.0.0.1 -p 20206 tables -t ingress::t add -m '{"f": {"value": "1"}}')");
  EXPECT_EQ(format_command({"echo", "it's", ""}), R"($ echo 'it'\''s' '')");
}

TEST(FindExecutable, LooksInExtraDirectoriesBeforePath) {
  ScratchDir dir;
  testing::write_text(dir / "sh", "#!/bin/sh\n");
  std::filesystem::permissions(dir / "sh", std::filesystem::perms::owner_all);
  EXPECT_EQ(find_executable("sh", {dir.path()}), dir / "sh");
  EXPECT_TRUE(find_executable("sh").has_value());
  EXPECT_FALSE(find_executable("edgep4-no-such-tool", {dir.path()}).has_value());
  testing::write_text(dir / "plain", "not executable");
  EXPECT_FALSE(find_executable("plain", {dir.path()}).has_value());
}

TEST(Endpoint, ParsesHostPort) {
  EXPECT_EQ(parse_endpoint("10.0.0.2:20207", 20206, "--rte").str(), "10.0.0.2:20207");
  EXPECT_EQ(parse_endpoint("nic-host.lab:20206", 20206, "--rte").str(), "nic-host.lab:20206");
  EXPECT_EQ(parse_endpoint("[::1]:9090", 9090, "--rte").str(), "[::1]:9090");
}

TEST(Endpoint, RejectsMalformedAddressesNamingTheOption) {
  for (const char* bad : {"", ":20206", "host:", "host:0", "host:70000", "host:2x", "::1:9090", "[::1", "nic-host",
                          "[::1]", "-x:1", "host;rm -rf /:1", "a b:1", "-host:1", "host-:1", "a..b:1", "[nothost]:1"}) {
    try {
      parse_endpoint(bad, 20206, "--rte");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--rte = '" + std::string(bad) + "'", 0), 0u) << e.what();
    }
  }
}

TEST(Endpoint, MissingPortNamesTheDefault) {
  try {
    parse_endpoint("nic-host", 20206, "--rte");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--rte = 'nic-host': no port (the default is 20206) (expected HOST:PORT, e.g. 127.0.0.1:20206)");
  }
}

TEST(TcpProbe, ConnectsToAListenerAndExplainsARefusal) {
  LoopbackListener listener;
  EXPECT_EQ(tcp_connect_error({"127.0.0.1", static_cast<std::uint16_t>(listener.port())}, 1s), std::nullopt);
  const auto refused = tcp_connect_error({"127.0.0.1", static_cast<std::uint16_t>(testing::unused_loopback_port())}, 1s);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(*refused, "Connection refused");
  const auto unknown = tcp_connect_error({"no-such-host.invalid", 1}, 1s);
  ASSERT_TRUE(unknown.has_value());
  EXPECT_NE(unknown->find("cannot resolve host 'no-such-host.invalid'"), std::string::npos) << *unknown;
}

TEST(TcpProbe, WaitsUntilAListenerAppears) {
  const auto port = static_cast<std::uint16_t>(testing::unused_loopback_port());
  std::thread opener([&] {
    std::this_thread::sleep_for(300ms);
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::listen(fd, 8);
    std::this_thread::sleep_for(1500ms);
    ::close(fd);
  });
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  EXPECT_TRUE(wait_for_tcp({"127.0.0.1", port}, 5s, nullptr, &why)) << why;
  EXPECT_GE(std::chrono::steady_clock::now() - start, 250ms);
  opener.join();
}

TEST(TcpProbe, GivesUpAtTheDeadlineOrWhenTold) {
  const Endpoint nobody{"127.0.0.1", static_cast<std::uint16_t>(testing::unused_loopback_port())};
  std::string why;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(wait_for_tcp(nobody, 300ms, nullptr, &why));
  EXPECT_EQ(why, "Connection refused");
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  int asked = 0;
  EXPECT_FALSE(wait_for_tcp(nobody, 10s, [&] { return ++asked == 2; }));
  EXPECT_EQ(asked, 2);
}

}  // namespace
}  // namespace edgep4
