// The rotation threshold (physics.md "Rotation threshold", "Readings"), a policy applied
// after each force pass: disc i is blocked when
//   |T_i| < mu_c R_i S_i,   S_i = sum_c |f_n|                       (the paper's reading)
// and a blocked disc gets T_i = 0 and omega_i = 0. The readings the paper's words admit:
//   force_sum magnitude_of_sum: S_i = |sum_c f_n n|
//   torque    sliding_only:     T_i without the rolling torques
//   lever     R_ij:             mu_c sum_c R_ij |f_n| in place of mu_c R_i S_i
//   reset     omega_only / torque_only: zero only one of the two.
// The force pass sums what the reading needs (ThresholdSums::add); apply() then blocks
// the discs.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>

#include "shearcell/disc_state.h"
#include "shearcell/scene.h"

namespace shearcell::laws {

/// The per-disc sums of the threshold a force pass adds to, as raw pointers (null where
/// the reading does not need the sum) and the reading's flags by value: through the
/// vectors and the policy, each store would make the compiler reload them.
struct ThresholdSums {
  double* normal_sum;       ///< null without a threshold: nothing is summed
  double* normal_vector_x;  ///< null unless magnitude_of_sum
  double* normal_vector_y;
  double* rolling_torque;  ///< null unless sliding_only (with rolling)
  bool lever_r_ij;

  /// The sums of one contact on `disc`: sign +1 for i, -1 for j (the opposite force).
  void add(std::size_t disc, double sign, double f_n, double nx, double ny, double r_ij,
           double tau_roll) const {
    if (!normal_sum) return;
    const double weighted = lever_r_ij ? r_ij * f_n : f_n;
    normal_sum[disc] += weighted;
    if (normal_vector_x) {
      normal_vector_x[disc] += sign * weighted * nx;
      normal_vector_y[disc] += sign * weighted * ny;
    }
    if (rolling_torque) rolling_torque[disc] += sign * tau_roll;
  }
};

struct ThresholdPolicy {
  static constexpr const char* name = "threshold";

  bool enabled = false;
  RotationThreshold reading;   ///< mu_c and its reading, when enabled
  bool lever_r_ij = false;     ///< S_i sums R_ij |f_n| (lever R_ij)
  bool normal_vector = false;  ///< also sum f_n n per disc (magnitude_of_sum)
  bool rolling_apart = false;  ///< also sum the rolling torques per disc (sliding_only)

  static ThresholdPolicy from(const std::optional<RotationThreshold>& block, bool has_rolling) {
    ThresholdPolicy p;
    p.enabled = block.has_value();
    if (!block) return p;
    p.reading = *block;
    p.lever_r_ij = block->lever == ThresholdLever::R_ij;
    p.normal_vector = block->force_sum == ThresholdForceSum::magnitude_of_sum;
    p.rolling_apart = block->torque == ThresholdTorque::sliding_only && has_rolling;
    return p;
  }

  /// reset = omega_only: a blocked disc keeps its torque (a dt-dependent viscosity).
  static bool keeps_torque(const std::optional<RotationThreshold>& block) {
    return block && block->reset == ThresholdReset::omega_only;
  }

  /// "threshold", or "threshold(force_sum,torque,lever,reset)" for a reading not the paper's.
  std::string describe() const {
    if (reading.default_reading()) return name;
    return std::string(name) + "(" + to_string(reading.force_sum) + "," +
           to_string(reading.torque) + "," + to_string(reading.lever) + "," +
           to_string(reading.reset) + ")";
  }

  /// Once per stage: without a threshold no pass sums S_i, so it reads zero rather than a
  /// former stage's sums.
  void begin_stage(DiscState& d) const {
    if (!enabled) std::fill(d.normal_sum.begin(), d.normal_sum.end(), 0.0);
  }

  /// Where a pass adds the sums of its contacts (raw pointers: see ThresholdSums).
  ThresholdSums sums(DiscState& d) const;

  /// Blocks the free discs [0, free_count) whose torque the threshold holds.
  /// Keeps the torque before the threshold in contact_torque (copied in the same loop).
  void apply(DiscState& d, std::size_t free_count) const {
    size_for_apply(d);
    apply(d, free_count, 0, d.size());
  }
  /// Sizes what apply writes, once before threads apply it to their discs.
  static void size_for_apply(DiscState& d) { d.contact_torque.resize(d.size()); }
  /// apply for the discs [begin, end), after size_for_apply.
  void apply(DiscState& d, std::size_t free_count, std::size_t begin, std::size_t end) const {
    const auto at = [](const std::vector<double>& v, std::size_t k) {
      return v.begin() + static_cast<std::ptrdiff_t>(k);
    };
    const std::size_t free_end = std::min(end, free_count);
    const std::size_t walls_begin = enabled ? std::max(begin, free_count) : begin;
    if (walls_begin < end)
      std::copy(at(d.torque, walls_begin), at(d.torque, end),
                d.contact_torque.begin() + static_cast<std::ptrdiff_t>(walls_begin));
    if (!enabled) return;
    const double mu_c = reading.mu_c;
    const bool zero_torque = reading.reset != ThresholdReset::omega_only;
    const bool zero_omega = reading.reset != ThresholdReset::torque_only;
    for (std::size_t i = begin; i < free_end; ++i) {
      d.contact_torque[i] = d.torque[i];
      const double torque = rolling_apart ? d.torque[i] - d.rolling_torque[i] : d.torque[i];
      const double sum =
          normal_vector ? std::hypot(d.normal_vector_x[i], d.normal_vector_y[i]) : d.normal_sum[i];
      const double resistance = lever_r_ij ? sum : d.radius[i] * sum;
      const bool block = std::abs(torque) < mu_c * resistance;
      d.blocked[i] = block;
      // Stores without a branch: whether a disc is blocked has no pattern to predict.
      d.torque[i] = block && zero_torque ? 0.0 : d.torque[i];
      d.omega[i] = block && zero_omega ? 0.0 : d.omega[i];
    }
  }
};

inline ThresholdSums ThresholdPolicy::sums(DiscState& d) const {
  return {enabled ? d.normal_sum.data() : nullptr,
          normal_vector ? d.normal_vector_x.data() : nullptr,
          normal_vector ? d.normal_vector_y.data() : nullptr,
          rolling_apart ? d.rolling_torque.data() : nullptr, lever_r_ij};
}

}  // namespace shearcell::laws
