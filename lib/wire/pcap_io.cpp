#include "pcap_io.h"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <array>
#include <fstream>
#include <optional>

#include "atomic_output.h"
#include "error.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {

std::uint32_t load_ordered(const std::uint8_t* p, int bytes, bool big_endian) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint32_t{p[big_endian ? bytes - 1 - i : i]} << (8 * i);
  return v;
}

// The link type as the file states it (a LINKTYPE_* number). libpcap hands out the
// platform's DLT_* value instead, which differs for a few types: LINKTYPE_RAW (101) becomes
// DLT_RAW, 12 on Linux and 14 on OpenBSD. A report names the number that is in the file.
std::optional<std::uint32_t> stated_link_type(const fs::path& file) {
  std::array<std::uint8_t, 4096> head{};
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const auto size = static_cast<std::size_t>(in.gcount());
  auto u32 = [&](std::size_t at, bool big) { return load_ordered(head.data() + at, 4, big); };
  if (size < 24) return std::nullopt;
  // Classic pcap: magic A1B2C3D4 (us) or A1B23C4D (ns) in the writer's byte order; the
  // link type in the low 16 bits of the header's last field (the bits above are FCS flags).
  for (bool big : {false, true}) {
    const std::uint32_t magic = u32(0, big);
    if (magic == 0xA1B2C3D4u || magic == 0xA1B23C4Du) return u32(20, big) & 0xFFFFu;
  }
  // pcapng: a section header block (0A0D0D0A, byte-order magic 1A2B3C4D at offset 8), then
  // blocks of type and total length; the first interface description block (type 1) holds
  // the link type at offset 8.
  if (u32(0, false) != 0x0A0D0D0Au) return std::nullopt;
  const bool big = u32(8, false) != 0x1A2B3C4Du;
  for (std::size_t at = 0; at + 12 <= size;) {
    const std::uint32_t type = u32(at, big), length = u32(at + 4, big);
    if (type == 1) return load_ordered(head.data() + at + 8, 2, big);
    if (length < 12 || length % 4 != 0) return std::nullopt;
    at += length;
  }
  return std::nullopt;
}

}  // namespace

struct PcapReader::Impl {
  pcap_t* handle = nullptr;
  bool pcapng_checked = false;
  ~Impl() {
    if (handle) pcap_close(handle);
  }
};

PcapReader::PcapReader(const fs::path& file) : impl_(std::make_unique<Impl>()), name_(file.string()) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(fmt::format("{}: no such file", name_));
  if (fs::is_directory(file, ec)) throw InputError(fmt::format("{}: is a directory", name_));
  file_size_ = fs::file_size(file, ec);
  char err[PCAP_ERRBUF_SIZE] = {0};
  impl_->handle = pcap_open_offline_with_tstamp_precision(name_.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (!impl_->handle) throw InputError(fmt::format("{}: not a readable pcap/pcapng capture ({})", name_, err));
  const int dlt = pcap_datalink(impl_->handle);
  if (dlt != kLinkTypeEthernet) {
    const char* lname = pcap_datalink_val_to_name(dlt);
    const std::uint32_t stated = stated_link_type(file).value_or(static_cast<std::uint32_t>(dlt));
    throw InputError(fmt::format("{}: unsupported link type {} ({}); only Ethernet captures are supported", name_,
                                 stated, lname ? lname : "unknown"));
  }
}

PcapReader::~PcapReader() = default;

bool PcapReader::next(CapturedFrame& frame) {
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  int rc = pcap_next_ex(impl_->handle, &header, &data);
  if (rc == PCAP_ERROR_BREAK) return false;
  if (rc != 1) {
    const std::string why = pcap_geterr(impl_->handle);
    // libpcap refuses a pcapng interface whose link type differs from the first one's.
    if (why.find("different from the type of the first interface") != std::string::npos)
      throw InputError(fmt::format("{}: pcapng interfaces with different link types are not supported (only "
                                   "Ethernet): {} (before frame {})",
                                   name_, why, frames_ + 1));
    throw InputError(fmt::format("{}: damaged capture after frame {}: {}", name_, frames_, why));
  }
  // pcapng files can switch link type per interface; libpcap reports it per packet via
  // pcap_datalink only for the first, so re-check: a non-Ethernet interface is an error.
  if (pcap_datalink(impl_->handle) != kLinkTypeEthernet)
    throw InputError(fmt::format("{}: frame {} is on a non-Ethernet interface", name_, frames_ + 1));
  frame.timestamp_ns = static_cast<std::uint64_t>(header->ts.tv_sec) * 1000000000ull +
                       static_cast<std::uint64_t>(header->ts.tv_usec);
  frame.original_length = header->len;
  frame.bytes = std::span<const std::uint8_t>(data, header->caplen);
  ++frames_;
  bytes_ += header->caplen + 16;
  return true;
}

struct PcapWriter::Impl {
  std::optional<PendingFile> file;
  pcap_t* dead = nullptr;
  pcap_dumper_t* dumper = nullptr;
  ~Impl() {
    if (dumper) pcap_dump_close(dumper);
    if (dead) pcap_close(dead);
  }
};

PcapWriter::PcapWriter(const fs::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->file.emplace(file);
  impl_->dead = pcap_open_dead_with_tstamp_precision(kLinkTypeEthernet, 65535, PCAP_TSTAMP_PRECISION_NANO);
  if (!impl_->dead) throw RuntimeError("libpcap: cannot create a capture handle");
  impl_->dumper = pcap_dump_open(impl_->dead, impl_->file->temp_path().c_str());
  if (!impl_->dumper)
    throw InputError(fmt::format("{}: cannot create capture: {}", file.string(), pcap_geterr(impl_->dead)));
}

PcapWriter::~PcapWriter() = default;

void PcapWriter::write(std::uint64_t timestamp_ns, std::span<const std::uint8_t> frame) {
  pcap_pkthdr h{};
  h.ts.tv_sec = static_cast<time_t>(timestamp_ns / 1000000000ull);
  h.ts.tv_usec = static_cast<suseconds_t>(timestamp_ns % 1000000000ull);  // nanoseconds in a nano dumper
  h.caplen = static_cast<bpf_u_int32>(frame.size());
  h.len = h.caplen;
  pcap_dump(reinterpret_cast<u_char*>(impl_->dumper), &h, frame.data());
  ++frames_;
}

void PcapWriter::commit() {
  if (pcap_dump_flush(impl_->dumper) != 0) throw RuntimeError("capture: flush failed");
  pcap_dump_close(impl_->dumper);
  impl_->dumper = nullptr;
  impl_->file->commit();
}

}  // namespace edgep4
