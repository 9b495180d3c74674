#include "interrupt_cleanup.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

namespace edgep4 {
namespace {

struct Entry {
  std::string path;
  InterruptCleanup::Kind kind;
  bool live;
};

// Touched by the handler, so it only ever changes with the handled signals blocked: the
// handler sees the vector either before or after a change, never halfway. Blocking on the
// changing thread is enough because every other thread EdgeP4 starts has them blocked
// for good (HandledSignalsBlocked around its start), so no signal is taken there.
std::vector<Entry>& entries() {
  static std::vector<Entry> list;
  return list;
}

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ};
}  // namespace

HandledSignalsBlocked::HandledSignalsBlocked() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : kSignals) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, &previous_);
}
HandledSignalsBlocked::~HandledSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

namespace {

// The thread that registers paths (the main one): only it may walk the registry, because
// only it blocks the signals while changing it.
pthread_t registering_thread;

void remove_registered(int sig) {
  // A signal the kernel gave another thread (gRPC's, say; EdgeP4's own block them) is
  // passed on; it waits there while a change of the registry has them blocked.
  if (!pthread_equal(pthread_self(), registering_thread)) {
    ::pthread_kill(registering_thread, sig);
    return;
  }
  const std::vector<Entry>& list = entries();
  for (std::size_t i = list.size(); i-- > 0;) {
    if (!list[i].live) continue;
    // unlink and rmdir are async-signal-safe; remove_all is not, which is why every file
    // inside a staged directory is registered on its own.
    if (list[i].kind == InterruptCleanup::Kind::file) ::unlink(list[i].path.c_str());
    else ::rmdir(list[i].path.c_str());
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Installed on first use, and only over the default action: a signal the caller ignores
// (nohup, a test that ignores SIGXFSZ) stays ignored.
void install_handlers_once() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  registering_thread = pthread_self();
  for (int s : kSignals) {
    struct sigaction current {};
    if (sigaction(s, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = remove_registered;
    sigemptyset(&action.sa_mask);
    for (int other : kSignals) sigaddset(&action.sa_mask, other);
    sigaction(s, &action, nullptr);
  }
}

}  // namespace

InterruptCleanup::InterruptCleanup(std::filesystem::path path, Kind kind) {
  HandledSignalsBlocked blocked;
  install_handlers_once();
  auto& list = entries();
  // Reuse the tail once every registration in it has ended, so a long run that writes
  // many files does not grow the list without bound.
  while (!list.empty() && !list.back().live) list.pop_back();
  slot_ = list.size();
  list.push_back({path.string(), kind, true});
}

InterruptCleanup::~InterruptCleanup() {
  HandledSignalsBlocked blocked;
  entries()[slot_].live = false;
}

}  // namespace edgep4
