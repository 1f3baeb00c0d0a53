#include "signal_cancel.h"

#include <atomic>

namespace shearcell::cli {
namespace {

// Only lock-free atomics are touched in the handler (async-signal-safe).
std::atomic<CancelToken*> g_token{nullptr};
std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  if (CancelToken* t = g_token.load(std::memory_order_relaxed)) t->request();
}

}  // namespace

SignalCancel::SignalCancel(CancelToken& token) {
  g_token.store(&token);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = static_cast<int>(SA_RESETHAND);  // the second signal takes the default action
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

SignalCancel::~SignalCancel() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
  g_token.store(nullptr);
}

int SignalCancel::received() {
  return g_signal.load(std::memory_order_relaxed);
}

}  // namespace shearcell::cli
