#pragma once
// simple_switch_grpc without a program on unused loopback ports, started and stopped through
// the process runner (its process group goes with it), ready once its gRPC port accepts.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "deploy_fakes.h"
#include "process_runner.h"
#include "tcp_probe.h"
#include "test_support.h"

namespace edgep4::testing {

class GrpcSwitch {
 public:
  explicit GrpcSwitch(const ScratchDir& work) : log_(work / "ssg.log") {
    grpc_port_ = unused_loopback_port();
    thrift_port_ = unused_loopback_port();
    sw_ = runner_.start_background({"/bin/sh", "-c",
                                    fmt::format("exec simple_switch_grpc --no-p4 --thrift-port {} -- --grpc-server-addr "
                                                "127.0.0.1:{}",
                                                thrift_port_, grpc_port_)},
                                   log_);
    ready_ = wait_for_tcp({"127.0.0.1", static_cast<std::uint16_t>(grpc_port_)}, std::chrono::seconds(60),
                          [&] { return runner_.has_exited(sw_); }, &problem_);
  }
  ~GrpcSwitch() { runner_.stop_background(sw_); }
  GrpcSwitch(const GrpcSwitch&) = delete;
  GrpcSwitch& operator=(const GrpcSwitch&) = delete;
  bool ready() const { return ready_; }
  std::string problem() const { return problem_ + "\n" + slurp(log_); }
  std::string address() const { return fmt::format("127.0.0.1:{}", grpc_port_); }
  int thrift_port() const { return thrift_port_; }

 private:
  std::filesystem::path log_;
  SystemProcessRunner runner_;
  BackgroundProcess sw_;
  int grpc_port_ = 0, thrift_port_ = 0;
  bool ready_ = false;
  std::string problem_;
};

}  // namespace edgep4::testing
