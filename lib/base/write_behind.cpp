#include "write_behind.h"

#include <unistd.h>

#include <cerrno>

#include "interrupt_cleanup.h"

namespace edgep4 {

WriteBehind::WriteBehind(int fd, bool background, bool hash) : fd_(fd), background_(background) {
  if (hash) hash_.emplace();
}

WriteBehind::~WriteBehind() { stop(); }

void WriteBehind::stop() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
    queued_.clear();  // after drain() there is nothing; on an exception nothing more is wanted
    queued_bytes_ = 0;
    sync_wanted_ = false;
  }
  changed_.notify_all();
  if (writer_) writer_->join();
  if (syncer_) syncer_->join();
  writer_.reset();
  syncer_.reset();
}

void WriteBehind::record_error(int error) {
  if (error == 0 || error_ != 0) return;
  error_ = error;
  queued_.clear();  // nothing after a failed write may land in the file
  queued_bytes_ = 0;
}

int WriteBehind::write_out(const std::string& chunk) {
  for (std::size_t done = 0; done < chunk.size();) {
    const ssize_t n = ::write(fd_, chunk.data() + done, chunk.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  if (hash_) hash_->update(chunk);
  written_ += chunk.size();
  return 0;
}

int WriteBehind::hand_over(std::string& chunk) {
  handed_ += chunk.size();
  if (!writer_ && (!background_ || handed_ <= kBehindFrom)) {
    if (error_ == 0) error_ = write_out(chunk);
    chunk.clear();
    return error_;
  }
  if (!writer_) {
    // The threads must never take a handled signal (interrupt_cleanup.h); with SIGXFSZ
    // blocked, a write past the file-size limit fails with EFBIG and is reported.
    HandledSignalsBlocked blocked;
    writer_.emplace([this] { write_loop(); });
    syncer_.emplace([this] { sync_loop(); });
  }
  int error = 0;
  {
    std::unique_lock lock(mutex_);
    const std::size_t size = chunk.size();
    changed_.wait(lock, [&] { return queued_.empty() || queued_bytes_ + size <= kQueuedBytes || error_ != 0; });
    error = error_;
    if (error == 0) {
      queued_.push_back(std::move(chunk));
      queued_bytes_ += size;
    }
    chunk = std::string();
    if (!recycled_.empty()) {
      chunk.swap(recycled_.back());
      recycled_.pop_back();
    }
  }
  changed_.notify_all();
  return error;
}

void WriteBehind::write_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return !queued_.empty() || closing_; });
    if (queued_.empty()) return;
    std::string chunk = std::move(queued_.front());
    queued_.pop_front();
    queued_bytes_ -= chunk.size();
    writing_ = true;
    lock.unlock();
    changed_.notify_all();
    const int error = write_out(chunk);
    chunk.clear();
    lock.lock();
    record_error(error);
    recycled_.push_back(std::move(chunk));
    writing_ = false;
    if (written_ - sync_asked_at_ >= kSyncEvery) {
      sync_asked_at_ = written_;
      sync_wanted_ = true;
    }
    changed_.notify_all();
  }
}

void WriteBehind::sync_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return sync_wanted_ || closing_; });
    if (!sync_wanted_) return;
    sync_wanted_ = false;
    syncing_ = true;
    lock.unlock();
    const int error = ::fdatasync(fd_) == 0 || errno == EINVAL ? 0 : errno;
    lock.lock();
    record_error(error);
    syncing_ = false;
    changed_.notify_all();
  }
}

int WriteBehind::drain() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return queued_.empty() && !writing_ && !syncing_; });
  sync_wanted_ = false;  // the commit's own fsync follows
  return error_;
}

std::string WriteBehind::digest_hex() {
  stop();
  return hash_ ? hash_->finish_hex() : std::string();
}

}  // namespace edgep4
