#include "p4runtime_client.h"

#include <fmt/format.h>
#include <grpcpp/grpcpp.h>

#include <future>
#include <optional>

#include "google/rpc/code.pb.h"
#include "google/rpc/status.pb.h"
#include "interrupt_cleanup.h"

namespace edgep4::p4rt {

std::string grpc_code_name(int code) {
  const auto c = static_cast<google::rpc::Code>(code);
  return google::rpc::Code_IsValid(code) ? google::rpc::Code_Name(c) : fmt::format("code {}", code);
}

std::string describe_status(const std::string& address, const std::string& what, const grpc::Status& status) {
  return fmt::format("P4Runtime {}: {}: {} ({})", address, what, grpc_code_name(status.error_code()),
                     status.error_message().empty() ? "no message" : status.error_message());
}

namespace {

template <class Request>
void stamp(Request& r, std::uint64_t device_id, const ElectionId& e) {
  r.set_device_id(device_id);
  r.mutable_election_id()->set_high(e.high);
  r.mutable_election_id()->set_low(e.low);
}

std::chrono::system_clock::time_point deadline_in(std::chrono::milliseconds d) { return std::chrono::system_clock::now() + d; }

// A write's status carries a google.rpc.Status whose details are one p4.v1.Error per update
// (OK for the updates that went in), in batch order.
std::vector<UpdateError> failed_updates_of(const grpc::Status& status) {
  std::vector<UpdateError> out;
  google::rpc::Status details;
  if (status.error_details().empty() || !details.ParseFromString(status.error_details())) return out;
  for (int i = 0; i < details.details_size(); ++i) {
    p4::v1::Error e;
    if (!details.details(i).UnpackTo(&e) || e.canonical_code() == 0) continue;
    out.push_back({static_cast<std::size_t>(i), e.canonical_code(), e.message()});
  }
  return out;
}

}  // namespace

Client::Client(const std::string& address, std::uint64_t device_id, NoArbitration, std::chrono::milliseconds timeout)
    : address_(address), device_id_(device_id), election_id_{0, 0} {
  connect(timeout);
}

std::unique_ptr<Client> Client::reader(const std::string& address, std::uint64_t device_id,
                                       std::chrono::milliseconds timeout) {
  return std::unique_ptr<Client>(new Client(address, device_id, NoArbitration{}, timeout));
}

void Client::connect(std::chrono::milliseconds timeout) {
  // A failed batch reports one p4.v1.Error per update in the trailing metadata, and a Read of a
  // full pose table is one response of several MiB: gRPC's defaults (8 KiB of metadata, 4 MiB
  // messages) would cut both, so the limits are lifted as the P4Runtime spec advises.
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  args.SetInt(GRPC_ARG_MAX_METADATA_SIZE, 64 << 20);
  channel_ = grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args);
  if (!channel_->WaitForConnected(deadline_in(timeout)))
    throw P4RuntimeError(fmt::format("P4Runtime {}: no server answered within {} ms", address_, timeout.count()),
                         static_cast<int>(grpc::StatusCode::UNAVAILABLE));
  stub_ = p4::v1::P4Runtime::NewStub(channel_);
}

Client::Client(const std::string& address, std::uint64_t device_id, ElectionId election_id,
               std::chrono::milliseconds timeout)
    : address_(address), device_id_(device_id), election_id_(election_id) {
  connect(timeout);
  stream_context_ = std::make_unique<grpc::ClientContext>();
  stream_ = stub_->StreamChannel(stream_context_.get());
  p4::v1::StreamMessageRequest request;
  auto* arbitration = request.mutable_arbitration();
  arbitration->set_device_id(device_id);
  arbitration->mutable_election_id()->set_high(election_id.high);
  arbitration->mutable_election_id()->set_low(election_id.low);
  if (!stream_->Write(request))
    throw P4RuntimeError(fmt::format("P4Runtime {}: the stream channel closed before arbitration", address),
                         static_cast<int>(grpc::StatusCode::UNAVAILABLE));
  // The stream stays read for as long as the client lives: the first arbitration answer says
  // whether we are primary; a later one (a controller with a higher election id arrived) or
  // the stream's end takes the role away, which a failed write then names. A server that never
  // answers must not hang the tool, so the wait has the timeout and the stream is cancelled.
  std::promise<std::optional<p4::v1::MasterArbitrationUpdate>> first_answer;
  auto answer = first_answer.get_future();
  HandledSignalsBlocked blocked;  // the reader never takes Ctrl-C (interrupt_cleanup.h)
  reader_ = std::thread([this, promise = std::move(first_answer)]() mutable {
    p4::v1::StreamMessageResponse response;
    bool answered = false;
    while (stream_->Read(&response)) {
      if (!response.has_arbitration()) continue;  // packet-in, digests: not used
      if (!answered) {
        answered = true;
        primary_ = response.arbitration().status().code() == 0;
        promise.set_value(response.arbitration());
      } else {
        primary_ = response.arbitration().status().code() == 0;
      }
    }
    primary_ = false;
    if (!answered) promise.set_value(std::nullopt);
  });
  const auto stop_reading = [&] {
    stream_context_->TryCancel();
    reader_.join();
  };
  if (answer.wait_for(timeout) != std::future_status::ready) {
    stop_reading();
    throw P4RuntimeError(fmt::format("P4Runtime {}: no arbitration answer within {} ms", address, timeout.count()),
                         static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED));
  }
  const auto arbitration_answer = answer.get();
  if (!arbitration_answer) {
    reader_.join();
    const grpc::Status s = stream_->Finish();
    throw P4RuntimeError(describe_status(address, "arbitration", s), s.error_code());
  }
  const auto& a = *arbitration_answer;
  if (a.status().code() != 0) {
    stop_reading();
    stream_->Finish();
    stream_.reset();
    // Not an error of the request: the role is taken. PERMISSION_DENIED is what a write of a
    // non-primary gets, so callers see one code for "not primary".
    throw P4RuntimeError(
        fmt::format("P4Runtime {}: not primary for device {} with election id {}:{}: the primary holds {}:{} ({}: {})",
                    address, device_id, election_id.high, election_id.low, a.election_id().high(),
                    a.election_id().low(), grpc_code_name(a.status().code()), a.status().message()),
        static_cast<int>(grpc::StatusCode::PERMISSION_DENIED));
  }
}

