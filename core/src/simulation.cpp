// The run: Velocity Verlet over the protocol's stages (physics.md "Integration",
// "Boundaries"), with the step as an explicit pipeline:
//   half kick -> drift (discs, walls, cell) -> wrap -> neighbour list -> force pass
//   -> rotation threshold -> half kick -> checks -> outputs.
// Each stage of the pipeline lives in its own file and acts on one World:
//   integrator (discs), cell_control (box, barostat, Lees-Edwards), wall_control (walls),
//   force_pass + laws/ (contacts), protocol (stages), output_schedule, energy_ledger
//   (diagnostics), instability (failures), state_hash.
#include "shearcell/simulation.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "cell_control.h"
#include "disc_block_sums.h"
#include "energy_ledger.h"
#include "force_pass.h"
#include "instability.h"
#include "integrator.h"
#include "measurement.h"
#include "output_schedule.h"
#include "packing_generator.h"
#include "protocol.h"
#include "random_stream.h"
#include "state_hash.h"
#include "time_step.h"
#include "wall_control.h"
#include "world.h"

namespace shearcell {

namespace {

using Clock = std::chrono::steady_clock;

/// Compression heats the packing (the cell does work on it); a background drag with this
/// time, in contact times, removes that heat, as the viscous damping of a preparation would.
constexpr double kCompressionDragContactTimes = 10;

}  // namespace

struct Simulation::Impl {
  Scene scene;
  EngineOptions options;
  World world;
  RunCursor cursor;
  RandomStream random;
  RunInfo info;
  std::optional<Failure> setup_failure;
  StepTimes times;
  double characteristic_overlap_ratio = 0;

  // stage configuration (derived, not state)
  LawParameters laws;
  ForcePassFn pass_forces = nullptr, pass_virial = nullptr, pass_shear_virial = nullptr,
              pass_record = nullptr;
  ProbePassFn pass_probe = nullptr;
  bool observer_reads_contact_forces = false;  ///< RunObserver::wants_contact_forces, per run
  SpinSettings spin;
  double shear_target_rate = 0;

  StageRunner stages{scene, cursor};
  OutputSchedule schedule{scene.output, cursor};
  CellControl cells{scene};
  WallControl wall_control{scene.boundary.confining_pressure.value_or(0.0)};
  PassTally tally;
  EnergyLedger balance;  ///< not state: a resumed run balances from where it resumed

  Clock::time_point started;
  WorkerTeam* team = nullptr;         ///< set while run() is on its way
  std::vector<double> share_results;  ///< one per thread of on_disc_shares
  /// The per-disc sums of a step, summed on the threads' shares.
  struct StepSums {
    BlockSums<2> before_threshold;  ///< rotational energy, m u_x u_y
    BlockSums<1> after_threshold;   ///< rotational energy
    BlockSums<2> kinetic_stress;    ///< m u_x^2, m u_y^2
    void size_for(std::size_t discs) {
      before_threshold.size_for(discs);
      after_threshold.size_for(discs);
      kinetic_stress.size_for(discs);
    }
  } step_sums;

  /// Calls f(t, range) for each thread's discs: on a team, the shares of the last threaded
  /// pass, so that a thread advances the discs whose forces it summed and they stay in its
  /// core's cache; otherwise (or before the team's first pass) once, t = 0, over all discs.
  /// f writes its result to share_results[t].
  template <class F>
  void on_disc_shares(F&& f) {
    const auto& shares = tally.slices;
    const int threads = team ? team->size() : 1;
    share_results.resize(static_cast<std::size_t>(threads));
    if (threads > 1 && shares.size() == share_results.size() &&
        shares.back().disc_end == world.size()) {
      team->run([&](int t) {
        const PassTally::Slice& s = shares[static_cast<std::size_t>(t)];
        f(t, DiscRange{s.disc_begin, s.disc_end});
      });
      return;
    }
    std::fill(share_results.begin(), share_results.end(), 0.0);
    f(0, DiscRange{0, world.size()});
  }

