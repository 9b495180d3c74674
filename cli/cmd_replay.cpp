// edgep4 replay: a capture into a live interface at its own pace, and what comes out of
// another interface into a capture (testing a switch on veth pairs or a testbed).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "option_checks.h"
#include "path_roles.h"
#include "live_interface.h"

namespace edgep4::cli {

void add_replay(CLI::App& app, Runner& run) {
  struct Options {
    std::string input, interface, capture, out;
    double speed = 1.0;
    long idle_ms = 500;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("replay", "Send a capture into an interface at its own pace and capture the output");
  cmd->add_option("--in", o->input, "capture to send (pcap/pcapng, Ethernet)")->required();
  cmd->add_option("-i,--interface", o->interface, "interface to send on")->required();
  cmd->add_option("--capture", o->capture, "interface to capture the switch's output on");
  cmd->add_option("-o,--out", o->out, "capture file of what arrived on --capture");
  cmd->add_option("--speed", o->speed, "pace relative to the capture's (0: as fast as possible)")
      ->check(number_in(0, 1000, "0 .. 1000"))
      ->capture_default_str();
  cmd->add_option("--idle-ms", o->idle_ms, "after the last frame, stop capturing once nothing arrived for this long")
      ->capture_default_str()
      ->check(CLI::Range(1L, 600000L));
  set_example(cmd, "edgep4 replay --in grip.pcap -i h0 --capture h1 -o arrived.pcap");
  cmd->callback([o, &run] {
    run = [o] {
      ReplayOptions r;
      r.input = o->input;
      r.send_interface = o->interface;
      r.capture_interface = o->capture;
      r.output = o->out;
      r.speed = o->speed;
      r.idle = std::chrono::milliseconds(o->idle_ms);
      PathRoles().input(o->input, "--in").output_file(o->out, "-o").check();
      const ReplayResult result = replay_capture(r);
      std::cout << fmt::format("sent {} frames on {} in {:.3f} s", result.sent, o->interface, result.send_seconds);
      if (!o->capture.empty()) std::cout << fmt::format("; captured {} frames on {} into {}", result.captured, o->capture, o->out);
      std::cout << "\n";
      return 0;
    };
  });
}

}  // namespace edgep4::cli
