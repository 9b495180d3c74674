#include "pcap_io.h"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <vector>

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

// What a classic pcap file's magic says of its record times (A1B2C3D4: microseconds,
// A1B23C4D: nanoseconds, in the writer's byte order); nullopt for anything else.
enum class RecordTimes { microseconds, nanoseconds };
std::optional<RecordTimes> classic_pcap_times(const std::uint8_t* magic) {
  for (bool big : {false, true}) {
    const std::uint32_t m = load_ordered(magic, 4, big);
    if (m == 0xA1B2C3D4u) return RecordTimes::microseconds;
    if (m == 0xA1B23C4Du) return RecordTimes::nanoseconds;
  }
  return std::nullopt;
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
  if (classic_pcap_times(head.data())) {
    const std::uint32_t little = u32(0, false);
    return u32(20, little != 0xA1B2C3D4u && little != 0xA1B23C4Du) & 0xFFFFu;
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

namespace {

// The magic of a regular file; nullopt for anything else (a pipe cannot be read twice).
std::optional<RecordTimes> classic_pcap_file(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  std::array<std::uint8_t, 4> magic{};
  std::ifstream in(file, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(magic.data()), magic.size())) return std::nullopt;
  return classic_pcap_times(magic.data());
}

}  // namespace

// The records of a classic pcap file, read in large blocks from its file descriptor.
// libpcap reads each record with two stdio calls and silently cuts a record longer than the
// snaplen; learning the stored length from it cost two lseek calls per frame, which on a VM
// was most of analyze's time. This reader sees every record's stored length and costs one
// read() per megabyte. libpcap still opens the file (its header, version and link type are
// checked there) and still reads pcapng and pipes. The errors are libpcap's, word for word,
// so a damaged file is reported the same whichever reader met it (tests/wire/pcap_reader_test.cpp).
// Not in the anonymous namespace: PcapReader::Impl holds one.
class ClassicRecords {
 public:
  // Reads start at 64 KiB and double up to 1 MiB: analyze opens every capture first and
  // looks at the first frames of each, so many small captures must not cost 1 MiB each.
  static constexpr std::size_t kFirstRead = 1 << 16, kBlock = 1 << 20;
  static constexpr std::uint32_t kHeaderBytes = 16;
  // libpcap's largest record for Ethernet (MAXIMUM_SNAPLEN); a larger one is damage.
  static constexpr std::uint32_t kLargestRecord = 262144;

  // `times`: what the magic says; the reader scales microseconds up, as
  // pcap_open_offline_with_tstamp_precision(NANO) does.
  ClassicRecords(const fs::path& file, pcap_t* opened, RecordTimes times)
      : microseconds_(times == RecordTimes::microseconds) {
    swapped_ = pcap_is_swapped(opened) == 1;
    snapshot_ = static_cast<std::uint32_t>(pcap_snapshot(opened));
    // Files before version 2.3 wrote caplen and len the other way round (libpcap's
    // lengths_swapped); 2.3 may have either.
    const int major = pcap_major_version(opened), minor = pcap_minor_version(opened);
    lengths_ = major == 543 || (major == 2 && minor < 3) ? Lengths::swapped
               : major == 2 && minor == 3                ? Lengths::maybe_swapped
                                                         : Lengths::in_order;
    fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(fmt::format("{}: cannot open: {}", file.string(), std::strerror(errno)));
    if (::lseek(fd_, 24, SEEK_SET) != 24) {
      ::close(fd_);
      throw InputError(fmt::format("{}: cannot read past the file header: {}", file.string(), std::strerror(errno)));
    }
  }
  ~ClassicRecords() { ::close(fd_); }
  ClassicRecords(const ClassicRecords&) = delete;
  ClassicRecords& operator=(const ClassicRecords&) = delete;

  std::uint32_t snapshot() const { return snapshot_; }

  struct Record {
    std::uint64_t timestamp_ns;
    std::uint32_t caplen, len;
    const std::uint8_t* data;
  };
  enum class Outcome { record, end, damaged, longer_than_snaplen };

  // `why` gets libpcap's words for a damaged record.
  Outcome next(Record& r, std::string& why) {
    if (available(kHeaderBytes) < kHeaderBytes) {
      if (end_ == pos_) {
        buffer_.reset();  // the file is done; its frames are, too
        capacity_ = pos_ = end_ = 0;
        return Outcome::end;
      }
      why = fmt::format("truncated dump file; tried to read {} header bytes, only got {}", kHeaderBytes, end_ - pos_);
      return Outcome::damaged;
    }
    const std::uint8_t* h = buffer_.get() + pos_;
    auto u32 = [&](int at) { return load_ordered(h + at, 4, swapped_); };
    // Both unsigned, as the format defines them. (libpcap 1.10 sign-extends the seconds of
    // a file in this host's byte order only, which made a time past 2038 negative.)
    const std::uint64_t seconds = u32(0);
    std::uint64_t fraction = u32(4);
    if (microseconds_) fraction *= 1000;
    std::uint32_t caplen = u32(8), len = u32(12);
    if (lengths_ == Lengths::swapped || (lengths_ == Lengths::maybe_swapped && caplen > len)) std::swap(caplen, len);
    if (caplen > kLargestRecord) {
      why = caplen > snapshot_
                ? fmt::format("invalid packet capture length {}, bigger than snaplen of {}", caplen, snapshot_)
                : fmt::format("invalid packet capture length {}, bigger than maximum of {}", caplen, kLargestRecord);
      return Outcome::damaged;
    }
    pos_ += kHeaderBytes;
    const std::size_t have = available(caplen);
    if (have < caplen) {
      // libpcap reads the snaplen's worth of a longer record first, and says so when even that is short.
      const bool cut_short = caplen > snapshot_ && have < snapshot_;
      why = fmt::format("truncated dump file; tried to read {} captured bytes, only got {}",
                        cut_short ? snapshot_ : caplen, have);
      return Outcome::damaged;
    }
    r.timestamp_ns = seconds * 1000000000ull + fraction;
    r.caplen = caplen;
    r.len = len;
    r.data = buffer_.get() + pos_;
    pos_ += caplen;
    return caplen > snapshot_ ? Outcome::longer_than_snaplen : Outcome::record;
  }

 private:
  enum class Lengths { in_order, swapped, maybe_swapped };

  // Makes `wanted` bytes contiguous at pos_ (fewer only at the end of the file); returns how
  // many there are.
  std::size_t available(std::size_t wanted) {
    if (end_ - pos_ >= wanted || eof_) return end_ - pos_;
    const std::size_t tail = end_ - pos_;
    if (tail + wanted > capacity_ || capacity_ < kBlock) {
      // Grow (uninitialised: read() fills it) while reads are small, and always where a
      // record would not fit.
      const std::size_t capacity = std::max({capacity_ ? std::min(2 * capacity_, kBlock) : kFirstRead, tail + wanted});
      auto bigger = std::make_unique_for_overwrite<std::uint8_t[]>(capacity);
      if (tail) std::memcpy(bigger.get(), buffer_.get() + pos_, tail);
      buffer_ = std::move(bigger);
      capacity_ = capacity;
    } else if (tail) {
      std::memmove(buffer_.get(), buffer_.get() + pos_, tail);
    }
    end_ = tail;
    pos_ = 0;
    while (end_ < wanted && !eof_) {
      const ssize_t n = ::read(fd_, buffer_.get() + end_, capacity_ - end_);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw InputError(fmt::format("error reading dump file: {}", std::strerror(errno)));
      if (n == 0) eof_ = true;
      end_ += static_cast<std::size_t>(n);
    }
    return std::min(end_ - pos_, wanted);
  }

  int fd_ = -1;
  std::unique_ptr<std::uint8_t[]> buffer_;
  std::size_t capacity_ = 0, pos_ = 0, end_ = 0;
  bool eof_ = false;
  bool swapped_ = false, microseconds_ = false;
  Lengths lengths_ = Lengths::in_order;
  std::uint32_t snapshot_ = 0;
};


struct PcapReader::Impl {
  pcap_t* handle = nullptr;  // pcapng, pipes and the modified pcap format
  std::unique_ptr<ClassicRecords> classic;
  ~Impl() {
    if (handle) pcap_close(handle);
  }
};

PcapReader::PcapReader(const fs::path& file, Backend backend)
    : impl_(std::make_unique<Impl>()), name_(file.string()) {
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
  if (const auto times = classic_pcap_file(file); times && backend == Backend::automatic) {
    impl_->classic = std::make_unique<ClassicRecords>(file, impl_->handle, *times);
    pcap_close(impl_->handle);
    impl_->handle = nullptr;
  }
}

PcapReader::~PcapReader() = default;

bool PcapReader::next(CapturedFrame& frame) {
  if (impl_->classic) {
    ClassicRecords::Record r{};
    std::string why;
    ClassicRecords::Outcome outcome;
    try {
      outcome = impl_->classic->next(r, why);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: damaged capture after frame {}: {}", name_, frames_, e.what()));
    }
    switch (outcome) {
      case ClassicRecords::Outcome::end:
        return false;
      case ClassicRecords::Outcome::damaged:
        throw InputError(fmt::format("{}: damaged capture after frame {}: {}", name_, frames_, why));
      case ClassicRecords::Outcome::longer_than_snaplen:
        throw InputError(fmt::format("{}: frame {}: record of {} bytes is longer than the file's snaplen {}: the "
                                     "capture is damaged",
                                     name_, frames_ + 1, r.caplen, impl_->classic->snapshot()));
      case ClassicRecords::Outcome::record:
        break;
    }
    frame.timestamp_ns = r.timestamp_ns;
    frame.original_length = r.len;
    frame.bytes = std::span<const std::uint8_t>(r.data, r.caplen);
    ++frames_;
    bytes_ += r.caplen + 16;
    return true;
  }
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
  std::unique_ptr<OutputFile> file;
};

namespace {
// pcap file format with nanosecond timestamps (magic a1b23c4d), written little-endian so
// the same input gives the same bytes on every host.
constexpr std::uint32_t kPcapNanosecondMagic = 0xa1b23c4d;
constexpr std::uint32_t kPcapSnaplen = 65535;

// Little-endian fields into `at`; returns the next position.
std::uint8_t* put_le(std::uint8_t* at, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) *at++ = static_cast<std::uint8_t>(v >> (8 * i));
  return at;
}

void write_file_header(OutputFile& file) {
  std::array<std::uint8_t, 24> h{};
  std::uint8_t* at = put_le(h.data(), kPcapNanosecondMagic, 4);
  at = put_le(at, 2, 2);  // version 2.4
  at = put_le(at, 4, 2);
  at = put_le(at, 0, 4);  // thiszone
  at = put_le(at, 0, 4);  // sigfigs
  at = put_le(at, kPcapSnaplen, 4);
  put_le(at, kLinkTypeEthernet, 4);
  file.write(std::span<const std::uint8_t>(h));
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
  // On the stack: a per-frame std::string of 16 bytes is one allocation per frame.
  std::array<std::uint8_t, 16> h{};
  std::uint8_t* at = put_le(h.data(), static_cast<std::uint32_t>(timestamp_ns / 1000000000ull), 4);
  at = put_le(at, static_cast<std::uint32_t>(timestamp_ns % 1000000000ull), 4);
  at = put_le(at, static_cast<std::uint32_t>(frame.size()), 4);  // caplen
  put_le(at, static_cast<std::uint32_t>(frame.size()), 4);        // len
  impl_->file->write(std::span<const std::uint8_t>(h));
  impl_->file->write(frame);
  ++frames_;
}

OutputFile& PcapWriter::file() { return *impl_->file; }

void PcapWriter::commit() { impl_->file->commit(); }

}  // namespace edgep4
