#pragma once
// The one way EdgeP4 writes a file. The path is classified first (output_target.h); bytes
// are buffered and every write, the fsync and the close are checked, so a full disk or a
// vanished device is an error (exit 1), never a short file reported as written. A replaced
// file is staged under a hidden sibling name, fsynced, renamed over the target and its
// directory fsynced: after commit() it is whole and durable; before, the target is
// untouched, and the staged file is removed on an exception or an interrupt.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "interrupt_cleanup.h"
#include "output_target.h"
#include "write_behind.h"

namespace edgep4 {

class OutputFile {
 public:
  // `option` names the flag in messages ("-o", "--csv"); empty for files the tool names.
  // `shown_as` replaces `path` in messages (a file staged inside an output directory is
  // reported under the name it will have, not the hidden staging name).
  explicit OutputFile(const std::filesystem::path& path, std::string option = "",
                      const std::optional<std::filesystem::path>& shown_as = std::nullopt);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();  // without commit(): the staged file is removed, the target untouched

  void write(std::string_view bytes);
  void write(std::span<const std::uint8_t> bytes) {
    write(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  }
  // Everything that can fail for lack of space or a broken device: the last bytes, fsync,
  // close. A command with several outputs prepares all of them before it commits any, so
  // a full disk leaves every old file in place, not some replaced and some not.
  void prepare();
  void commit();  // prepare() if not done, then the rename

  const std::filesystem::path& path() const { return target_.requested; }
  std::uint64_t bytes_written() const { return written_; }

  // Hashes the bytes as they are written (SHA-256) and hands the hex digest to `committed`
  // when commit() has put the file in place: an output directory's manifest records the
  // digest of every file, and reading each file back for it cost a second pass over
  // everything written. Before the first write.
  void on_commit_digest(std::function<void(std::string hex_digest)> committed);

 private:
  static constexpr std::size_t kBufferBytes = 1 << 18;
  void flush();
  [[noreturn]] void fail(const std::string& what, int error) const;

  OutputTarget target_;
  std::string option_;
  std::filesystem::path staged_;
  std::optional<InterruptCleanup> cleanup_;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t written_ = 0;
  std::optional<WriteBehind> writer_;  // made at the first flush
  std::function<void(std::string)> digest_committed_;
  bool prepared_ = false;
  bool committed_ = false;
};

// Prepares every file, then commits them in order.
void commit_together(std::initializer_list<OutputFile*> files);

// The whole of `content` to `path` ("-" is standard output).
void write_output_file(const std::filesystem::path& path, std::string_view content, const std::string& option = "");

// fsync of a directory, so a rename in it survives a power cut. Filesystems that cannot
// sync directories (EINVAL) are accepted.
void sync_directory(const std::filesystem::path& dir);

// A hidden sibling name for staging `final_path`, unique in this process.
std::filesystem::path staging_name(const std::filesystem::path& final_path);

}  // namespace edgep4
