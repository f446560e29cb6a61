#include "runtime/stop_signal.hpp"

#include <pthread.h>
#include <signal.h>

namespace daisy::runtime {

namespace {
sigset_t stopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

StopSignal::StopSignal() {
  const sigset_t set = stopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  // SIGUSR2 (sent by the destructor) only wakes the watcher.
  sigset_t wait_set = set;
  sigaddset(&wait_set, SIGUSR2);
  pthread_sigmask(SIG_BLOCK, &wait_set, nullptr);
  watcher_ = std::thread([this, wait_set] {
    for (;;) {
      int sig = 0;
      if (sigwait(&wait_set, &sig) != 0) continue;
      if (sig == SIGUSR2) return;
      signal_.store(sig);
      request();
    }
  });
}

StopSignal::~StopSignal() {
  pthread_kill(watcher_.native_handle(), SIGUSR2);
  watcher_.join();
}

void StopSignal::request() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_.store(true);
  }
  cv_.notify_all();
}

void StopSignal::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return requested_.load(); });
}

bool StopSignal::waitFor(std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [&] { return requested_.load(); });
}

}  // namespace daisy::runtime
