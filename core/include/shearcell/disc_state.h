// Discs in structure-of-arrays form: the hot per-step arrays (positions, velocities,
// forces) apart from the cold per-disc constants (radius, mass, kind).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shearcell {

/// kind of a disc, as stored in trajectories: 0 free, 1 bottom wall, 2 top wall.
enum class DiscKind : std::int32_t { free = 0, bottom_wall = 1, top_wall = 2 };

struct DiscState {
  // hot: advanced every step
  std::vector<double> x, y;            ///< centre
  std::vector<double> vx, vy;          ///< velocity
  std::vector<double> angle, omega;    ///< theta, angular velocity about z
  std::vector<double> fx, fy, torque;  ///< of the last force pass (torque after the threshold)
  std::vector<double> contact_torque;  ///< torque before the threshold (stress asymmetry)
  std::vector<double> normal_sum;      ///< S_i = sum |f_n| (or R_ij |f_n|) over i's contacts
  /// sum f_n n and the rolling torques on i: sized only when the threshold's reading needs
  /// them (magnitude_of_sum, sliding_only), empty otherwise.
  std::vector<double> normal_vector_x, normal_vector_y, rolling_torque;
  std::vector<std::uint8_t> blocked;  ///< 1 where mu_c blocked the disc in the last pass
  // cold: fixed for the run
  std::vector<double> radius, mass, inertia, inv_mass, inv_inertia;
  std::vector<DiscKind> kind;
  std::vector<std::int64_t> id;  ///< stable identity (row index at creation)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  /// Appends a disc at rest; mass and inertia from the areal density.
  std::size_t add(double px, double py, double r, double density, DiscKind k);
  /// For a packing being built: renumbers the discs [0, count) along a Z-curve over cells
  /// of side `cell` from the height y0, so that neighbours get near numbers (a pair's discs
  /// sit near each other in memory, a thread's share of the discs is a compact region).
  /// Every array follows its disc; each disc's id becomes its new row.
  void renumber_along_z_curve(std::size_t count, double cell, double y0);
};

}  // namespace shearcell
