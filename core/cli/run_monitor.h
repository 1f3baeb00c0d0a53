// The CLI's own observer, downstream of the RunRecorder: feeds the progress bar, keeps
// the last observable record for the summary, and implements --stop-after-steps (a
// cancel at a chosen point, for tests and for splitting long runs).
#pragma once

#include <cstdint>
#include <optional>

#include "progress_bar.h"
#include "shearcell/simulation.h"

namespace shearcell::cli {

class RunMonitor : public RunObserver {
 public:
  RunMonitor(ProgressBar& bar, CancelToken& cancel, std::optional<std::int64_t> stop_after)
      : bar_(bar), cancel_(cancel), stop_after_(stop_after) {}

  void on_progress(const Progress& p) override {
    bar_.update(p);
    check(p.step);
  }
  void on_observables(const ObservableRecord& r) override {
    last_ = r;
    check(r.step);
  }
  void on_frame(const Frame& f) override { check(f.step); }

  const std::optional<ObservableRecord>& last_record() const { return last_; }
  bool stopped_by_limit() const { return stopped_; }

 private:
  void check(std::int64_t step) {
    if (stop_after_ && step >= *stop_after_ && !stopped_) {
      stopped_ = true;
      cancel_.request();
    }
  }
  ProgressBar& bar_;
  CancelToken& cancel_;
  std::optional<std::int64_t> stop_after_;
  std::optional<ObservableRecord> last_;
  bool stopped_ = false;
};

}  // namespace shearcell::cli
