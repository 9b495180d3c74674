#include "pcap_io.h"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <cstdio>
#include <optional>

#include "error.h"
#include "output_file.h"

namespace edgep4 {
namespace fs = std::filesystem;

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
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) return false;
  unsigned char m[4] = {0, 0, 0, 0};
  const bool read = std::fread(m, 1, 4, f) == 4;
  std::fclose(f);
  if (!read) return false;
  const std::uint32_t le = m[0] | (m[1] << 8) | (m[2] << 16) | (static_cast<std::uint32_t>(m[3]) << 24);
  const std::uint32_t be = m[3] | (m[2] << 8) | (m[1] << 16) | (static_cast<std::uint32_t>(m[0]) << 24);
  for (std::uint32_t magic : {0xa1b2c3d4u, 0xa1b23c4du})
    if (le == magic || be == magic) return true;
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
  int link = pcap_datalink(impl_->handle);
  if (link != kLinkTypeEthernet) {
    const char* lname = pcap_datalink_val_to_name(link);
    throw InputError(fmt::format("{}: unsupported link type {} ({}); only Ethernet captures are supported", name_,
                                 link, lname ? lname : "unknown"));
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

void PcapWriter::commit() { impl_->file->commit(); }

}  // namespace edgep4
