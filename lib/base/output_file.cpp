#include "output_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "error.h"

namespace edgep4 {
namespace fs = std::filesystem;

namespace {
fs::path parent_of(const fs::path& p) {
  fs::path dir = p.parent_path();
  return dir.empty() ? fs::path(".") : dir;
}
}  // namespace

fs::path staging_name(const fs::path& final_path) {
  static std::atomic<unsigned> counter{0};
  // A name may use all 255 bytes a directory entry allows; the staging name keeps a prefix
  // of it so the suffix still fits.
  const std::string name = final_path.filename().string().substr(0, 200);
  return parent_of(final_path) / fmt::format(".{}.edgep4-tmp-{}-{}", name, ::getpid(), counter++);
}

void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw RuntimeError(fmt::format("{}: cannot open directory to sync: {}", dir.string(), std::strerror(errno)));
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0 && error != EINVAL && error != EROFS)
    throw RuntimeError(fmt::format("{}: cannot sync directory: {}", dir.string(), std::strerror(error)));
}

OutputFile::OutputFile(const fs::path& path, std::string option, const std::optional<fs::path>& shown_as)
    : target_(resolve_output_target(path, option)), option_(std::move(option)) {
  if (shown_as) target_.requested = *shown_as;
  switch (target_.mode) {
    case OutputMode::standard_output:
      fd_ = STDOUT_FILENO;
      break;
    case OutputMode::write_through:
      // No O_CREAT and no O_TRUNC: a FIFO or device is written to, never made or emptied.
      fd_ = target_.descriptor ? ::fcntl(*target_.descriptor, F_DUPFD_CLOEXEC, 3)
                               : ::open(target_.resolved.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
      if (fd_ < 0) fail("cannot open", errno);
      break;
    case OutputMode::replace_file: {
      staged_ = staging_name(target_.resolved);
      cleanup_.emplace(staged_, InterruptCleanup::Kind::file);
      const mode_t permissions = target_.keep_permissions ? *target_.keep_permissions : 0666;  // umask applies
      fd_ = ::open(staged_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, permissions);
      if (fd_ < 0) fail(fmt::format("cannot create a file in {}", parent_of(target_.resolved).string()), errno);
      // open() applied the umask; an existing file keeps exactly the permissions it had.
      if (target_.keep_permissions) ::fchmod(fd_, *target_.keep_permissions);
      break;
    }
  }
  buffer_.reserve(kBufferBytes);
}

OutputFile::~OutputFile() {
  writer_.reset();  // its thread may still be writing to fd_
  if (fd_ >= 0 && fd_ != STDOUT_FILENO) ::close(fd_);
  if (!committed_ && !staged_.empty()) ::unlink(staged_.c_str());
}

void OutputFile::fail(const std::string& what, int error) const {
  throw RuntimeError(fmt::format("{}{}: {}", output_origin(target_.requested, option_), what, std::strerror(error)));
}

void OutputFile::write(std::string_view bytes) {
  if (prepared_) throw std::logic_error("OutputFile::write after prepare");
  if (buffer_.size() + bytes.size() > kBufferBytes) flush();
  if (bytes.size() >= kBufferBytes) {
    buffer_.assign(bytes);
    flush();
    return;
  }
  buffer_.append(bytes);
}

void OutputFile::on_commit_digest(std::function<void(std::string)> committed) {
  if (writer_ || !buffer_.empty()) throw std::logic_error("OutputFile::on_commit_digest after a write");
  digest_committed_ = std::move(committed);
}

void OutputFile::flush() {
  if (buffer_.empty()) return;
  // A replaced file is written behind (on a second thread once large): nobody reads it
  // before the commit. Standard output and write-through targets stay in order with the
  // rest of what the process writes.
  if (!writer_) writer_.emplace(fd_, target_.mode == OutputMode::replace_file, static_cast<bool>(digest_committed_));
  written_ += buffer_.size();
  if (const int error = writer_->hand_over(buffer_)) fail("write failed", error);
  if (buffer_.capacity() < kBufferBytes) buffer_.reserve(kBufferBytes);
}

void OutputFile::prepare() {
  if (prepared_) return;
  flush();
  prepared_ = true;
  if (writer_)
    if (const int error = writer_->drain()) fail("write failed", error);
  if (target_.mode == OutputMode::standard_output) return;
  // Devices and pipes cannot be synced (EINVAL); a regular file that cannot is an error,
  // because rename-before-data-on-disk is how a power cut leaves an empty file.
  if (::fsync(fd_) != 0 && !(target_.mode == OutputMode::write_through && (errno == EINVAL || errno == EROFS)))
    fail("cannot sync to disk", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close failed", errno);
}

void OutputFile::commit() {
  if (committed_) return;
  prepare();
  if (target_.mode == OutputMode::replace_file) {
    if (::rename(staged_.c_str(), target_.resolved.c_str()) != 0) fail("cannot move the output into place", errno);
    committed_ = true;
    cleanup_.reset();
    sync_directory(parent_of(target_.resolved));
  } else {
    committed_ = true;
  }
  if (digest_committed_) digest_committed_(writer_ ? writer_->digest_hex() : sha256_hex(""));
}

void commit_together(std::initializer_list<OutputFile*> files) {
  for (OutputFile* f : files)
    if (f) f->prepare();
  for (OutputFile* f : files)
    if (f) f->commit();
}

void write_output_file(const fs::path& path, std::string_view content, const std::string& option) {
  OutputFile file(path, option);
  file.write(content);
  file.commit();
}

}  // namespace edgep4
