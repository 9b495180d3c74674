#pragma once
// A small P4Runtime client (API 1.3): one device, one controller. It becomes primary with an
// election id (arbitration on the stream channel, which stays open while the client lives:
// P4Runtime drops the role when the stream closes), pushes a pipeline, writes batches and
// reads entities. Every failure is a P4RuntimeError carrying the gRPC status and, for a
// write, each failed update's index and error, so a caller can say exactly which rule the
// switch refused.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <atomic>
#include <vector>

#include "error.h"
#include "p4/v1/p4runtime.grpc.pb.h"
#include "p4/v1/p4runtime.pb.h"

namespace edgep4::p4rt {

struct ElectionId {
  std::uint64_t high = 0, low = 1;
  bool operator==(const ElectionId&) const = default;
};

struct UpdateError {
  std::size_t index = 0;  // into the batch
  int code = 0;           // gRPC canonical code
  std::string message;
};

class P4RuntimeError : public RuntimeError {
 public:
  P4RuntimeError(const std::string& what, int code, std::vector<UpdateError> updates = {})
      : RuntimeError(what), code_(code), updates_(std::move(updates)) {}
  int code() const { return code_; }                               // gRPC status code
  const std::vector<UpdateError>& failed_updates() const { return updates_; }  // write only

 private:
  int code_;
  std::vector<UpdateError> updates_;
};

class Client {
 public:
  // Connects to `address` (HOST:PORT) within `timeout` and becomes primary for `device_id`.
  // P4RuntimeError when the server is not there, or when another controller holds a higher
  // election id (the switch then names the primary's id).
  Client(const std::string& address, std::uint64_t device_id, ElectionId election_id,
         std::chrono::milliseconds timeout = std::chrono::seconds(10));
  // A reader: no arbitration (P4Runtime lets any client Read), so it never competes with the
  // primary; write and set_pipeline are then refused by the switch.
  static std::unique_ptr<Client> reader(const std::string& address, std::uint64_t device_id,
                                        std::chrono::milliseconds timeout = std::chrono::seconds(10));
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const std::string& address() const { return address_; }
  // False once the switch told the stream that another controller is primary, or the stream
  // ended (a reader is never primary).
  bool is_primary() const { return primary_; }
  std::string api_version();  // Capabilities

  // VERIFY_AND_COMMIT of `p4info` with the target's device config (BMv2: the JSON).
  void set_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config);
  // VERIFY only: the switch checks the config and changes nothing.
  void verify_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config);
  p4::config::v1::P4Info get_p4info();

  // One batch. With ROLLBACK_ON_ERROR or DATAPLANE_ATOMIC a target that does not offer the
  // mode answers UNIMPLEMENTED before it changes anything (P4Runtime 1.3, 12.2).
  void write(const std::vector<p4::v1::Update>& updates, p4::v1::WriteRequest::Atomicity atomicity);
  std::vector<p4::v1::Entity> read(const std::vector<p4::v1::Entity>& filters);

 private:
  struct NoArbitration {};
  Client(const std::string& address, std::uint64_t device_id, NoArbitration, std::chrono::milliseconds timeout);
  void connect(std::chrono::milliseconds timeout);
  void push_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config,
                     p4::v1::SetForwardingPipelineConfigRequest::Action action);
  std::string address_;
  std::uint64_t device_id_;
  ElectionId election_id_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<p4::v1::P4Runtime::Stub> stub_;
  std::unique_ptr<grpc::ClientContext> stream_context_;
  std::unique_ptr<grpc::ClientReaderWriter<p4::v1::StreamMessageRequest, p4::v1::StreamMessageResponse>> stream_;
  std::thread reader_;  // reads stream_ until it ends
  std::atomic<bool> primary_{false};
};

// "P4Runtime <address>: <what>: <gRPC code name> (<message>)".
std::string describe_status(const std::string& address, const std::string& what, const grpc::Status& status);
std::string grpc_code_name(int code);

}  // namespace edgep4::p4rt