Client::~Client() {
  if (stream_) {
    stream_->WritesDone();
    stream_context_->TryCancel();
    if (reader_.joinable()) reader_.join();
    stream_->Finish();
  }
}

std::string Client::api_version() {
  grpc::ClientContext context;
  context.set_deadline(deadline_in(std::chrono::seconds(10)));
  p4::v1::CapabilitiesRequest request;
  p4::v1::CapabilitiesResponse response;
  const grpc::Status s = stub_->Capabilities(&context, request, &response);
  if (!s.ok()) throw P4RuntimeError(describe_status(address_, "Capabilities", s), s.error_code());
  return response.p4runtime_api_version();
}

void Client::set_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config) {
  push_pipeline(p4info, device_config, p4::v1::SetForwardingPipelineConfigRequest::VERIFY_AND_COMMIT);
}

void Client::verify_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config) {
  push_pipeline(p4info, device_config, p4::v1::SetForwardingPipelineConfigRequest::VERIFY);
}

void Client::push_pipeline(const p4::config::v1::P4Info& p4info, const std::string& device_config,
                           p4::v1::SetForwardingPipelineConfigRequest::Action action) {
  grpc::ClientContext context;
  context.set_deadline(deadline_in(std::chrono::seconds(60)));
  p4::v1::SetForwardingPipelineConfigRequest request;
  stamp(request, device_id_, election_id_);
  request.set_action(action);
  *request.mutable_config()->mutable_p4info() = p4info;
  request.mutable_config()->set_p4_device_config(device_config);
  p4::v1::SetForwardingPipelineConfigResponse response;
  const grpc::Status s = stub_->SetForwardingPipelineConfig(&context, request, &response);
  if (!s.ok())
    throw P4RuntimeError(describe_status(address_,
                                         fmt::format("SetForwardingPipelineConfig {}",
                                                     p4::v1::SetForwardingPipelineConfigRequest::Action_Name(action)),
                                         s),
                         s.error_code());
}

p4::config::v1::P4Info Client::get_p4info() {
  grpc::ClientContext context;
  context.set_deadline(deadline_in(std::chrono::seconds(30)));
  p4::v1::GetForwardingPipelineConfigRequest request;
  request.set_device_id(device_id_);
  request.set_response_type(p4::v1::GetForwardingPipelineConfigRequest::P4INFO_AND_COOKIE);
  p4::v1::GetForwardingPipelineConfigResponse response;
  const grpc::Status s = stub_->GetForwardingPipelineConfig(&context, request, &response);
  if (!s.ok()) throw P4RuntimeError(describe_status(address_, "GetForwardingPipelineConfig", s), s.error_code());
  return response.config().p4info();
}

void Client::write(const std::vector<p4::v1::Update>& updates, p4::v1::WriteRequest::Atomicity atomicity) {
  if (updates.empty()) return;
  grpc::ClientContext context;
  context.set_deadline(deadline_in(std::chrono::seconds(120)));
  p4::v1::WriteRequest request;
  stamp(request, device_id_, election_id_);
  request.set_atomicity(atomicity);
  for (const auto& u : updates) *request.add_updates() = u;
  p4::v1::WriteResponse response;
  const grpc::Status s = stub_->Write(&context, request, &response);
  if (s.ok()) return;
  std::vector<UpdateError> failed = failed_updates_of(s);
  std::string what = describe_status(address_, fmt::format("Write of {} updates", updates.size()), s);
  for (std::size_t i = 0; i < failed.size() && i < 5; ++i)
    what += fmt::format("; update {}: {} ({})", failed[i].index, grpc_code_name(failed[i].code), failed[i].message);
  if (failed.size() > 5) what += fmt::format("; {} more failed updates", failed.size() - 5);
  if (stream_ && !primary_)
    what += fmt::format("; this controller (election id {}:{}) is no longer primary: another controller took the "
                        "role, or the stream closed",
                        election_id_.high, election_id_.low);
  throw P4RuntimeError(what, s.error_code(), std::move(failed));
}

std::vector<p4::v1::Entity> Client::read(const std::vector<p4::v1::Entity>& filters) {
  grpc::ClientContext context;
  context.set_deadline(deadline_in(std::chrono::seconds(60)));
  p4::v1::ReadRequest request;
  request.set_device_id(device_id_);
  for (const auto& f : filters) *request.add_entities() = f;
  auto reader = stub_->Read(&context, request);
  std::vector<p4::v1::Entity> out;
  p4::v1::ReadResponse response;
  while (reader->Read(&response))
    for (const auto& e : response.entities()) out.push_back(e);
  const grpc::Status s = reader->Finish();
  if (!s.ok()) throw P4RuntimeError(describe_status(address_, "Read", s), s.error_code());
  return out;
}

}  // namespace edgep4::p4rt