  explicit Impl(const Scene& s, EngineOptions o) : scene(s), options(o), random(s.seed) {}

  // ---------------------------------------------------------------- setup
  DiscState& d() { return world.d; }

  void finish_setup(bool fresh_start) {
    if (world.size() == 0 && !setup_failure)
      setup_failure = Failure{"invalid_scene", "the scene has no discs", std::nullopt, std::nullopt,
                              "give particles.count or particles.discs"};
    if (setup_failure) return;
    if ((setup_failure = world.finish(scene.boundary.type, scene.integration.skin))) return;
    const TimeStepChoice ts = choose_time_step(scene, world.d);
    if (fresh_start) {
      if (ts.failure) {
        setup_failure = ts.failure;
        return;
      }
      times = {ts.dt, ts.t_c};
      cursor.next_observables = 0;
      cursor.next_frame = 0;
      cursor.next_checkpoint = 0;
    }
    cells.set_times(times);
    info.t_c = times.t_c;
    info.dt = times.dt;
    info.dt_over_t_c = times.t_c > 0 ? times.dt / times.t_c : 0;
    // A resumed run keeps its stored t_c; the spring periods depend on the radii only.
    ModePeriods periods = ts.periods;
    periods.normal = times.t_c;
    info.t_tangential = periods.tangential;
    info.t_rolling = periods.rolling;
    info.t_damping = periods.damping;
    info.time_step_period = periods.shortest();
    info.time_step_mode = periods.shortest_mode();
    characteristic_overlap_ratio = ts.characteristic_overlap_ratio;
    info.disc_count = static_cast<std::int64_t>(world.size());
    info.free_disc_count = static_cast<std::int64_t>(world.free_count);
    info.contact_laws = describe_laws(scene);
    info.warnings = law_warnings(scene);
    world.list.build(world.d, world.geometry(), world.skin, false);
  }

  void start_fresh() {
    GeneratedPacking packing = generate_packing(scene, random);
    if (packing.failure) {
      setup_failure = packing.failure;
      return;
    }
    world.d = std::move(packing.discs);
    world.cell = packing.cell;
    finish_setup(true);
    if (setup_failure) return;
    configure_stage();
    initial_force_pass();
  }

  void start_from_packing(Snapshot packing, bool fresh_springs) {
    world.d = std::move(packing.discs);
    world.cell = packing.cell;
    finish_setup(true);
    if (setup_failure) return;
    if (!fresh_springs) world.list.import_springs(packing.springs);
    configure_stage();
    initial_force_pass();
  }

  void resume_from(const Snapshot& s) {
    world.d = s.discs;
    world.cell = s.cell;
    cursor = s.cursor;
    times = {s.dt, s.t_c};
    random.restore(s.rng_state);
    finish_setup(false);
    if (setup_failure) return;
    world.list.import_springs(s.springs);
    configure_stage();  // forces, torques and blocked flags come from the snapshot
  }

  void initial_force_pass() {
    pass_virial(world.d, world.list, world.geometry(), laws, times.dt, tally, nullptr);
    laws::ThresholdPolicy::size_for_apply(world.d);
    on_disc_shares(
        [&](int, DiscRange r) { laws.threshold.apply(world.d, world.free_count, r.begin, r.end); });
    wall_control.update_forces(world);
  }

