// The scene: everything one run needs, as validated C++ values.
// Field names mirror the JSON keys of api/scene.schema.json (see shared design scene.md);
// the JSON codec (core/json) is the only code that knows the text form.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shearcell {

using Vec2 = std::array<double, 2>;

enum class NormalModel { hertz, linear };

/// Normal law, physics.md "Normal force": f_n = [k_n sqrt(R_ij) h^{3/2} - gamma_n m_ij v_n] n
/// (hertz) or [k_n h - gamma_n m_ij v_n] n (linear), clamped at zero (no tension).
struct NormalLaw {
  NormalModel model = NormalModel::hertz;
  double stiffness = 0;  ///< k_n
  double damping = 0;    ///< gamma_n (mass-scaled: multiplies m_ij)
};

/// A Luding spring (tangential or rolling), physics.md: trial force -k R_ij xi - gamma m_ij v,
/// static while |f| <= mu_static |f_n|, else kinetic at mu_dynamic |f_n| with the spring reset.
struct SpringLaw {
  double stiffness = 0;  ///< k_t or k_r (multiplied by R_ij)
  double damping = 0;    ///< gamma_t or gamma_r (mass-scaled)
  double mu_static = 0;  ///< mu_s or mu_r,s
  /// mu_d or mu_r,d (<= mu_static); unset: dynamic_friction() (scene_rules.h) gives the
  /// default and resolve_defaults() writes it in.
  std::optional<double> mu_dynamic;

  bool operator==(const SpringLaw&) const = default;
};

/// The readings of the rotation threshold the paper's words admit (physics.md "Readings");
/// the first value of each is the paper's text and the default.
enum class ThresholdForceSum {
  sum_of_magnitudes,  ///< S_i = sum_c |f_n|
  magnitude_of_sum,   ///< S_i = |sum_c f_n n|
};
enum class ThresholdTorque {
  total,         ///< T_i: every contact torque (sliding and rolling)
  sliding_only,  ///< T_i without the rolling torques
};
enum class ThresholdLever {
  R_i,   ///< mu_c R_i S_i
  R_ij,  ///< mu_c sum_c R_ij |f_n| (per contact), or |sum_c R_ij f_n n| with magnitude_of_sum
};
enum class ThresholdReset {
  torque_and_omega,  ///< a blocked disc: T_i = 0 and omega_i = 0
  omega_only,        ///< omega_i = 0, T_i kept (a dt-dependent rotational viscosity)
  torque_only,       ///< T_i = 0, omega_i kept
};

/// Rotation threshold, physics.md: |T_i| < mu_c R_i sum|f_n| blocks disc i (T_i = omega_i = 0),
/// in the default reading.
struct RotationThreshold {
  double mu_c = 0;
  ThresholdForceSum force_sum = ThresholdForceSum::sum_of_magnitudes;
  ThresholdTorque torque = ThresholdTorque::total;
  ThresholdLever lever = ThresholdLever::R_i;
  ThresholdReset reset = ThresholdReset::torque_and_omega;

  bool default_reading() const {
    return force_sum == ThresholdForceSum::sum_of_magnitudes && torque == ThresholdTorque::total &&
           lever == ThresholdLever::R_i && reset == ThresholdReset::torque_and_omega;
  }
};

/// The contact model of a stage. An absent block is a law that is not computed.
struct ContactModel {
  NormalLaw normal;
  std::optional<SpringLaw> tangential;
  std::optional<SpringLaw> rolling;
  std::optional<RotationThreshold> rotation_threshold;
};

enum class RadiusDistribution { uniform_mass, uniform_radius, monodisperse };

struct RadiusSpec {
  RadiusDistribution distribution = RadiusDistribution::uniform_mass;
  double min = 0.25;  ///< R_min (the only radius for monodisperse)
  double max = 1.0;   ///< R_max
};

/// One disc of an explicitly listed scene.
struct ListedDisc {
  Vec2 position{0, 0};
  double radius = 0;
  Vec2 velocity{0, 0};
  double angular_velocity = 0;
};

/// Where the discs come from: generated, listed, or a prepared packing.
struct Particles {
  double density = 1.0;  ///< areal density rho: m = rho pi R^2
  // generated
  std::int64_t count = 0;  ///< free discs (wall discs come on top)
  RadiusSpec radius;
  double initial_solid_fraction = 0.3;  ///< the dilute random start
  // listed
  std::vector<ListedDisc> discs;
  // prepared packing: a checkpoint (full state) or a trajectory frame (fresh springs)
  std::optional<std::string> from_file;  ///< the packing's path
  /// The discs come from a packing the caller names outside the scene and passes to
  /// run::make_simulation as its PackingSource (the service's particles.from_job).
  bool external_packing = false;
  std::optional<std::int64_t> frame;  ///< with a packing: that trajectory frame

  bool listed() const { return !discs.empty(); }
  bool from_packing() const { return from_file.has_value() || external_packing; }
};

