// The run: Velocity Verlet over the protocol's stages (physics.md "Integration",
// "Boundaries"), with the step as an explicit pipeline:
//   half kick -> drift (discs, walls, cell) -> wrap -> neighbour list -> force pass
//   -> rotation threshold -> half kick -> checks -> outputs.
#include "shearcell/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>

#include "cell_geometry.h"
#include "force_pass.h"
#include "measurement.h"
#include "message_number.h"
#include "neighbor_list.h"
#include "packing_generator.h"
#include "protocol_constants.h"
#include "random_stream.h"
#include "run_diagnostics.h"
#include "time_step.h"

namespace shearcell {

namespace {

using Clock = std::chrono::steady_clock;

/// How often (in steps) the stop criteria of compress and relax are evaluated.
constexpr std::int64_t kCriteriaEvery = 50;
/// Compression heats the packing (the cell does work on it); a background drag with this
/// time, in contact times, removes that heat, as the viscous damping of a preparation would.
constexpr double kCompressionDragContactTimes = 10;
/// Compression under pressure control ends after this many consecutive passed checks.
constexpr std::int32_t kConsecutiveChecks = 4;
/// Relative pressure tolerance of a compress stage whose `until` names none.
constexpr double kDefaultPressureTolerance = 0.05;

std::string format_double(double v) {
  return message_number(v);
}

}  // namespace

struct Simulation::Impl {
  Scene scene;
  EngineOptions options;
  DiscState d;
  CellState cell;
  RunCursor cursor;
  NeighborList list;
  RandomStream random;
  RunInfo info;
  std::optional<Failure> setup_failure;
  std::vector<std::size_t> top_wall;  ///< rows of the top wall discs

  double dt = 0, t_c = 0, skin = 0;
  double mean_diameter = 1, free_area = 0;
  std::int64_t n_free = 0;

  // stage configuration (derived, not state)
  LawParameters laws;
  ForcePassFn pass_forces = nullptr, pass_virial = nullptr, pass_record = nullptr;
  bool torque_active = false, spin_any = false;
  bool barostat_x = false, barostat_y = false;
  double shear_target_rate = 0;
  /// The observer declared the critical state of this shear stage (until.critical_state).
  /// Not in the cursor: a resumed run asks again at its next record.
  bool observer_ended_stage = false;

  // bookkeeping of the neighbour list (derived)
  std::vector<double> disp_x, disp_y;
  double max_disp2 = 0, box_motion = 0;

  PassTally tally;
  // diagnostics (not state: a resumed run balances from where it resumed)
  DiagnosticsTracker diag;
  double characteristic_overlap_ratio = 0;
  double previous_boundary_load[2] = {0, 0};  ///< wall force or LE shear stress sum
  bool have_boundary_load = false;
  double step_box_work = 0;

  Clock::time_point started;
  WorkerTeam* team = nullptr;  ///< set while run() is on its way

  explicit Impl(const Scene& s, EngineOptions o) : scene(s), options(o), random(s.seed) {}

  // ---------------------------------------------------------------- setup
  double confining() const { return scene.boundary.confining_pressure.value_or(0.0); }
  bool walls() const { return scene.boundary.type == BoundaryType::walls; }
  bool periodic_y() const { return !walls(); }

  CellGeometry geometry() const {
    CellGeometry g;
    g.lx = cell.lx;
    g.ly = cell.ly;
    g.periodic_y = periodic_y();
    g.offset = scene.boundary.type == BoundaryType::lees_edwards ? cell.le_offset : 0.0;
    g.shear_velocity =
        scene.boundary.type == BoundaryType::lees_edwards ? cell.shear_rate * cell.ly : 0.0;
    return g;
  }

