#pragma once
// Capture files in and out. Readers open with nanosecond precision (libpcap scales
// microsecond files up), so every tool sees one time base.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace edgep4 {

struct CapturedFrame {
  std::uint64_t timestamp_ns = 0;
  std::uint32_t original_length = 0;  // length on the wire; bytes may be shorter (snaplen)
  std::span<const std::uint8_t> bytes;  // valid until the next call to next()
};

// The input seam: tools read frames through this, tests can feed frames from memory.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Returns false at the end of input. Throws InputError on a damaged file.
  virtual bool next(CapturedFrame& frame) = 0;
  virtual const std::string& name() const = 0;
  virtual std::uint64_t size_bytes() const { return 0; }  // for progress; 0 when unknown
};

inline constexpr int kLinkTypeEthernet = 1;  // DLT_EN10MB

class PcapReader : public FrameSource {
 public:
  // Throws InputError for a missing file, a non-capture, or a link type other than Ethernet
  // (for pcapng with several interfaces: any interface that is not Ethernet).
  // `libpcap` reads a classic pcap file through libpcap as well, for the tests that compare
  // the two readers: libpcap cuts a record longer than the snaplen without a word, which the
  // automatic reader refuses.
  enum class Backend { automatic, libpcap };
  explicit PcapReader(const std::filesystem::path& file, Backend backend = Backend::automatic);
  ~PcapReader() override;
  bool next(CapturedFrame& frame) override;
  const std::string& name() const override { return name_; }
  std::uint64_t frames_read() const { return frames_; }
  std::uint64_t bytes_read() const { return bytes_; }
  std::uint64_t file_size() const { return file_size_; }
  std::uint64_t size_bytes() const override { return file_size_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string name_;
  std::uint64_t frames_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t file_size_ = 0;
};

class OutputFile;

// Writes an Ethernet pcap with nanosecond timestamps through an OutputFile: the capture
// appears at its path only on commit(), and a failed write is an error, not a short file.
// The format is written here rather than by libpcap's dumper because the dumper's stdio
// stream hides write errors and cannot write through an OutputFile.
class PcapWriter {
 public:
  explicit PcapWriter(const std::filesystem::path& file, const std::string& option = "");
  explicit PcapWriter(std::unique_ptr<OutputFile> file);
  ~PcapWriter();
  void write(std::uint64_t timestamp_ns, std::span<const std::uint8_t> frame);
  OutputFile& file();  // to prepare() it together with other outputs
  void commit();
  std::uint64_t frames_written() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t frames_ = 0;
};

}  // namespace edgep4
