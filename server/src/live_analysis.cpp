#include "shearcell/server/live_analysis.h"

namespace shearcell::server {

void LiveAnalysis::add_record(const ObservableRecord& record) {
  std::lock_guard lock(mutex_);
  analysis_.add_record(record);
}

void LiveAnalysis::add_contact_forces(const ObservableRecord& record,
                                      const std::vector<ContactForce>& f) {
  std::lock_guard lock(mutex_);
  analysis_.add_contact_forces(record, f);
}

void LiveAnalysis::add_frame(const Frame& frame, const ObservableRecord& last_record) {
  std::lock_guard lock(mutex_);
  analysis_.add_frame(frame, last_record);
}

double LiveAnalysis::sheared_strain() const {
  std::lock_guard lock(mutex_);
  return analysis_.sheared_strain();
}

nlohmann::json LiveAnalysis::summary() const {
  std::lock_guard lock(mutex_);
  return analysis::to_json(analysis_.finish());
}

}  // namespace shearcell::server
