// SIGINT and SIGTERM request a clean stop through a CancelToken: the engine stops at the
// next step and checkpoints. A second signal is not caught (the default action kills),
// so a stuck run can still be interrupted.
#pragma once

#include <csignal>

#include "shearcell/simulation.h"

namespace shearcell::cli {

class SignalCancel {
 public:
  explicit SignalCancel(CancelToken& token);
  ~SignalCancel();  ///< restores the previous handlers
  SignalCancel(const SignalCancel&) = delete;
  SignalCancel& operator=(const SignalCancel&) = delete;

  /// The signal that cancelled the run, or 0.
  static int received();

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace shearcell::cli