  // ---------------------------------------------------------------- stages
  /// Derived settings of the current stage (idempotent: also used after a resume).
  void configure_stage() {
    const Stage* st = stages.stage();
    laws = LawParameters::from(st && st->contact ? *st->contact : scene.contact);
    pass_forces = select_force_pass(laws, PassMode::forces);
    pass_virial = select_force_pass(laws, PassMode::virial);
    pass_shear_virial = select_force_pass(laws, PassMode::shear_virial);
    pass_record = select_force_pass(laws, PassMode::record);
    pass_probe = select_probe_pass(laws);
    laws.threshold.begin_stage(d());
    list_forces_for_readers();
    spin.torque_active = laws.makes_torque();
    spin.spin_any = spin.torque_active || std::any_of(d().omega.begin(), d().omega.end(),
                                                      [](double w) { return w != 0; });
    const bool pressure = cells.controls_pressure(world);
    const StageKind kind = st ? st->kind : StageKind::run;
    const bool compress_held = kind == StageKind::compress && cursor.compress_phase >= 1;
    cells.configure(
        pressure && compress_held,
        pressure && (kind == StageKind::shear || kind == StageKind::relax || compress_held));
    shear_target_rate =
        st && kind == StageKind::shear ? stages.shear_rate(*st, world.mean_diameter) : 0.0;
  }

  /// Records list every contact's forces only for someone who reads them: frames that store
  /// contacts, and an observer of the shear's contact forces.
  void list_forces_for_readers() {
    const Stage* st = stages.stage();
    const bool shear = st && st->kind == StageKind::shear;
    tally.list_forces = scene.output.fields.contacts || (shear && observer_reads_contact_forces);
  }

  /// One-time changes when a stage begins (not repeated on resume).
  void enter_stage() {
    const Stage* st = stages.stage();
    stages.begin_stage();
    configure_stage();
    // Impose the new streaming profile on top of what the discs already have, so a shear
    // starts near its steady flow instead of from a shock at the boundary.
    CellState& cell = world.cell;
    const bool shear = st && st->kind == StageKind::shear;
    const double old_rate = cell.shear_rate;
    const double new_rate = shear ? shear_target_rate : 0.0;
    if (shear) {
      for (std::size_t i = 0; i < world.free_count; ++i) {
        const double y_rel = world.walls()
                                 ? d().y[i] - cell.bottom_y - 0.5 * (cell.top_y - cell.bottom_y)
                                 : d().y[i] - 0.5 * cell.ly;
        d().vx[i] += (new_rate - old_rate) * y_rel;
      }
    }
    cell.shear_rate = new_rate;
    if (world.walls()) {
      const double gap = cell.top_y - cell.bottom_y;
      // The bottom wall is fixed; the profile above is relative to the middle, so shift
      // the grains by half the wall speed to match v = V (y - y_bottom) / L_z.
      if (shear)
        for (std::size_t i = 0; i < world.free_count; ++i)
          d().vx[i] += 0.5 * (new_rate - old_rate) * gap;
      wall_control.set_shear_speed(world, new_rate * gap);
    }
  }

