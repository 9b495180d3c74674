#include "pcap_io.h"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <optional>

#include "error.h"
#include "output_file.h"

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
  // Classic pcap in a regular file: record lengths are checked against the file offsets,
  // because libpcap silently cuts a record longer than the file's snaplen to the snaplen
  // (and the rest of the frame would then be read as damaged EdgeP4 data).
  std::FILE* classic_file = nullptr;
  std::uint32_t snaplen = 0;
  ~Impl() {
    if (handle) pcap_close(handle);
  }
};

namespace {
bool is_classic_pcap(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;
  std::array<std::uint8_t, 4> magic{};
  std::ifstream in(file, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(magic.data()), magic.size())) return false;
  for (bool big : {false, true}) {
    const std::uint32_t m = load_ordered(magic.data(), 4, big);
    if (m == 0xA1B2C3D4u || m == 0xA1B23C4Du) return true;
  }
  return false;
}
}  // namespace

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
  if (is_classic_pcap(file)) {
    impl_->classic_file = pcap_file(impl_->handle);
    impl_->snaplen = static_cast<std::uint32_t>(pcap_snapshot(impl_->handle));
  }
}

PcapReader::~PcapReader() = default;

bool PcapReader::next(CapturedFrame& frame) {
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  const long before = impl_->classic_file ? std::ftell(impl_->classic_file) : -1;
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
  if (before >= 0) {
    const long after = std::ftell(impl_->classic_file);
    const long stored = after - before - 16;  // the record's bytes in the file, past its 16-byte header
    if (after >= 0 && stored > static_cast<long>(header->caplen))
      throw InputError(fmt::format("{}: frame {}: record of {} bytes is longer than the file's snaplen {}: the "
                                   "capture is damaged",
                                   name_, frames_ + 1, stored, impl_->snaplen));
  }
  frame.timestamp_ns = static_cast<std::uint64_t>(header->ts.tv_sec) * 1000000000ull +
                       static_cast<std::uint64_t>(header->ts.tv_usec);
  frame.original_length = header->len;
  frame.bytes = std::span<const std::uint8_t>(data, header->caplen);
  ++frames_;
  bytes_ += header->caplen + 16;
  return true;
}

struct PcapWriter::Impl {
  std::unique_ptr<OutputFile> file;
};

namespace {
// pcap file format with nanosecond timestamps (magic a1b23c4d), written little-endian so
// the same input gives the same bytes on every host.
constexpr std::uint32_t kPcapNanosecondMagic = 0xa1b23c4d;
constexpr std::uint32_t kPcapSnaplen = 65535;

void put_le32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_le16(std::string& out, std::uint16_t v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>(v >> 8));
}

void write_file_header(OutputFile& file) {
  std::string h;
  put_le32(h, kPcapNanosecondMagic);
  put_le16(h, 2);  // version 2.4
  put_le16(h, 4);
  put_le32(h, 0);  // thiszone
  put_le32(h, 0);  // sigfigs
  put_le32(h, kPcapSnaplen);
  put_le32(h, kLinkTypeEthernet);
  file.write(h);
}
}  // namespace

PcapWriter::PcapWriter(const fs::path& file, const std::string& option)
    : PcapWriter(std::make_unique<OutputFile>(file, option)) {}

PcapWriter::PcapWriter(std::unique_ptr<OutputFile> file) : impl_(std::make_unique<Impl>()) {
  impl_->file = std::move(file);
  write_file_header(*impl_->file);
}

PcapWriter::~PcapWriter() = default;

void PcapWriter::write(std::uint64_t timestamp_ns, std::span<const std::uint8_t> frame) {
  if (frame.size() > kPcapSnaplen)
    throw RuntimeError(fmt::format("{}: frame of {} bytes exceeds the capture's snaplen {}",
                                   impl_->file->path().string(), frame.size(), kPcapSnaplen));
  std::string h;
  put_le32(h, static_cast<std::uint32_t>(timestamp_ns / 1000000000ull));
  put_le32(h, static_cast<std::uint32_t>(timestamp_ns % 1000000000ull));
  put_le32(h, static_cast<std::uint32_t>(frame.size()));
  put_le32(h, static_cast<std::uint32_t>(frame.size()));
  impl_->file->write(h);
  impl_->file->write(frame);
  ++frames_;
}

OutputFile& PcapWriter::file() { return *impl_->file; }

void PcapWriter::commit() { impl_->file->commit(); }

}  // namespace edgep4