  void derive_constants() {
    n_free = 0;
    free_area = 0;
    double diam = 0;
    top_wall.clear();
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] == DiscKind::top_wall) top_wall.push_back(i);
      if (d.kind[i] != DiscKind::free) continue;
      ++n_free;
      free_area += std::numbers::pi * d.radius[i] * d.radius[i];
      diam += 2 * d.radius[i];
    }
    mean_diameter = n_free ? diam / double(n_free) : 1.0;
    skin = scene.integration.skin > 0 ? scene.integration.skin : 0.3 * 0.5 * mean_diameter;
    disp_x.assign(d.size(), 0);
    disp_y.assign(d.size(), 0);
  }

  bool check_cell() {
    double r_max = 0;
    for (double r : d.radius) r_max = std::max(r_max, r);
    const double need = 2 * (2 * r_max + skin);
    if (cell.lx < need || (periodic_y() && cell.ly < need)) {
      setup_failure = Failure{"invalid_scene",
                              "the cell (" + format_double(cell.lx) + " x " +
                                  format_double(periodic_y() ? cell.ly : 0) +
                                  ") is too small for discs of radius " + format_double(r_max) +
                                  ": each periodic length must be at least " + format_double(need),
                              std::nullopt, std::nullopt, "enlarge boundary.box or use more discs"};
      return false;
    }
    return true;
  }

  /// "hertz+tangential" for one law set; "compress: hertz; shear: hertz+tangential" when
  /// the stages differ.
  std::string describe_laws() const {
    auto one = [](const ContactModel& m) {
      const LawParameters p = LawParameters::from(m);
      std::string reading;
      if (p.has_threshold && !p.threshold.default_reading()) {
        reading = std::string("(") + to_string(p.threshold.force_sum) + "," +
                  to_string(p.threshold.torque) + "," + to_string(p.threshold.lever) + "," +
                  to_string(p.threshold.reset) + ")";
      }
      return std::string(to_string(p.normal_model)) + (p.has_tangential ? "+tangential" : "") +
             (p.has_rolling ? "+rolling" : "") + (p.has_threshold ? "+threshold" + reading : "");
    };
    std::vector<std::string> per_stage;
    for (const auto& st : scene.protocol)
      per_stage.push_back(one(st.contact ? *st.contact : scene.contact));
    const bool uniform = std::all_of(per_stage.begin(), per_stage.end(),
                                     [&](const std::string& x) { return x == per_stage[0]; });
    if (per_stage.empty()) return one(scene.contact);
    if (uniform) return per_stage[0];
    std::string text;
    for (std::size_t k = 0; k < per_stage.size(); ++k)
      text +=
          (k ? "; " : "") + std::string(to_string(scene.protocol[k].kind)) + ": " + per_stage[k];
    return text;
  }

  std::vector<std::string> scene_warnings() const {
    std::vector<std::string> out;
    const auto omega_only = [](const ContactModel& m) {
      return m.rotation_threshold && m.rotation_threshold->reset == ThresholdReset::omega_only;
    };
    bool any = omega_only(scene.contact);
    for (const auto& st : scene.protocol) any = any || (st.contact && omega_only(*st.contact));
    if (any)
      out.emplace_back(
          "contact.rotation_threshold.reset = omega_only keeps the torque of a blocked disc, so "
          "it spins up by about T dt / J each step: the threshold acts as a rotational viscosity "
          "that changes with dt; check the result at a smaller integration.dt_fraction");
    return out;
  }

  void finish_setup(bool fresh_start) {
    derive_constants();
    if (d.size() == 0 && !setup_failure)
      setup_failure = Failure{"invalid_scene", "the scene has no discs", std::nullopt, std::nullopt,
                              "give particles.count or particles.discs"};
    if (setup_failure || !check_cell()) return;
    const TimeStepChoice ts = choose_time_step(scene, d);
    if (fresh_start) {
      if (ts.failure) {
        setup_failure = ts.failure;
        return;
      }
      dt = ts.dt;
      t_c = ts.t_c;
      cursor.next_observables = 0;
      cursor.next_frame = 0;
      cursor.next_checkpoint = 0;
    }
    info.t_c = t_c;
    info.dt = dt;
    info.dt_over_t_c = t_c > 0 ? dt / t_c : 0;
    // A resumed run keeps its stored t_c; the spring periods depend on the radii only.
    ModePeriods periods = ts.periods;
    periods.normal = t_c;
    info.t_tangential = periods.tangential;
    info.t_rolling = periods.rolling;
    info.t_damping = periods.damping;
    info.time_step_period = periods.shortest();
    info.time_step_mode = periods.shortest_mode();
    characteristic_overlap_ratio = ts.characteristic_overlap_ratio;
    info.disc_count = static_cast<std::int64_t>(d.size());
    info.free_disc_count = n_free;
    info.contact_laws = describe_laws();
    info.warnings = scene_warnings();
    list.build(d, geometry(), skin, false);
  }

  void start_fresh() {
    GeneratedPacking packing = generate_packing(scene, random);
    if (packing.failure) {
      setup_failure = packing.failure;
      return;
    }
    d = std::move(packing.discs);
    cell = packing.cell;
    finish_setup(true);
    if (setup_failure) return;
    configure_stage();
    initial_force_pass();
  }

  void start_from_packing(const Snapshot& packing, bool fresh_springs) {
    d = packing.discs;
    cell = packing.cell;
    finish_setup(true);
    if (setup_failure) return;
    if (!fresh_springs) list.import_springs(packing.springs);
    configure_stage();
    initial_force_pass();
  }

  void resume_from(const Snapshot& s) {
    d = s.discs;
    cell = s.cell;
    cursor = s.cursor;
    dt = s.dt;
    t_c = s.t_c;
    random.restore(s.rng_state);
    finish_setup(false);
    if (setup_failure) return;
    list.import_springs(s.springs);
    configure_stage();  // forces, torques and blocked flags come from the snapshot
  }

  void initial_force_pass() {
    pass_virial(d, list, geometry(), laws, dt, tally, nullptr);
    apply_threshold();
    update_cell_forces();
  }

  // ---------------------------------------------------------------- stages
  const Stage* stage() const {
    return cursor.stage_index < static_cast<int>(scene.protocol.size())
               ? &scene.protocol[static_cast<std::size_t>(cursor.stage_index)]
               : nullptr;
  }

  double stage_shear_rate(const Stage& st) const {
    if (st.shear_rate) return *st.shear_rate;
    if (st.inertial_number && confining() > 0)
      return *st.inertial_number * std::sqrt(confining() / scene.particles.density) / mean_diameter;
    return 0;
  }

  /// Derived settings of the current stage (idempotent: also used after a resume).
  void configure_stage() {
    const Stage* st = stage();
    const ContactModel& model = st && st->contact ? *st->contact : scene.contact;
    laws = LawParameters::from(model);
    pass_forces = select_force_pass(laws, PassMode::forces);
    pass_virial = select_force_pass(laws, PassMode::virial);
    pass_record = select_force_pass(laws, PassMode::record);
    torque_active = laws.makes_torque();
    spin_any = torque_active ||
               std::any_of(d.omega.begin(), d.omega.end(), [](double w) { return w != 0; });
    const bool pressure = confining() > 0 && !walls();
    const StageKind kind = st ? st->kind : StageKind::run;
    barostat_x = pressure && kind == StageKind::compress && cursor.compress_phase >= 1;
    barostat_y = pressure && (kind == StageKind::shear || kind == StageKind::relax ||
                              (kind == StageKind::compress && cursor.compress_phase >= 1));
    shear_target_rate = st && kind == StageKind::shear ? stage_shear_rate(*st) : 0.0;
  }

  /// One-time changes when a stage begins (not repeated on resume).
  void enter_stage() {
    const Stage* st = stage();
    cursor.stage_step = 0;
    cursor.stage_time = 0;
    cursor.stage_strain = 0;
    observer_ended_stage = false;
    cursor.compress_phase = 0;
    configure_stage();
    // Impose the new streaming profile on top of what the discs already have, so a shear
    // starts near its steady flow instead of from a shock at the boundary.
    const double old_rate = cell.shear_rate;
    const double new_rate = st && st->kind == StageKind::shear ? shear_target_rate : 0.0;
    if (st && st->kind == StageKind::shear) {
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (d.kind[i] != DiscKind::free) continue;
        const double y_rel = walls() ? d.y[i] - cell.bottom_y - 0.5 * (cell.top_y - cell.bottom_y)
                                     : d.y[i] - 0.5 * cell.ly;
        d.vx[i] += (new_rate - old_rate) * y_rel;
      }
    }
    cell.shear_rate = new_rate;
    if (walls()) {
      const double gap = cell.top_y - cell.bottom_y;
      // The bottom wall is fixed; the profile above is relative to the middle, so shift
      // the grains by half the wall speed to match v = V (y - y_bottom) / L_z.
      if (st && st->kind == StageKind::shear) {
        for (std::size_t i = 0; i < d.size(); ++i)
          if (d.kind[i] == DiscKind::free) d.vx[i] += 0.5 * (new_rate - old_rate) * gap;
      }
      cell.top_vx = new_rate * gap;
      for (std::size_t i : top_wall) d.vx[i] = cell.top_vx;
    }
  }

  bool stage_done(const Stage& st) {
    switch (st.kind) {
      case StageKind::shear:
        if (observer_ended_stage) return true;
        if (st.strain) return cursor.stage_strain >= *st.strain * (1 - 1e-12);
        return st.steps && cursor.stage_step >= *st.steps;
      case StageKind::run:
        if (st.steps) return cursor.stage_step >= *st.steps;
        return st.time && cursor.stage_time >= *st.time * (1 - 1e-12);
      case StageKind::relax:
        if (st.steps && cursor.stage_step >= *st.steps) return true;
        return cursor.stage_step % kCriteriaEvery == 0 && criteria_met(st);
      case StageKind::compress:
        return compression_done(st);
    }
    return true;
  }

  /// compress and relax end on criteria; max_steps caps them, and reaching it is a failure
  /// that says which criterion did not hold.
  std::optional<Failure> stage_cap_reached(const Stage& st) const {
    if (st.kind != StageKind::compress && st.kind != StageKind::relax) return std::nullopt;
    if (!st.max_steps || cursor.stage_step < *st.max_steps) return std::nullopt;
    Failure f;
    f.kind = "resource_limit";
    f.step = cursor.step;
    f.message = std::string(to_string(st.kind)) + " stage " + std::to_string(cursor.stage_index) +
                " reached max_steps = " + std::to_string(*st.max_steps) +
                " before its criteria held: kinetic energy per disc " +
                format_double(kinetic_energy_per_disc());
    if (confining() > 0)
      f.message +=
          ", pressure " + format_double(held_pressure()) + " for " + format_double(confining());
    if (st.kind == StageKind::compress)
      f.message += ", solid fraction " + format_double(current_solid_fraction());
    f.hint =
        "raise max_steps, loosen until.kinetic_energy_per_disc or until.pressure_tolerance, "
        "or compress without friction (a stage contact override) for a faster start";
    return f;
  }

  bool pressure_target(const Stage& st) const {
    return !st.solid_fraction && !scene.boundary.solid_fraction;
  }

  bool target_reached(const Stage& st) const {
    if (st.solid_fraction) return current_solid_fraction() >= *st.solid_fraction * (1 - 1e-9);
    if (scene.boundary.solid_fraction)
      return current_solid_fraction() >= *scene.boundary.solid_fraction * (1 - 1e-9);
    return cursor.compress_phase >= 1;
  }

  /// Compress ends once the target is reached and the criteria hold. Under pressure control
  /// they must hold on kConsecutiveChecks checks in a row (compress_phase - 1 counts them),
  /// so a momentary pressure spike in a loose packing does not end it.
  bool compression_done(const Stage& st) {
    if (!target_reached(st) || cursor.stage_step % kCriteriaEvery != 0) return false;
    if (!criteria_met(st)) {
      if (pressure_target(st)) cursor.compress_phase = 1;
      return false;
    }
    if (!pressure_target(st)) return true;
    return ++cursor.compress_phase > kConsecutiveChecks;
  }

  bool criteria_met(const Stage& st) const {
    const auto& u = st.until;
    if (u.kinetic_energy_per_disc && kinetic_energy_per_disc() > *u.kinetic_energy_per_disc)
      return false;
    double tolerance = u.pressure_tolerance.value_or(0);
    if (st.kind == StageKind::compress && pressure_target(st) && !u.pressure_tolerance)
      tolerance = kDefaultPressureTolerance;
    if (tolerance > 0 && confining() > 0 &&
        std::abs(held_pressure() - confining()) > tolerance * confining())
      return false;
    return true;
  }

  double current_solid_fraction() const {
    return free_area / cell_volume(cell, scene.boundary.type);
  }

  double held_pressure() const {
    return walls() ? cell.wall_fy / cell.lx : 0.5 * (cell.stress_xx + cell.stress_yy);
  }

  double kinetic_energy_per_disc() const {
    double e = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      const double ux = d.vx[i] - streaming_velocity(cell, scene.boundary.type, d.y[i]);
      e += 0.5 * d.mass[i] * (ux * ux + d.vy[i] * d.vy[i]) +
           0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
    }
    return n_free ? e / double(n_free) : 0.0;
  }

  // ---------------------------------------------------------------- the step
  double barostat_mass() const {
    if (scene.boundary.barostat.mass) return *scene.boundary.barostat.mass;
    // One row of discs: the cell then responds on the time scale of the grains.
    return scene.particles.density * std::numbers::pi * 0.25 * mean_diameter * mean_diameter *
           cell.lx / mean_diameter;
  }
  double barostat_damping() const {
    if (scene.boundary.barostat.damping) return *scene.boundary.barostat.damping;
    return barostat_mass() / (20 * (t_c > 0 ? t_c : dt * 50));
  }

  /// Compress phase 0: shrink towards the target at a fixed strain rate.
  void compress_at_rate(const Stage& st) {
    double rate = kCompressionRatePerContactTime / contact_time();
    if (pressure_target(st) && confining() > 0) {
      // Slow down as the load builds up, so the packing is not driven past its target.
      const double load = walls() ? cell.stress_yy : 0.5 * (cell.stress_xx + cell.stress_yy);
      rate *= std::clamp(1 - load / confining(), 0.05, 1.0);
    }
    const double factor = std::exp(-rate * dt);
    if (walls()) {
      // Lower the top wall and move the grains with it affinely (like a deforming cell),
      // so that closing the gap gives no grain an impact speed.
      const double gap = cell.top_y - cell.bottom_y;
      for (std::size_t i = 0; i < d.size(); ++i)
        if (d.kind[i] == DiscKind::free) d.y[i] = cell.bottom_y + (d.y[i] - cell.bottom_y) * factor;
      cell.top_vy = -(1 - factor) * gap / dt;  // move_walls() applies it to the wall
      box_motion += (1 - factor) * gap;
      return;
    }
    double target_area = 0;
    if (st.solid_fraction)
      target_area = free_area / *st.solid_fraction;
    else if (scene.boundary.solid_fraction)
      target_area = free_area / *scene.boundary.solid_fraction;
    const double area = cell.lx * cell.ly;
    double f = factor;
    if (target_area > 0) f = std::max(f, std::sqrt(target_area / area));
    if (f >= 1) return;
    const double old_lx = cell.lx, old_ly = cell.ly;
    for (std::size_t i = 0; i < d.size(); ++i) {
      d.x[i] *= f;
      d.y[i] *= f;
    }
    cell.lx *= f;
    cell.ly *= f;
    cell.le_offset *= f;
    box_motion += (old_lx - cell.lx) + (old_ly - cell.ly);
  }

  void scale_box(double new_lx, double new_ly) {
    const double sx = new_lx / cell.lx, sy = new_ly / cell.ly;
    // Scaling every distance by s changes the contact energy by -sum f . (s - 1) d.
    step_box_work -= tally.virial[0][0] * (sx - 1) + tally.virial[1][1] * (sy - 1);
    for (std::size_t i = 0; i < d.size(); ++i) {
      d.x[i] *= sx;
      d.y[i] *= sy;
    }
    box_motion += std::abs(new_lx - cell.lx) + std::abs(new_ly - cell.ly);
    cell.le_offset *= sx;
    cell.lx = new_lx;
    cell.ly = new_ly;
  }

  void barostat_kick(double half) {
    const double m = barostat_mass(), g = barostat_damping();
    if (barostat_x)
      cell.lx_velocity +=
          half * (cell.ly * (cell.stress_xx - confining()) - g * cell.lx_velocity) / m;
    if (barostat_y)
      cell.ly_velocity +=
          half * (cell.lx * (cell.stress_yy - confining()) - g * cell.ly_velocity) / m;
  }

  void top_wall_kick(double half) {
    if (!walls() || (cursor.compress_phase == 0 && stage() && stage()->kind == StageKind::compress))
      return;
    cell.top_vy += half * (cell.wall_fy - confining() * cell.lx) / cell.top_mass;
  }

  void move_walls() {
    if (!walls()) return;
    cell.top_y += cell.top_vy * dt;
    cell.top_x += cell.top_vx * dt;
    // Wall discs advance incrementally (not from a reference position), so a state restored
    // from a snapshot moves exactly as the original did.
    for (const std::size_t i : top_wall) {
      double x = d.x[i] + cell.top_vx * dt;
      if (x >= cell.lx || x < 0) x -= cell.lx * std::floor(x / cell.lx);
      disp_x[i] += cell.top_vx * dt;
      disp_y[i] += cell.top_vy * dt;
      max_disp2 = std::max(max_disp2, disp_x[i] * disp_x[i] + disp_y[i] * disp_y[i]);
      d.x[i] = x;
      d.y[i] = cell.top_y;
      d.vx[i] = cell.top_vx;
      d.vy[i] = cell.top_vy;
    }
  }

  void wrap_discs() {
    const bool le = scene.boundary.type == BoundaryType::lees_edwards;
    const double lx = cell.lx, ly = cell.ly;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      if (periodic_y()) {
        if (d.y[i] >= ly) {
          d.y[i] -= ly;
          if (le) {
            d.x[i] -= cell.le_offset;
            d.vx[i] -= cell.shear_rate * ly;
          }
        } else if (d.y[i] < 0) {
          d.y[i] += ly;
          if (le) {
            d.x[i] += cell.le_offset;
            d.vx[i] += cell.shear_rate * ly;
          }
        }
      }
      if (d.x[i] >= lx || d.x[i] < 0) d.x[i] -= lx * std::floor(d.x[i] / lx);
    }
  }

  void apply_threshold() {
    d.contact_torque = d.torque;
    if (!laws.has_threshold) return;
    const RotationThreshold& reading = laws.threshold;
    const double mu_c = reading.mu_c;
    const bool zero_torque = reading.reset != ThresholdReset::omega_only;
    const bool zero_omega = reading.reset != ThresholdReset::torque_only;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      const double torque = laws.rolling_apart ? d.torque[i] - d.rolling_torque[i] : d.torque[i];
      const double sum = laws.normal_vector ? std::hypot(d.normal_vector_x[i], d.normal_vector_y[i])
                                            : d.normal_sum[i];
      const double resistance = laws.lever_r_ij ? sum : d.radius[i] * sum;
      const bool block = std::abs(torque) < mu_c * resistance;
      d.blocked[i] = block;
      if (block) {
        if (zero_torque) d.torque[i] = 0;
        if (zero_omega) d.omega[i] = 0;
      }
    }
  }

  void update_cell_forces() {
    if (walls()) {
      double fx = 0, fy = 0, bx = 0, by = 0;
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (d.kind[i] == DiscKind::top_wall) {
          fx += d.fx[i];
          fy += d.fy[i];
        } else if (d.kind[i] == DiscKind::bottom_wall) {
          bx += d.fx[i];
          by += d.fy[i];
        }
      }
      cell.wall_fx = fx;
      cell.wall_fy = fy;
      cell.bottom_fx = bx;
      cell.bottom_fy = by;
    }
  }

  /// Total stress xx, yy of the last pass, for the barostat and the pressure criteria.
  void update_cell_stress() {
    double kxx = 0, kyy = 0;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      const double ux = d.vx[i] - streaming_velocity(cell, scene.boundary.type, d.y[i]);
      kxx += d.mass[i] * ux * ux;
      kyy += d.mass[i] * d.vy[i] * d.vy[i];
    }
    const double v = cell_volume(cell, scene.boundary.type);
    cell.stress_xx = (tally.virial[0][0] + kxx) / v;
    cell.stress_yy = (tally.virial[1][1] + kyy) / v;
  }

  // ---------------------------------------------------------------- diagnostics
  bool lees_edwards_shear() const {
    return scene.boundary.type == BoundaryType::lees_edwards && cell.shear_rate != 0;
  }

  double rotational_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d.kind[i] == DiscKind::free) e += 0.5 * d.inertia[i] * d.omega[i] * d.omega[i];
    return e;
  }

  /// Kinetic energy (about the streaming profile for Lees-Edwards, whose wrap changes the
  /// lab-frame velocity) and the energy stored in the contacts.
  HeldEnergy held_energy() const {
    HeldEnergy e;
    const bool le = scene.boundary.type == BoundaryType::lees_edwards;
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      const double ux = d.vx[i] - (le ? streaming_velocity(cell, scene.boundary.type, d.y[i]) : 0);
      e.kinetic += 0.5 * d.mass[i] * (ux * ux + d.vy[i] * d.vy[i]);
    }
    e.kinetic += rotational_energy();
    e.elastic = contact_elastic_energy(d, list, geometry(), laws);
    return e;
  }

  /// Work the boundaries did on the grains in the step just taken (trapezoidal in the load):
  /// the top wall through its contacts; the Lees-Edwards images through the shear stress,
  /// -gamma_dot (sum f_x d_y + sum m u_x u_y) dt; the barostat through the box scaling.
  double boundary_work_of_step() {
    double load[2] = {0, 0}, work = step_box_work;
    if (walls()) {
      load[0] = cell.wall_fx;
      load[1] = cell.wall_fy;
    } else if (lees_edwards_shear()) {
      double kinetic_xy = 0;
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (d.kind[i] != DiscKind::free) continue;
        kinetic_xy +=
            d.mass[i] * (d.vx[i] - streaming_velocity(cell, scene.boundary.type, d.y[i])) * d.vy[i];
      }
      load[0] = tally.virial[0][1] + kinetic_xy;
    }
    const double mean[2] = {
        have_boundary_load ? 0.5 * (previous_boundary_load[0] + load[0]) : load[0],
        have_boundary_load ? 0.5 * (previous_boundary_load[1] + load[1]) : load[1]};
    if (walls())
      work -= (mean[0] * cell.top_vx + mean[1] * cell.top_vy) * dt;  // wall velocity of the drift
    else if (lees_edwards_shear())
      work -= cell.shear_rate * mean[0] * dt;
    previous_boundary_load[0] = load[0];
    previous_boundary_load[1] = load[1];
    have_boundary_load = true;
    return work;
  }

  /// The balance covers every stage but compress (drag and affine moves are preparation).
  void begin_balance() {
    const Stage* st = stage();
    if (!st || st->kind == StageKind::compress) return;
    have_boundary_load = false;
    diag.begin_stage(held_energy());
  }

  void start_diagnostics() {
    PeriodModel periods;
    periods.dt = dt;
    periods.t_c = t_c;
    periods.t_tangential = info.t_tangential;
    periods.t_rolling = info.t_rolling;
    periods.t_damping = info.t_damping;
    periods.time_step_mode = info.time_step_mode;
    periods.hertz = scene.contact.normal.model == NormalModel::hertz;
    periods.characteristic_overlap_ratio = characteristic_overlap_ratio;
    // An energy too small to judge: every disc moving by 1e-6 of its radius per period.
    double floor = 0;
    const double period = info.time_step_period > 0 ? info.time_step_period : 50 * dt;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d.kind[i] == DiscKind::free) {
        const double v = 1e-6 * d.radius[i] / period;
        floor += 0.5 * d.mass[i] * v * v;
      }
    diag.start(cursor.step, periods, floor);
  }

  /// Advances one step; returns a failure when the state went bad.
  std::optional<Failure> step(bool record) {
    const Stage* st = stage();
    const double half = 0.5 * dt;
    const std::size_t n = d.size();
    double* x = d.x.data();
    double* y = d.y.data();
    double* vx = d.vx.data();
    double* vy = d.vy.data();
    double* w = d.omega.data();
    double* th = d.angle.data();
    const double* fx = d.fx.data();
    const double* fy = d.fy.data();
    const double* tq = d.torque.data();
    const double* im = d.inv_mass.data();
    const double* ij = d.inv_inertia.data();

    // 1. half kick and drift of the free discs
    for (std::size_t i = 0; i < n; ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      vx[i] += fx[i] * im[i] * half;
      vy[i] += fy[i] * im[i] * half;
      const double ddx = vx[i] * dt, ddy = vy[i] * dt;
      x[i] += ddx;
      y[i] += ddy;
      disp_x[i] += ddx;
      disp_y[i] += ddy;
      max_disp2 = std::max(max_disp2, disp_x[i] * disp_x[i] + disp_y[i] * disp_y[i]);
    }
    if (torque_active)
      for (std::size_t i = 0; i < n; ++i) w[i] += tq[i] * ij[i] * half;
    if (spin_any)
      for (std::size_t i = 0; i < n; ++i) th[i] += w[i] * dt;

    // 2. walls and cell
    const bool compressing = st && st->kind == StageKind::compress && cursor.compress_phase == 0;
    if (compressing) compress_at_rate(*st);
    top_wall_kick(half);
    move_walls();
    if (scene.boundary.type == BoundaryType::lees_edwards && cell.shear_rate != 0) {
      const double shift = cell.shear_rate * cell.ly * dt;
      cell.le_offset += shift;
      cell.le_offset -= cell.lx * std::floor(cell.le_offset / cell.lx);
      box_motion += std::abs(shift);
    }
    if (barostat_x || barostat_y) {
      barostat_kick(half);
      scale_box(cell.lx + cell.lx_velocity * dt * barostat_x,
                cell.ly + cell.ly_velocity * dt * barostat_y);
    }
    wrap_discs();

    // 3. neighbour list
    if (list.stale(std::sqrt(max_disp2), box_motion)) {
      list.build(d, geometry(), skin, true);
      std::fill(disp_x.begin(), disp_x.end(), 0.0);
      std::fill(disp_y.begin(), disp_y.end(), 0.0);
      max_disp2 = 0;
      box_motion = 0;
    }

    // 4. forces, threshold
    const bool balance = diag.balancing();
    const bool need_virial = barostat_x || barostat_y || compressing || record ||
                             (st && st->until.pressure_tolerance) ||
                             (balance && lees_edwards_shear());
    (record        ? pass_record
     : need_virial ? pass_virial
                   : pass_forces)(d, list, geometry(), laws, dt, tally, team);
    const double spin_before = balance && laws.has_threshold ? rotational_energy() : 0.0;
    apply_threshold();
    update_cell_forces();
    if (balance) {
      // The threshold's reset of the spin is dissipation too.
      const double blocked = laws.has_threshold ? spin_before - rotational_energy() : 0.0;
      diag.add_step(boundary_work_of_step(), tally.dissipated + blocked);
    }
    step_box_work = 0;

    // 5. second half kick
    double check = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      vx[i] += fx[i] * im[i] * half;
      vy[i] += fy[i] * im[i] * half;
      check += vx[i] + vy[i];
    }
    if (torque_active)
      for (std::size_t i = 0; i < n; ++i) w[i] += tq[i] * ij[i] * half;
    if (st && st->kind == StageKind::compress) apply_compression_drag();
    if (need_virial) update_cell_stress();
    if (barostat_x || barostat_y) barostat_kick(half);
    top_wall_kick(half);
    if (walls())
      for (std::size_t i : top_wall) d.vy[i] = cell.top_vy;

    // 6. checks, where they cost nothing
    if (!std::isfinite(check) || !std::isfinite(cell.top_y) || !std::isfinite(cell.ly))
      return instability_nonfinite();
    if (tally.max_overlap_ratio > scene.integration.max_overlap) return instability_overlap();
    if (compressing && compress_target_met(*st)) {
      // Hand over to pressure control at rest, so the closing speed does not overshoot.
      cursor.compress_phase = 1;
      cell.top_vy = 0;
      configure_stage();
    }
    return std::nullopt;
  }

  void apply_compression_drag() {
    const double factor = std::exp(-dt / (kCompressionDragContactTimes * contact_time()));
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (d.kind[i] != DiscKind::free) continue;
      d.vx[i] *= factor;
      d.vy[i] *= factor;
      d.omega[i] *= factor;
    }
  }

  /// The estimated contact time, or 50 steps where the scene gives no way to estimate it.
  double contact_time() const { return t_c > 0 ? t_c : 50 * dt; }

  bool compress_target_met(const Stage& st) const {
    if (st.solid_fraction || scene.boundary.solid_fraction) return target_reached(st);
    // The bulk stress, not the wall force: a grain caught by the closing wall must not count.
    if (walls()) return cell.stress_yy >= confining();
    return 0.5 * (cell.stress_xx + cell.stress_yy) >= confining();
  }

  std::string time_step_hint() const {
    return "either the time step is too large for the stiffness (dt/t_c = " +
           format_double(info.dt_over_t_c) +
           "): lower integration.dt_fraction or integration.dt; or the packing is loaded beyond "
           "what contact.normal.stiffness allows (a dense constant-volume cell): stiffen the "
           "contacts, lower the solid fraction, or raise integration.max_overlap";
  }

  Failure instability_overlap() const {
    Failure f;
    f.kind = "numerical_instability";
    f.step = cursor.step + 1;
    f.disc = tally.worst_i;
    f.message =
        "overlap h/R_ij = " + format_double(tally.max_overlap_ratio) + " between discs " +
        std::to_string(tally.worst_i) + " and " + std::to_string(tally.worst_j) +
        " exceeds integration.max_overlap = " + format_double(scene.integration.max_overlap);
    if (tally.max_overlap_ratio >= 1)
      f.message += ": the discs are passing through each other (h >= R_ij)";
    f.hint = time_step_hint();
    return f;
  }

  Failure instability_nonfinite() const {
    Failure f;
    f.kind = "numerical_instability";
    f.step = cursor.step + 1;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (!std::isfinite(d.vx[i] + d.vy[i] + d.x[i] + d.y[i])) {
        f.disc = static_cast<std::int64_t>(i);
        break;
      }
    f.message = "the state became non-finite (NaN or infinity)";
    f.hint = time_step_hint();
    return f;
  }

  // ---------------------------------------------------------------- outputs
  double clock(IntervalUnit unit, double wall_seconds) const {
    switch (unit) {
      case IntervalUnit::steps:
        return double(cursor.step);
      case IntervalUnit::strain:
        return cursor.strain;
      case IntervalUnit::time:
        return cursor.time;
      case IntervalUnit::seconds:
        return wall_seconds;
    }
    return 0;
  }

  Interval observables_interval() const {
    return scene.output.observables_every.value_or(
        Interval{IntervalUnit::steps, kDefaultObservablesSteps});
  }

  /// Is an output due once the next step has been taken? (decides the pass mode)
  bool due_after_step(const std::optional<Interval>& interval, double next) const {
    if (!interval) return false;
    double c = 0;
    const Stage* st = stage();
    switch (interval->unit) {
      case IntervalUnit::steps:
        c = double(cursor.step + 1);
        break;
      case IntervalUnit::strain:
        c = cursor.strain + step_strain(st);
        break;
      case IntervalUnit::time:
        c = cursor.time + dt;
        break;
      case IntervalUnit::seconds:
        return false;
    }
    return c >= next * (1 - 1e-12);
  }

  double step_strain(const Stage* st) const {
    if (!st || st->kind != StageKind::shear) return 0;
    if (walls()) {
      const double gap = cell.top_y - cell.bottom_y;
      return gap > 0 ? cell.top_vx * dt / gap : 0;
    }
    return cell.shear_rate * dt;
  }

  static void advance_next(double& next, const Interval& interval, double clock_now) {
    while (next <= clock_now * (1 + 1e-12) + 1e-300) next += interval.value;
  }

  MeasureContext measure_context() const {
    return {scene.boundary.type, confining(), scene.particles.density, mean_diameter,
            laws.has_tangential};
  }

  ObservableRecord make_record(const PassTally& measured) const {
    ObservableRecord r = measure_observables(d, cell, measured, measure_context());
    r.step = cursor.step;
    r.time = cursor.time;
    r.strain = cursor.strain;
    const Stage* st = stage();
    r.stage = st ? to_string(st->kind) : "end";
    r.stage_index = cursor.stage_index;
    return r;
  }

  void emit_observables(RunObserver& obs) {
    const ObservableRecord r = make_record(tally);
    diag.add_record(r);
    obs.on_observables(r);
    const Stage* st = stage();
    if (st && st->kind == StageKind::shear) obs.on_contact_forces(r, tally.forces);
    if (st && st->until.critical_state && obs.stage_may_end(r)) observer_ended_stage = true;
    ++cursor.observables_written;
    cursor.last_record_step = cursor.step;
  }

  void emit_frame(RunObserver& obs) {
    Frame f{cursor.frames_written,
            cursor.step,
            cursor.time,
            d,
            cell,
            scene.output.fields.contacts ? &tally.forces : nullptr};
    obs.on_frame(f);
    ++cursor.frames_written;
  }

  /// A recording pass over the state as it is, on copies: the pass advances springs.
  PassTally record_now() const {
    NeighborList copy = list;
    DiscState scratch = d;
    PassTally fresh;
    pass_record(scratch, copy, geometry(), laws, dt, fresh, nullptr);
    return fresh;
  }

  /// Makes the tally describe the current state (for outputs outside the schedule).
  void refresh_tally() { tally = record_now(); }

  void outputs(RunObserver& obs, bool recorded, double wall_s) {
    const Interval oi = observables_interval();
    if (recorded && clock(oi.unit, wall_s) >= cursor.next_observables * (1 - 1e-12)) {
      emit_observables(obs);
      advance_next(cursor.next_observables, oi, clock(oi.unit, wall_s));
    }
    const auto& fi = scene.output.frames_every;
    if (fi && recorded && clock(fi->unit, wall_s) >= cursor.next_frame * (1 - 1e-12)) {
      emit_frame(obs);
      advance_next(cursor.next_frame, *fi, clock(fi->unit, wall_s));
    }
    const auto& ci = scene.output.checkpoint_every;
    if (ci && clock(ci->unit, wall_s) >= cursor.next_checkpoint) {
      advance_next(cursor.next_checkpoint, *ci, clock(ci->unit, wall_s));
      obs.on_checkpoint(snapshot());
    }
  }

  // ---------------------------------------------------------------- progress
  std::int64_t estimated_stage_steps(const Stage& st) const {
    const double rate = std::abs(stage_shear_rate(st));
    switch (st.kind) {
      case StageKind::shear:
        if (st.steps) return *st.steps;
        return rate > 0 && st.strain ? std::int64_t(*st.strain / (rate * dt)) : 0;
      case StageKind::run:
        if (st.steps) return *st.steps;
        return st.time ? std::int64_t(*st.time / dt) : 0;
      case StageKind::relax:
        return st.steps.value_or(10000);
      case StageKind::compress: {
        const double r = kCompressionRatePerContactTime / contact_time();
        const double target =
            st.solid_fraction.value_or(scene.boundary.solid_fraction.value_or(0.84));
        const double now = std::max(1e-6, current_solid_fraction());
        const double strain = std::max(0.0, 0.5 * std::log(target / now));
        return std::int64_t(strain / (r * dt)) + 5000;
      }
    }
    return 0;
  }

  Progress progress(double wall_s, double rate) const {
    Progress p;
    const Stage* st = stage();
    p.stage = st ? to_string(st->kind) : "end";
    p.stage_index = cursor.stage_index;
    p.stage_count = static_cast<int>(scene.protocol.size());
    p.step = cursor.step;
    std::int64_t total = cursor.step;
    for (std::size_t k = static_cast<std::size_t>(std::max(0, cursor.stage_index));
         k < scene.protocol.size(); ++k) {
      const Stage& later = scene.protocol[k];
      const auto est = estimated_stage_steps(later);
      const bool open_ended =
          later.kind == StageKind::compress || (later.kind == StageKind::relax && !later.steps);
      // An open-ended stage that outlives its estimate is assumed a quarter from its end.
      const auto left = open_ended
                            ? std::max<std::int64_t>(est - cursor.stage_step, cursor.stage_step / 4)
                            : std::max<std::int64_t>(est - cursor.stage_step, 0);
      total += static_cast<int>(k) == cursor.stage_index ? left : est;
    }
    p.total_steps = total;
    p.strain = cursor.strain;
    double target = 0;
    for (const auto& s : scene.protocol)
      if (s.kind == StageKind::shear && s.strain) target += *s.strain;
    p.target_strain = target;
    p.fraction = total > 0 ? std::min(1.0, double(cursor.step) / double(total)) : 0.0;
    p.sim_time = cursor.time;
    p.wall_elapsed_s = wall_s;
    p.steps_per_second = rate;
    p.eta_s = rate > 0 ? double(total - cursor.step) / rate : -1;
    return p;
  }

  // ---------------------------------------------------------------- run
  RunResult run(RunObserver& obs, const CancelToken& cancel) {
    if (setup_failure) {
      RunResult result;
      result.info = info;
      result.status = RunStatus::failed;
      result.failure = setup_failure;
      result.cursor = cursor;
      return result;
    }
    start_diagnostics();
    RunResult result = run_protocol(obs, cancel);
    if (diag.balancing()) diag.end_stage(held_energy());
    result.diagnostics = diag.finish();
    return result;
  }

  RunResult run_protocol(RunObserver& obs, const CancelToken& cancel) {
    RunResult result;
    result.info = info;
    started = Clock::now();
    // The team lives for this call only; every return below ends it.
    WorkerTeam workers(std::max(1, options.threads));
    struct TeamScope {
      WorkerTeam*& slot;
      ~TeamScope() { slot = nullptr; }
    } scope{team};
    team = &workers;
    obs.on_start(info);
    auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - started).count(); };
    const bool fresh = cursor.step == 0 && cursor.observables_written == 0;
    if (fresh) {
      enter_stage();
      refresh_tally();
      outputs(obs, true, 0.0);
    }
    begin_balance();
    double last_progress = -1e9;
    std::int64_t steps_at_last = cursor.step;
    double rate = 0;
    obs.on_progress(progress(0, 0));

    while (const Stage* st = stage()) {
      while (!stage_done(*st)) {
        if (auto capped = stage_cap_reached(*st)) {
          result.status = RunStatus::failed;
          result.failure = capped;
          result.cursor = cursor;
          return result;
        }
        if (cancel.requested()) {
          if (options.checkpoint_on_cancel) obs.on_checkpoint(snapshot());
          result.status = RunStatus::cancelled;
          result.cursor = cursor;
          return result;
        }
        const Interval oi = observables_interval();
        const bool record = due_after_step(oi, cursor.next_observables) ||
                            due_after_step(scene.output.frames_every, cursor.next_frame);
        const double strain_step = step_strain(st);
        if (auto failure = step(record)) {
          result.status = RunStatus::failed;
          result.failure = failure;
          result.cursor = cursor;
          return result;
        }
        ++cursor.step;
        ++cursor.stage_step;
        cursor.time += dt;
        cursor.stage_time += dt;
        cursor.strain += strain_step;
        cursor.stage_strain += strain_step;
        if (record || scene.output.checkpoint_every) outputs(obs, record, seconds());
        if (record && diag.balancing()) {
          if (auto gained = diag.check_gain(held_energy(), cursor.step)) {
            result.status = RunStatus::failed;
            result.failure = gained;
            result.cursor = cursor;
            return result;
          }
        }
        if ((cursor.step & 63) == 0) {
          const double now = seconds();
          if (now - last_progress >= options.progress_interval_s) {
            if (last_progress > 0)
              rate = double(cursor.step - steps_at_last) / (now - last_progress);
            else if (now > 0)
              rate = double(cursor.step) / now;
            last_progress = now;
            steps_at_last = cursor.step;
            obs.on_progress(progress(now, rate));
          }
        }
      }
      // Every stage ends with a record, so its final state is always on file (once: the
      // schedule may have just written it).
      if (cursor.last_record_step != cursor.step) {
        refresh_tally();
        emit_observables(obs);
      }
      if (diag.balancing()) diag.end_stage(held_energy());
      ++cursor.stage_index;
      if (stage()) {
        enter_stage();
        begin_balance();
      }
    }
    obs.on_progress(progress(seconds(), rate));
    obs.on_checkpoint(snapshot());
    result.status = RunStatus::succeeded;
    result.cursor = cursor;
    return result;
  }

  Snapshot snapshot() const {
    Snapshot s;
    s.discs = d;
    s.springs = list.export_springs();
    s.cell = cell;
    s.cursor = cursor;
    s.dt = dt;
    s.t_c = t_c;
    s.rng_state = random.state();
    return s;
  }

  std::uint64_t hash() const {
    std::uint64_t h = 1469598103934665603ull;
    auto bytes = [&](const void* p, std::size_t len) {
      const auto* c = static_cast<const unsigned char*>(p);
      for (std::size_t k = 0; k < len; ++k) {
        h ^= c[k];
        h *= 1099511628211ull;
      }
    };
    for (const auto* v : {&d.x, &d.y, &d.vx, &d.vy, &d.angle, &d.omega, &d.fx, &d.fy, &d.torque})
      bytes(v->data(), v->size() * sizeof(double));
    bytes(d.blocked.data(), d.blocked.size());
    for (const auto& s : list.export_springs()) {
      bytes(&s.i, sizeof s.i);
      bytes(&s.j, sizeof s.j);
      bytes(&s.xi_t, sizeof s.xi_t);
      bytes(&s.xi_r, sizeof s.xi_r);
      bytes(&s.sliding, 1);
      bytes(&s.rolling_sliding, 1);
    }
    const double cell_values[] = {cell.lx,        cell.ly,    cell.ly_velocity, cell.lx_velocity,
                                  cell.le_offset, cell.top_y, cell.top_vy,      cell.top_x};
    bytes(cell_values, sizeof cell_values);
    bytes(&cursor.step, sizeof cursor.step);
    return h;
  }
};

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Simulation::Simulation(const Scene& scene, EngineOptions options)
    : impl_(std::make_unique<Impl>(scene, options)) {
  impl_->start_fresh();
}