  // ---------------------------------------------------------------- the step
  /// Advances one step; returns a failure when the state went bad.
  std::optional<Failure> step(bool record) {
    const Stage* st = stages.stage();
    const double dt = times.dt, half = 0.5 * dt;
    CellState& cell = world.cell;

    // 1. half kick and drift of the free discs
    on_disc_shares([&](int t, DiscRange r) {
      share_results[static_cast<std::size_t>(t)] = kick_and_drift(world, dt, spin, r);
    });
    for (const double moved2 : share_results) world.max_disp2 = std::max(world.max_disp2, moved2);

    // 2. walls and cell
    const bool compressing = st && st->kind == StageKind::compress && cursor.compress_phase == 0;
    if (compressing) cells.compress_at_rate(world, *st);
    if (!compressing) wall_control.kick(world, half);
    wall_control.move(world, dt);
    cells.advance_lees_edwards(world);
    if (cells.barostat()) {
      cells.barostat_kick(world, half);
      cells.barostat_drift(world, tally.virial);
    }
    on_disc_shares([&](int, DiscRange r) { wrap_free_discs(world, r); });

    // 3. neighbour list
    world.refresh_list(team);

    // 4. forces
    const bool balancing = balance.tracker.balancing();
    // The cell's stress (the barostat, a compression, the pressure criteria, a record) needs
    // the contact virial and the kinetic stress; the ledger of a Lees-Edwards shear needs
    // the contact virial's xy only, and the kinetic shear sum below.
    const bool need_stress = cells.controls_pressure(world) || compressing || record ||
                             (st && st->until.pressure_tolerance);
    const bool ledger_shear = balancing && lees_edwards_shear(world);
    ForcePassFn pass = pass_forces;
    if (record)
      pass = pass_record;
    else if (need_stress)
      pass = pass_virial;
    else if (ledger_shear)
      pass = pass_shear_virial;
    pass(world.d, world.list, world.geometry(), laws, dt, tally, team);
    // 5. on each thread's discs, whose forces its pass made final: the threshold, the second
    // half kick (and a compression's drag). Beside them the ledger's sums, the spin before
    // and after the threshold (its reset of the spin is dissipation too) and the
    // Lees-Edwards kinetic shear stress, and the kinetic stress after the kick.
    const bool spin_sums = balancing && laws.threshold.enabled;
    const bool drag = st && st->kind == StageKind::compress;
    const double drag_factor =
        drag ? std::exp(-dt / (kCompressionDragContactTimes * times.contact_time())) : 1.0;
    const std::size_t free = world.free_count;
    laws::ThresholdPolicy::size_for_apply(world.d);
    step_sums.size_for(world.size());
    on_disc_shares([&](int t, DiscRange r) {
      if (spin_sums || ledger_shear)
        step_sums.before_threshold.add(r.begin, r.end, free, [&](std::size_t i) {
          return std::array<double, 2>{
              spin_sums ? world.rotational_energy_of(i) : 0.0,
              ledger_shear ? EnergyLedger::kinetic_shear_term(world, i) : 0.0};
        });
      laws.threshold.apply(world.d, free, r.begin, r.end);
      if (spin_sums)
        step_sums.after_threshold.add(r.begin, r.end, free, [&](std::size_t i) {
          return std::array<double, 1>{world.rotational_energy_of(i)};
        });
      share_results[static_cast<std::size_t>(t)] = second_kick(world, dt, spin, r);
      if (drag) drag_free_discs(world, drag_factor, r);
      if (need_stress)
        step_sums.kinetic_stress.add(r.begin, r.end, free, [&](std::size_t i) {
          return CellControl::kinetic_stress_terms(world, i);
        });
    });
    wall_control.update_forces(world);
    const double box_work = cells.take_box_work();
    if (balancing) {
      // Each sum is read only where this step added it.
      const auto before = step_sums.before_threshold.total();
      const double blocked = spin_sums ? before[0] - step_sums.after_threshold.total()[0] : 0.0;
      const double kinetic_xy = ledger_shear ? before[1] : 0.0;
      balance.tracker.add_step(
          balance.boundary_work_of_step(world, tally.virial, kinetic_xy, box_work, dt),
          tally.dissipated + blocked);
    }
    double check = 0;
    for (const double sum : share_results) check += sum;
    if (need_stress) cells.update_stress(world, tally.virial, step_sums.kinetic_stress.total());
    if (cells.barostat()) cells.barostat_kick(world, half);
    if (!compressing) wall_control.kick(world, half);
    if (world.walls()) wall_control.glue_vertical_velocity(world);

    // 6. checks, where they cost nothing
    if (!std::isfinite(check) || !std::isfinite(cell.top_y) || !std::isfinite(cell.ly))
      return nonfinite_failure(world, info.dt_over_t_c, cursor.step + 1);
    if (tally.max_overlap_ratio > scene.integration.max_overlap)
      return overlap_failure(tally, scene.integration.max_overlap, info.dt_over_t_c,
                             cursor.step + 1);
    if (compressing && stages.compress_target_met(*st, world)) {
      // Hand over to pressure control at rest, so the closing speed does not overshoot.
      cursor.compress_phase = 1;
      cell.top_vy = 0;
      configure_stage();
    }
    return std::nullopt;
  }

