// A run's analysis, fed by the worker and read by HTTP threads while the run goes on:
// RunAnalysis itself is single-threaded, so every call goes through one mutex here.
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>

#include "shearcell/analysis/run_analysis.h"

namespace shearcell::server {

class LiveAnalysis {
 public:
  void add_record(const ObservableRecord& record);
  void add_contact_forces(const ObservableRecord& record, const std::vector<ContactForce>& f);
  void add_frame(const Frame& frame, const ObservableRecord& last_record);
  double sheared_strain() const;
  /// to_json(finish()): the analysis of what the run produced so far.
  nlohmann::json summary() const;

 private:
  mutable std::mutex mutex_;
  analysis::RunAnalysis analysis_;
};

}  // namespace shearcell::server
