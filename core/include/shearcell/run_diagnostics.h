// Cheap checks of a run's accuracy, reported with every job (`summary.diagnostics`, the CLI
// summary's `diagnostics`): what the time step achieved, the energy balance, overlaps and
// sliding. Above the documented limits (docs/diagnostics.md) each becomes a warning that
// names the scene parameter to change.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shearcell {

struct RunWarning {
  std::string code;       ///< steps_per_period, energy_balance, overlap, sliding
  std::string message;    ///< what was measured against which limit
  std::string parameter;  ///< the scene field to change, as a JSON Pointer
};

/// W = dKE + dU + D over every stage but compress (whose drag and affine moves are
/// preparation), from the start of the run or of its resumption.
struct EnergyBalance {
  double boundary_work = 0;   ///< W: walls, Lees-Edwards boundary and barostat on the grains
  double kinetic_change = 0;  ///< dKE, translation (peculiar for Lees-Edwards) and rotation
  double elastic_change = 0;  ///< dU stored in the normal overlaps and the springs
  double dissipation = 0;     ///< D: damping, slip and the rotation threshold
  double scale = 0;           ///< max(|W|, D, energy held) the residual is relative to
  double residual = 0;        ///< (W - dKE - dU - D) / scale
  std::int64_t steps = 0;     ///< steps the balance covers
};

struct RunDiagnostics {
  /// Steps per half period of the shortest mode, with the Hertz stiffness at the largest
  /// overlap reached (fewer than at the characteristic overlap when contacts press harder).
  double steps_per_period = 0;
  std::string period_mode;  ///< normal, tangential, rolling or damping
  /// The mode whose half period dt_fraction divided at the start (RunInfo::time_step_mode).
  std::string time_step_mode;
  EnergyBalance energy;
  double max_overlap = 0;             ///< largest h / R_ij over the records
  double mean_overlap = 0;            ///< mean over the records of their mean h / R_ij
  double large_overlap_fraction = 0;  ///< largest share of contacts with h / R_ij > 0.1
  double sliding_fraction = 0;        ///< mean share of sliding contacts over the records
  std::int64_t records = 0;           ///< records these figures are over
  std::int64_t from_step = 0;         ///< first step covered (a resumed run starts there)
  std::vector<RunWarning> warnings;
};

/// The documented limits (docs/diagnostics.md).
namespace diagnostic_limits {
constexpr double min_steps_per_period = 10;
constexpr double max_energy_residual = 0.05;
constexpr double large_overlap = 0.1;             ///< h / R_ij counted as large
constexpr double max_large_overlap_share = 0.01;  ///< of the contacts of one record
constexpr double max_sliding_fraction = 0.5;
/// Energy that appears without a source, in units of the balance's scale, stops the run.
constexpr double max_unexplained_gain = 10;
}  // namespace diagnostic_limits

}  // namespace shearcell