  // ---------------------------------------------------------------- outputs
  MeasureContext measure_context() const {
    return {scene.boundary.type, cells.confining(), scene.particles.density, world.mean_diameter,
            laws.has_tangential};
  }

  ObservableRecord make_record(const PassTally& measured) const {
    ObservableRecord r = measure_observables(world.d, world.cell, measured, measure_context());
    r.step = cursor.step;
    r.time = cursor.time;
    r.strain = cursor.strain;
    const Stage* st = stages.stage();
    r.stage = st ? to_string(st->kind) : "end";
    r.stage_index = cursor.stage_index;
    return r;
  }

  void emit_observables(RunObserver& obs) {
    const ObservableRecord r = make_record(tally);
    balance.tracker.add_record(r);
    obs.on_observables(r);
    const Stage* st = stages.stage();
    if (st && st->kind == StageKind::shear) obs.on_contact_forces(r, tally.forces);
    if (st && st->until.critical_state && obs.stage_may_end(r)) stages.observer_ended_stage = true;
    ++cursor.observables_written;
    cursor.last_record_step = cursor.step;
  }

  void emit_frame(RunObserver& obs) {
    Frame f{cursor.frames_written,
            cursor.step,
            cursor.time,
            world.d,
            world.cell,
            scene.output.fields.contacts ? &tally.forces : nullptr};
    obs.on_frame(f);
    ++cursor.frames_written;
  }

  /// A record of the current state that leaves it as it was (a record pass would advance
  /// the springs and overwrite the forces); `out` keeps its buffers' capacity.
  void record_into(PassTally& out) const {
    pass_probe(world.d, world.list, world.geometry(), laws, times.dt, out);
  }

  /// The same into a fresh tally, for measure().
  PassTally record_now() const {
    PassTally fresh;
    record_into(fresh);
    return fresh;
  }

  /// Makes the tally describe the current state (for outputs outside the schedule); the
  /// tally's buffers, the per-contact list above all, keep their capacity.
  void refresh_tally() { record_into(tally); }

  void outputs(RunObserver& obs, bool recorded, double wall_s) {
    const OutputSchedule::Due due = schedule.take_due(recorded, wall_s);
    if (due.observables) emit_observables(obs);
    if (due.frame) emit_frame(obs);
    if (due.checkpoint && obs.wants_snapshots()) obs.on_checkpoint(snapshot());
  }

  // ---------------------------------------------------------------- run
  HeldEnergy held_energy() const { return EnergyLedger::held(world, laws); }

  RunResult run(RunObserver& obs, const CancelToken& cancel) {
    if (setup_failure) {
      RunResult result;
      result.info = info;
      result.status = RunStatus::failed;
      result.failure = setup_failure;
      result.cursor = cursor;
      return result;
    }
    balance.start(world, info, times, scene.contact.normal.model == NormalModel::hertz,
                  characteristic_overlap_ratio, cursor.step);
    RunResult result = run_protocol(obs, cancel);
    if (balance.tracker.balancing()) balance.tracker.end_stage(held_energy());
    result.diagnostics = balance.tracker.finish();
    return result;
  }

  RunResult ended(RunStatus status, std::optional<Failure> failure = std::nullopt) const {
    RunResult result;
    result.info = info;
    result.status = status;
    result.failure = std::move(failure);
    result.cursor = cursor;
    return result;
  }

  /// auto_thread_count for this packing: its discs, and how its numbering would cut its
  /// pairs between the threads of the team their count alone would give.
  int automatic_thread_count() const {
    const int by_count = auto_thread_count(world.size());
    if (by_count < 2) return 1;
    return auto_thread_count(world.size(), world.list.crossing_share(world.size(), by_count));
  }

