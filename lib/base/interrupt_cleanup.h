#pragma once
// Temporaries that must not outlive an interrupted run. Output files and directories are
// staged under hidden sibling names; if SIGINT, SIGTERM, SIGHUP, SIGPIPE or SIGXFSZ ends
// the process first, the handler removes every staged path that is still registered and
// then dies of the same signal, so the shell still sees the interrupt.
#include <signal.h>

#include <filesystem>

namespace edgep4 {

// While alive, the signals above are blocked in this thread. A thread started meanwhile
// inherits the mask and never runs the handler, so the handler only ever interrupts the
// thread that changes the registry, where blocking makes it safe (write_behind's threads
// are started so).
class HandledSignalsBlocked {
 public:
  HandledSignalsBlocked();
  HandledSignalsBlocked(const HandledSignalsBlocked&) = delete;
  HandledSignalsBlocked& operator=(const HandledSignalsBlocked&) = delete;
  ~HandledSignalsBlocked();

 private:
  sigset_t previous_;
};

// While alive, `path` is removed if the process is killed by one of the signals above.
// Registrations nest: a file registered after its directory is removed before it.
class InterruptCleanup {
 public:
  enum class Kind { file, directory };
  InterruptCleanup(std::filesystem::path path, Kind kind);
  InterruptCleanup(const InterruptCleanup&) = delete;
  InterruptCleanup& operator=(const InterruptCleanup&) = delete;
  ~InterruptCleanup();  // stops watching; removes nothing

 private:
  std::size_t slot_;
};

}  // namespace edgep4
