// One observable record (physics.md "Observables"); names are those of trajectory.md and
// of the service's JSON records. kScalarObservables / kTensorObservables are the single
// list of names, units and averaged flags that every codec and the analysis use.
#pragma once

#include <array>
#include <cstdint>
#include <string>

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

  /// Visits every scalar / tensor as (name, value), in the order of the tables below.
  template <class F>
  void for_each_scalar(F&& f) const;
  template <class F>
  void for_each_scalar(F&& f);
  template <class F>
  void for_each_tensor(F&& f) const;
  template <class F>
  void for_each_tensor(F&& f);
};

/// What one observable is, beside its value: its name (trajectory.md, the service's JSON
/// records), the unit attribute of its trajectory dataset (kDimensionless: none is
/// written), and whether the run analysis reports its critical-state average. These tables
/// are the one list the trajectory writer and reader, the analysis and the JSON codec read.
template <class T>
struct ObservableField {
  const char* name;
  T ObservableRecord::*member;
  const char* unit;
  bool averaged;
};

inline constexpr const char* kSceneUnits = "scene units";
inline constexpr const char* kDimensionless = "";

inline constexpr std::array<ObservableField<double>, 26> kScalarObservables{{
    {"p", &ObservableRecord::p, kSceneUnits, true},
    {"q", &ObservableRecord::q, kSceneUnits, true},
    {"q_over_p", &ObservableRecord::q_over_p, kDimensionless, true},
    {"mu_star", &ObservableRecord::mu_star, kDimensionless, true},
    {"mu_star_bulk", &ObservableRecord::mu_star_bulk, kDimensionless, true},
    {"stress_antisymmetric", &ObservableRecord::stress_antisymmetric, kSceneUnits, true},
    {"anisotropy", &ObservableRecord::anisotropy, kDimensionless, true},
    {"anisotropy_angle", &ObservableRecord::anisotropy_angle, kDimensionless, false},
    {"coordination", &ObservableRecord::coordination, kDimensionless, true},
    {"coordination_no_rattlers", &ObservableRecord::coordination_no_rattlers, kDimensionless, true},
    {"coordination_free", &ObservableRecord::coordination_free, kDimensionless, true},
    {"solid_fraction", &ObservableRecord::solid_fraction, kDimensionless, true},
    {"void_ratio", &ObservableRecord::void_ratio, kDimensionless, true},
    {"solid_fraction_bulk", &ObservableRecord::solid_fraction_bulk, kDimensionless, true},
    {"inertial_number", &ObservableRecord::inertial_number, kDimensionless, true},
    {"strain", &ObservableRecord::strain, kDimensionless, false},
    {"kinetic_energy", &ObservableRecord::kinetic_energy, kSceneUnits, false},
    {"rotational_energy", &ObservableRecord::rotational_energy, kSceneUnits, false},
    {"mean_abs_omega", &ObservableRecord::mean_abs_omega, kSceneUnits, true},
    {"blocked_fraction", &ObservableRecord::blocked_fraction, kDimensionless, true},
    {"sliding_fraction", &ObservableRecord::sliding_fraction, kDimensionless, true},
    {"wall_gap", &ObservableRecord::wall_gap, kSceneUnits, false},
    {"pressure_error", &ObservableRecord::pressure_error, kDimensionless, false},
    {"max_overlap", &ObservableRecord::max_overlap, kDimensionless, true},
    {"mean_overlap", &ObservableRecord::mean_overlap, kDimensionless, true},
    {"large_overlap_fraction", &ObservableRecord::large_overlap_fraction, kDimensionless, false},
}};

inline constexpr std::array<ObservableField<Mat2>, 3> kTensorObservables{{
    {"stress", &ObservableRecord::stress, kSceneUnits, false},
    {"stress_kinetic", &ObservableRecord::stress_kinetic, kSceneUnits, false},
    {"fabric", &ObservableRecord::fabric, kDimensionless, false},
}};

template <class F>
void ObservableRecord::for_each_scalar(F&& f) const {
  for (const auto& o : kScalarObservables) f(o.name, this->*o.member);
}
template <class F>
void ObservableRecord::for_each_scalar(F&& f) {
  for (const auto& o : kScalarObservables) f(o.name, this->*o.member);
}
template <class F>
void ObservableRecord::for_each_tensor(F&& f) const {
  for (const auto& o : kTensorObservables) f(o.name, this->*o.member);
}
template <class F>
void ObservableRecord::for_each_tensor(F&& f) {
  for (const auto& o : kTensorObservables) f(o.name, this->*o.member);
}

}  // namespace shearcell