  RunResult run_protocol(RunObserver& obs, const CancelToken& cancel) {
    started = Clock::now();
    // The team lives for this call only; every return below ends it.
    WorkerTeam workers(options.threads > 0 ? options.threads : automatic_thread_count());
    struct TeamScope {
      WorkerTeam*& slot;
      ~TeamScope() { slot = nullptr; }
    } scope{team};
    team = &workers;
    observer_reads_contact_forces = obs.wants_contact_forces();
    list_forces_for_readers();
    obs.on_start(info);
    auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - started).count(); };
    const bool fresh = cursor.step == 0 && cursor.observables_written == 0;
    if (fresh) {
      enter_stage();
      refresh_tally();
      outputs(obs, true, 0.0);
    }
    balance.begin_stage(stages.stage(), world, laws);
    double last_progress = -1e9;
    std::int64_t steps_at_last = cursor.step;
    double rate = 0;
    obs.on_progress(stages.progress(world, times, 0, 0));

    while (const Stage* st = stages.stage()) {
      while (!stages.done(*st, world)) {
        if (auto capped = stages.cap_reached(*st, world)) return ended(RunStatus::failed, capped);
        if (cancel.requested()) {
          if (options.checkpoint_on_cancel && obs.wants_snapshots()) obs.on_checkpoint(snapshot());
          return ended(RunStatus::cancelled);
        }
        const double strain_step = stages.step_strain(st, world, times.dt);
        const bool record = schedule.record_due_after_step(strain_step, times.dt);
        if (auto failure = step(record)) return ended(RunStatus::failed, failure);
        ++cursor.step;
        ++cursor.stage_step;
        cursor.time += times.dt;
        cursor.stage_time += times.dt;
        cursor.strain += strain_step;
        cursor.stage_strain += strain_step;
        if (record || schedule.has_checkpoints()) outputs(obs, record, seconds());
        if (record && balance.tracker.balancing())
          if (auto gained = balance.tracker.check_gain(held_energy(), cursor.step))
            return ended(RunStatus::failed, gained);
        if ((cursor.step & 63) == 0) {
          const double now = seconds();
          if (now - last_progress >= options.progress_interval_s) {
            if (last_progress > 0)
              rate = double(cursor.step - steps_at_last) / (now - last_progress);
            else if (now > 0)
              rate = double(cursor.step) / now;
            last_progress = now;
            steps_at_last = cursor.step;
            obs.on_progress(stages.progress(world, times, now, rate));
          }
        }
      }
      // Every stage ends with a record, so its final state is always on file (once: the
      // schedule may have just written it).
      if (cursor.last_record_step != cursor.step) {
        refresh_tally();
        emit_observables(obs);
      }
      if (balance.tracker.balancing()) balance.tracker.end_stage(held_energy());
      ++cursor.stage_index;
      if (stages.stage()) {
        enter_stage();
        balance.begin_stage(stages.stage(), world, laws);
      }
    }
    obs.on_progress(stages.progress(world, times, seconds(), rate));
    if (obs.wants_snapshots()) obs.on_checkpoint(snapshot());
    return ended(RunStatus::succeeded);
  }

  Snapshot snapshot() const {
    Snapshot s;
    s.discs = world.d;
    s.springs = world.list.export_springs();
    s.cell = world.cell;
    s.cursor = cursor;
    s.dt = times.dt;
    s.t_c = times.t_c;
    s.rng_state = random.state();
    return s;
  }
};

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Simulation::Simulation(const Scene& scene, EngineOptions options)
    : impl_(std::make_unique<Impl>(scene, options)) {
  impl_->start_fresh();
}

Simulation::Simulation(const Scene& scene, Snapshot packing, bool fresh_springs,
                       EngineOptions options)
    : impl_(std::make_unique<Impl>(scene, options)) {
  impl_->start_from_packing(std::move(packing), fresh_springs);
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
  return impl_->world.d;
}
const CellState& Simulation::cell() const {
  return impl_->world.cell;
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
  return shearcell::state_hash(impl_->world, impl_->cursor);
}

}  // namespace shearcell
