#pragma once
// The bytes of one output file on their way to its descriptor: written (and hashed, where
// asked) in the caller's thread while the file is small, and behind it once it is large,
// so that a command writing tens of megabytes (simulate's decisions.csv: 85 bytes a frame)
// formats the next buffer while the last one is written, hashed and made durable. Errors
// are kept and reported by the next call on the caller's side, so a full disk still fails
// the command before its output is committed.
//
// Behind the caller, a writer thread writes and hashes (CPU), and a syncer thread calls
// fdatasync every 16 MiB (waiting on the disk, not the CPU). On the 2-core VM here one
// fsync of 85 MB took 37-57 ms at the end of a run whatever writeback had been started
// before (sync_file_range): the disk's flush costs in proportion to what it flushes. Synced
// piece by piece alongside the run, the commit's fsync has 3 ms left to do.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sha256.h"

namespace edgep4 {

class WriteBehind {
 public:
  // `background` allows the threads (regular files; a pipe or a terminal is written in
  // order with whatever else the process prints). `hash` keeps a SHA-256 of the bytes.
  WriteBehind(int fd, bool background, bool hash);
  WriteBehind(const WriteBehind&) = delete;
  WriteBehind& operator=(const WriteBehind&) = delete;
  ~WriteBehind();

  // Takes the bytes of `chunk` and leaves it empty (with a recycled buffer's capacity where
  // one is free). Returns 0, or the errno of a write or sync that failed (this one or an
  // earlier one).
  int hand_over(std::string& chunk);
  // Waits until every byte is written and every sync begun has ended; 0 or the first errno.
  int drain();
  std::string digest_hex();  // after drain(), when hashing

 private:
  static constexpr std::uint64_t kBehindFrom = 4u << 20;  // bytes written inline first
  static constexpr std::uint64_t kSyncEvery = 16u << 20;
  static constexpr std::size_t kQueuedBytes = 4u << 20;   // waiting to be written, at most
  int write_out(const std::string& chunk);                // write(2) it all and hash it
  void write_loop();
  void sync_loop();
  void stop();
  void record_error(int error);  // with mutex_ held

  int fd_;
  bool background_;
  std::optional<Sha256> hash_;  // the caller's until the writer starts, then the writer's
  std::uint64_t handed_ = 0, written_ = 0, sync_asked_at_ = 0;
  std::optional<std::thread> writer_, syncer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  // Under mutex_:
  int error_ = 0;
  std::deque<std::string> queued_;
  std::size_t queued_bytes_ = 0;
  std::vector<std::string> recycled_;
  bool writing_ = false, sync_wanted_ = false, syncing_ = false, closing_ = false;
};

}  // namespace edgep4