enum class BoundaryType { periodic, lees_edwards, walls };

/// How the glued wall discs are built (each wall one row, centres on its centre line).
enum class WallDiscs {
  uniform,       ///< touching discs of wall_disc_radius (default: the grains' mean radius)
  polydisperse,  ///< touching discs with radii drawn like the grains': a rougher surface
};

/// Cell-height control for Lees-Edwards under pressure: M L_y'' = L_x (s_yy - s_conf) - g L_y'.
struct Barostat {
  std::optional<double> mass;     ///< M_b; default chosen by the engine (documented in api/)
  std::optional<double> damping;  ///< gamma_b; default critical-ish damping
};

struct Boundary {
  BoundaryType type = BoundaryType::periodic;
  std::optional<double> confining_pressure;   ///< sigma_conf
  std::optional<double> solid_fraction;       ///< lees_edwards at constant volume
  std::optional<Vec2> box;                    ///< [L_x, L_y] for listed discs
  double aspect_ratio = 1.0;                  ///< walls: L_z / L_x of the prepared sample
  std::optional<double> wall_disc_radius;     ///< walls: default the mean radius
  WallDiscs wall_discs = WallDiscs::uniform;  ///< walls: how the wall rows are built
  std::optional<double> wall_mass;            ///< walls: default the mass of the top wall's discs
  Barostat barostat;
};

enum class StageKind { compress, shear, relax, run };

/// Stop criteria of compress and relax (every one given must hold), or of shear.
struct StopCriteria {
  std::optional<double> kinetic_energy_per_disc;
  std::optional<double> pressure_tolerance;  ///< relative |p - sigma_conf| / sigma_conf
  /// shear: end once the run's observer declares the critical state (RunObserver::
  /// stage_may_end); the stage's strain is then the cap.
  bool critical_state = false;
  /// shear with critical_state: end only once mu*'s error bar over the window (3 standard
  /// errors, block averaged, as the analysis reports it) is at most this. A window the
  /// detector accepts early, on little data, can hold the peak and be wide.
  std::optional<double> mu_star_error;
};

struct Stage {
  StageKind kind = StageKind::run;
  StopCriteria until;
  std::optional<std::int64_t> max_steps;  ///< compress/relax: reaching it fails the run
  std::optional<double> solid_fraction;   ///< compress: to this solid fraction (else to pressure)
  std::optional<double> inertial_number;  ///< shear: gamma_dot = I sqrt(sigma/rho) / <d>
  std::optional<double> shear_rate;       ///< shear: gamma_dot directly
  std::optional<double> strain;           ///< shear: total strain of the stage
  std::optional<std::int64_t> steps;      ///< shear, relax, run
  std::optional<double> time;             ///< run
  /// The stage's contact model, already merged with the scene's (overrides resolved).
  std::optional<ContactModel> contact;
};

enum class Preset { none, fast, balanced, accurate };

struct Integration {
  std::optional<double> dt;                      ///< absolute time step
  std::optional<double> dt_fraction;             ///< of the estimated contact time t_c
  std::optional<double> characteristic_overlap;  ///< h* for the Hertz stiffness estimate
  /// h / R_ij that stops the run: 1 (h >= R_ij, at most the smaller radius) means discs
  /// passing through each other; h / R_ij > 0.1 only warns (diagnostic_limits).
  double max_overlap = 1.0;
  Preset preset = Preset::none;
  double skin = 0.0;  ///< Verlet skin; 0 = chosen by the engine (0.3 <R>)
};

enum class IntervalUnit { steps, strain, time, seconds };

struct Interval {
  IntervalUnit unit = IntervalUnit::steps;
  double value = 0;
};

/// What the trajectory stores; radius, mass, id and kind are always stored.
struct OutputFields {
  bool position = true;
  bool velocity = true;
  bool angle = true;
  bool angular_velocity = true;
  bool force = false;
  bool torque = false;
  bool contacts = false;
};

struct Output {
  std::optional<Interval> observables_every;
  std::optional<Interval> frames_every;
  std::optional<Interval> checkpoint_every;
  OutputFields fields;
};

struct Scene {
  std::string name;
  std::uint64_t seed = 1;
  Particles particles;
  ContactModel contact;
  Boundary boundary;
  std::vector<Stage> protocol;
  Integration integration;
  Output output;
};

const char* to_string(NormalModel m);
/// Every normal law the engine has, in its table's order (core/src/laws/normal_laws.h):
/// the names a scene may give contact.normal.model.
const std::vector<NormalModel>& normal_models();
const char* to_string(RadiusDistribution d);
const char* to_string(BoundaryType t);
const char* to_string(StageKind k);
const char* to_string(IntervalUnit u);
const char* to_string(Preset p);
const char* to_string(WallDiscs w);
const char* to_string(ThresholdForceSum v);
const char* to_string(ThresholdTorque v);
const char* to_string(ThresholdLever v);
const char* to_string(ThresholdReset v);

}  // namespace shearcell
