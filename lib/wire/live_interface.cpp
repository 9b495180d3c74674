#include "live_interface.h"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <cmath>
#include <optional>
#include <thread>
#include <vector>

#include "error.h"
#include "pcap_io.h"

namespace edgep4 {
namespace {

using Clock = std::chrono::steady_clock;

struct Handle {
  pcap_t* p = nullptr;
  Handle() = default;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (p) pcap_close(p);
  }
};

void open_live(Handle& h, const std::string& iface, bool capture) {
  char err[PCAP_ERRBUF_SIZE] = {0};
  h.p = pcap_create(iface.c_str(), err);
  if (!h.p) throw RuntimeError(fmt::format("interface {}: {}", iface, err));
  pcap_set_snaplen(h.p, 65535);
  pcap_set_promisc(h.p, 1);
  // Frames are handed over as they arrive, not in buffered batches: the capture is drained
  // between sends and must not lose the tail to a timeout.
  pcap_set_immediate_mode(h.p, 1);
  pcap_set_buffer_size(h.p, 64 << 20);
  const int rc = pcap_activate(h.p);
  if (rc < 0)
    throw RuntimeError(fmt::format("interface {}: {} ({})", iface, pcap_statustostr(rc), pcap_geterr(h.p)));
  if (pcap_datalink(h.p) != kLinkTypeEthernet)
    throw RuntimeError(fmt::format("interface {}: not an Ethernet interface", iface));
  if (capture) {
    // Only what the switch sends towards this host, not what the host itself sends.
    if (pcap_setdirection(h.p, PCAP_D_IN) != 0)
      throw RuntimeError(fmt::format("interface {}: cannot capture inbound only: {}", iface, pcap_geterr(h.p)));
    if (pcap_setnonblock(h.p, 1, err) != 0) throw RuntimeError(fmt::format("interface {}: {}", iface, err));
  }
}

struct Captured {
  std::uint64_t ts_ns;
  std::vector<std::uint8_t> bytes;
};

// Reads what is waiting now; returns how many frames that was.
int drain(pcap_t* p, std::vector<Captured>& into, const std::string& iface) {
  auto on_frame = [](u_char* user, const pcap_pkthdr* h, const u_char* bytes) {
    auto* out = reinterpret_cast<std::vector<Captured>*>(user);
    out->push_back({static_cast<std::uint64_t>(h->ts.tv_sec) * 1000000000ull +
                        static_cast<std::uint64_t>(h->ts.tv_usec) * 1000ull,
                    std::vector<std::uint8_t>(bytes, bytes + h->caplen)});
  };
  const int n = pcap_dispatch(p, -1, on_frame, reinterpret_cast<u_char*>(&into));
  if (n < 0) throw RuntimeError(fmt::format("capture on {}: {}", iface, pcap_geterr(p)));
  return n;
}

}  // namespace

ReplayResult replay_capture(const ReplayOptions& o) {
  if (!(o.speed >= 0) || !std::isfinite(o.speed))
    throw InputError(fmt::format("--speed = {}: expected a finite number >= 0 (0: as fast as possible)", o.speed));
  if (o.send_interface.empty()) throw InputError("--interface is required");
  if (!o.capture_interface.empty() && o.output.empty()) throw InputError("--capture needs --out FILE");
  if (o.capture_interface.empty() && !o.output.empty()) throw InputError("--out needs --capture IFACE");

  PcapReader input(o.input);
  std::optional<PcapWriter> writer;
  if (!o.output.empty()) writer.emplace(o.output, "-o");
  Handle send, capture;
  open_live(send, o.send_interface, false);
  if (!o.capture_interface.empty()) open_live(capture, o.capture_interface, true);

  ReplayResult result;
  std::vector<Captured> received;
  CapturedFrame frame;
  std::optional<std::uint64_t> first_ts;
  const auto start = Clock::now();
  Clock::time_point first_sent{}, last_sent{};
  while (input.next(frame)) {
    if (!first_ts) first_ts = frame.timestamp_ns;
    if (o.speed > 0) {
      const double offset_ns = static_cast<double>(frame.timestamp_ns - *first_ts) / o.speed;
      const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(offset_ns));
      while (Clock::now() < due) {
        if (capture.p) drain(capture.p, received, o.capture_interface);
        const auto left = due - Clock::now();
        if (left > std::chrono::microseconds(200)) std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    }
    if (pcap_inject(send.p, frame.bytes.data(), frame.bytes.size()) < 0)
      throw RuntimeError(fmt::format("sending frame {} of {} on {}: {}", result.sent + 1, input.name(),
                                     o.send_interface, pcap_geterr(send.p)));
    last_sent = Clock::now();
    if (result.sent == 0) first_sent = last_sent;
    ++result.sent;
    if (capture.p) drain(capture.p, received, o.capture_interface);
  }
  result.send_seconds = std::chrono::duration<double>(last_sent - first_sent).count();
  if (capture.p) {
    auto quiet_since = Clock::now();
    while (Clock::now() - quiet_since < o.idle) {
      if (drain(capture.p, received, o.capture_interface) > 0) quiet_since = Clock::now();
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    for (const auto& c : received) writer->write(c.ts_ns, c.bytes);
    writer->commit();
    result.captured = received.size();
  }
  return result;
}

}  // namespace edgep4
