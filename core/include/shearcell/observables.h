// One observable record (physics.md "Observables"); names are those of trajectory.md and
// of the service's JSON records. for_each_* is the single list of names every codec uses.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>

namespace shearcell {

using Mat2 = std::array<std::array<double, 2>, 2>;  ///< [[xx, xy], [yx, yy]]

struct ObservableRecord {
  std::int64_t step = 0;
  double time = 0;
  std::string stage;           ///< stage kind of the stage that produced it
  int stage_index = 0;         ///< position of that stage in the protocol
  bool interval_mean = false;  ///< false: instantaneous (all of ours are)

  Mat2 stress{};          ///< contact stress, compressive positive
  Mat2 stress_kinetic{};  ///< (1/V) sum m v'v' about the mean streaming profile
  Mat2 fabric{};          ///< (1/N_c) sum n n over free-free contacts
  double p = 0, q = 0, q_over_p = 0;
  double mu_star = 0;               ///< walls: F_x / F_y on the top wall; else sigma_xy / sigma_yy
  double mu_star_bulk = 0;          ///< -sigma_xy / sigma_yy of the bulk (total) tensor
  double stress_antisymmetric = 0;  ///< (sigma_xy - sigma_yx) / 2 = sum_i T_i / (2 V)
  double anisotropy = 0, anisotropy_angle = 0;
  double coordination = 0;              ///< contacts per free disc, wall contacts included
  double coordination_no_rattlers = 0;  ///< after removing discs with < 2 contacts repeatedly
  double coordination_free = 0;         ///< free-free contacts only
  double solid_fraction = 0, void_ratio = 0;
  double solid_fraction_bulk = 0;  ///< walls: grains in a band clear of the walls; else = nu
  double inertial_number = 0;
  double strain = 0;  ///< accumulated shear strain of the run
  double kinetic_energy = 0, rotational_energy = 0;
  double mean_abs_omega = 0;  ///< <|omega|> over free discs
  double blocked_fraction = 0, sliding_fraction = 0;
  double wall_gap = 0;        ///< walls: L_z; else the cell height L_y
  double pressure_error = 0;  ///< (sigma_yy or p) relative to sigma_conf; 0 without pressure
  double max_overlap = 0;     ///< largest h / R_ij over the contacts
  double mean_overlap = 0;    ///< mean h / R_ij over the contacts
  double large_overlap_fraction = 0;  ///< share of contacts with h / R_ij > 0.1

  template <class F>
  void for_each_scalar(F&& f) const {
    f("p", p);
    f("q", q);
    f("q_over_p", q_over_p);
    f("mu_star", mu_star);
    f("mu_star_bulk", mu_star_bulk);
    f("stress_antisymmetric", stress_antisymmetric);
    f("anisotropy", anisotropy);
    f("anisotropy_angle", anisotropy_angle);
    f("coordination", coordination);
    f("coordination_no_rattlers", coordination_no_rattlers);
    f("coordination_free", coordination_free);
    f("solid_fraction", solid_fraction);
    f("void_ratio", void_ratio);
    f("solid_fraction_bulk", solid_fraction_bulk);
    f("inertial_number", inertial_number);
    f("strain", strain);
    f("kinetic_energy", kinetic_energy);
    f("rotational_energy", rotational_energy);
    f("mean_abs_omega", mean_abs_omega);
    f("blocked_fraction", blocked_fraction);
    f("sliding_fraction", sliding_fraction);
    f("wall_gap", wall_gap);
    f("pressure_error", pressure_error);
    f("max_overlap", max_overlap);
    f("mean_overlap", mean_overlap);
    f("large_overlap_fraction", large_overlap_fraction);
  }
  template <class F>
  void for_each_scalar(F&& f) {
    std::as_const(*this).for_each_scalar(
        [&](const char* name, const double& v) { f(name, const_cast<double&>(v)); });
  }
  template <class F>
  void for_each_tensor(F&& f) const {
    f("stress", stress);
    f("stress_kinetic", stress_kinetic);
    f("fabric", fabric);
  }
  template <class F>
  void for_each_tensor(F&& f) {
    std::as_const(*this).for_each_tensor(
        [&](const char* name, const Mat2& v) { f(name, const_cast<Mat2&>(v)); });
  }
};

}  // namespace shearcell