Simulation::Simulation(const Scene& scene, const Snapshot& packing, bool fresh_springs,
                       EngineOptions options)
    : impl_(std::make_unique<Impl>(scene, options)) {
  impl_->start_from_packing(packing, fresh_springs);
}

std::unique_ptr<Simulation> Simulation::resume(const Scene& scene, const Snapshot& checkpoint,
                                               EngineOptions options) {
  auto impl = std::make_unique<Impl>(scene, options);
  impl->resume_from(checkpoint);
  return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
}

Simulation::~Simulation() = default;

const std::optional<Failure>& Simulation::setup_failure() const {
  return impl_->setup_failure;
}
const RunInfo& Simulation::info() const {
  return impl_->info;
}
RunResult Simulation::run(RunObserver& observer, const CancelToken& cancel) {
  return impl_->run(observer, cancel);
}
const DiscState& Simulation::discs() const {
  return impl_->d;
}
const CellState& Simulation::cell() const {
  return impl_->cell;
}
const RunCursor& Simulation::cursor() const {
  return impl_->cursor;
}
Snapshot Simulation::snapshot() const {
  return impl_->snapshot();
}
ObservableRecord Simulation::measure() const {
  return impl_->make_record(impl_->record_now());
}
std::uint64_t Simulation::state_hash() const {
  return impl_->hash();
}

}  // namespace shearcell
