#pragma once
// A P4Runtime server in the test process that passes every call to a real switch, except that
// it can be told to corrupt one update of the next CONTINUE_ON_ERROR Write batch with at least
// N INSERTs (its table id set to one the P4Info lacks), so the real switch rejects exactly that rule, the
// way a full table or a target limit would. The proxy stands where a switch would; the
// rejection is the switch's own.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "p4/v1/p4runtime.grpc.pb.h"

namespace edgep4::testing {

class RejectingProxy final : public p4::v1::P4Runtime::Service {
 public:
  explicit RejectingProxy(const std::string& upstream) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    args.SetMaxSendMessageSize(-1);
    args.SetInt(GRPC_ARG_MAX_METADATA_SIZE, 64 << 20);
    stub_ = p4::v1::P4Runtime::NewStub(grpc::CreateCustomChannel(upstream, grpc::InsecureChannelCredentials(), args));
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.SetMaxReceiveMessageSize(-1);
    builder.SetMaxSendMessageSize(-1);
    builder.RegisterService(this);
    server_ = builder.BuildAndStart();
  }
  ~RejectingProxy() override { server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2)); }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  // The next Write with at least `inserts` INSERT updates has its last INSERT rejected.
  void reject_in_next_batch_of(int inserts) { reject_at_ = inserts; }
  int rejected() const { return rejected_; }

  grpc::Status Write(grpc::ServerContext*, const p4::v1::WriteRequest* request, p4::v1::WriteResponse* response) override {
    p4::v1::WriteRequest forwarded = *request;
    int inserts = 0, last = -1;
    for (int i = 0; i < forwarded.updates_size(); ++i)
      if (forwarded.updates(i).type() == p4::v1::Update::INSERT) ++inserts, last = i;
    // Only a batch the switch evaluates update by update: an atomic mode it does not offer is
    // refused as a whole, and the retry in CONTINUE_ON_ERROR is the batch to spoil.
    int want = reject_at_.load();
    if (forwarded.atomicity() == p4::v1::WriteRequest::CONTINUE_ON_ERROR && want > 0 && inserts >= want &&
        reject_at_.compare_exchange_strong(want, 0)) {
      forwarded.mutable_updates(last)->mutable_entity()->mutable_table_entry()->set_table_id(0x02ffffff);
      ++rejected_;
    }
    grpc::ClientContext context;
    return stub_->Write(&context, forwarded, response);
  }
  grpc::Status Read(grpc::ServerContext*, const p4::v1::ReadRequest* request,
                    grpc::ServerWriter<p4::v1::ReadResponse>* writer) override {
    grpc::ClientContext context;
    auto reader = stub_->Read(&context, *request);
    p4::v1::ReadResponse r;
    while (reader->Read(&r)) writer->Write(r);
    return reader->Finish();
  }
  grpc::Status SetForwardingPipelineConfig(grpc::ServerContext*, const p4::v1::SetForwardingPipelineConfigRequest* q,
                                           p4::v1::SetForwardingPipelineConfigResponse* r) override {
    grpc::ClientContext context;
    return stub_->SetForwardingPipelineConfig(&context, *q, r);
  }
  grpc::Status GetForwardingPipelineConfig(grpc::ServerContext*, const p4::v1::GetForwardingPipelineConfigRequest* q,
                                           p4::v1::GetForwardingPipelineConfigResponse* r) override {
    grpc::ClientContext context;
    return stub_->GetForwardingPipelineConfig(&context, *q, r);
  }
  grpc::Status Capabilities(grpc::ServerContext*, const p4::v1::CapabilitiesRequest* q,
                            p4::v1::CapabilitiesResponse* r) override {
    grpc::ClientContext context;
    return stub_->Capabilities(&context, *q, r);
  }
  // Arbitration passes through: the switch decides who is primary.
  grpc::Status StreamChannel(
      grpc::ServerContext* server_context,
      grpc::ServerReaderWriter<p4::v1::StreamMessageResponse, p4::v1::StreamMessageRequest>* stream) override {
    grpc::ClientContext context;
    auto upstream = stub_->StreamChannel(&context);
    std::thread down([&] {
      p4::v1::StreamMessageResponse r;
      while (upstream->Read(&r))
        if (!stream->Write(r)) break;
    });
    p4::v1::StreamMessageRequest q;
    while (!server_context->IsCancelled() && stream->Read(&q))
      if (!upstream->Write(q)) break;
    upstream->WritesDone();
    context.TryCancel();
    down.join();
    // The switch's verdict on the stream (a refused arbitration, say) reaches the client.
    const grpc::Status status = upstream->Finish();
    return status.error_code() == grpc::StatusCode::CANCELLED ? grpc::Status::OK : status;
  }

 private:
  std::unique_ptr<p4::v1::P4Runtime::Stub> stub_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<int> reject_at_{0};
  std::atomic<int> rejected_{0};
};

}  // namespace edgep4::testing
