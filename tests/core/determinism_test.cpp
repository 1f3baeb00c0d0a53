// Reproducibility: the same seed gives a bit-identical state, and a run resumed from a
// snapshot ends bit-identical to the uninterrupted run.
#include <gtest/gtest.h>

#include <optional>

#include "measurement.h"
#include "scene_factory.h"
#include "shearcell/simulation.h"

namespace shearcell {
namespace {

Scene generated_scene(BoundaryType type, std::uint64_t seed) {
  Scene s;
  s.seed = seed;
  s.particles.count = 64;
  s.particles.radius = {RadiusDistribution::uniform_mass, 0.25, 1.0};
  s.boundary.type = type;
  s.boundary.confining_pressure = 1.0;
  s.contact = testing::hertz(1e4, 50);
  s.contact.tangential = testing::spring(8e3, 25, 0.4, 0.32);
  s.contact.rolling = testing::spring(2e3, 10, 0.1, 0.08);
  s.contact.rotation_threshold = RotationThreshold{0.1};
  Stage compress;
  compress.kind = StageKind::compress;
  compress.until.kinetic_energy_per_disc = 1e-3;
  compress.max_steps = 200000;
  Stage shear;
  shear.kind = StageKind::shear;
  shear.inertial_number = 1e-2;
  shear.steps = 1500;
  s.protocol = {compress, shear};
  s.integration.dt_fraction = 0.02;
  s.output.observables_every = Interval{IntervalUnit::steps, 250};
  return s;
}

std::uint64_t final_hash(const Scene& scene) {
  Simulation sim(scene);
  EXPECT_FALSE(sim.setup_failure());
  RunObserver none;
  CancelToken cancel;
  const RunResult r = sim.run(none, cancel);
  EXPECT_EQ(r.status, RunStatus::succeeded) << (r.failure ? r.failure->message : "");
  return sim.state_hash();
}

TEST(Determinism, SameSeedSameStateDifferentSeedDifferentState) {
  for (auto type : {BoundaryType::lees_edwards, BoundaryType::walls}) {
    const auto a = final_hash(generated_scene(type, 42));
    const auto b = final_hash(generated_scene(type, 42));
    const auto c = final_hash(generated_scene(type, 43));
    EXPECT_EQ(a, b) << to_string(type);
    EXPECT_NE(a, c) << to_string(type);
  }
}

TEST(Determinism, ResumedRunEndsBitIdentical) {
  for (auto type : {BoundaryType::lees_edwards, BoundaryType::walls}) {
    Scene scene = generated_scene(type, 7);
    scene.output.checkpoint_every = Interval{IntervalUnit::steps, 400};
    Simulation whole(scene);
    // take a checkpoint inside the shear stage, after the compression
    RunObserver none;
    CancelToken cancel;
    class Keeper : public RunObserver {
     public:
      void on_checkpoint(const Snapshot& s) override {
        if (s.cursor.stage_index == 1 && s.cursor.stage_step > 500 && !kept) kept = s;
      }
      std::optional<Snapshot> kept;
    } keeper;
    ASSERT_EQ(whole.run(keeper, cancel).status, RunStatus::succeeded);
    ASSERT_TRUE(keeper.kept) << "no checkpoint in the shear stage";
    auto resumed = Simulation::resume(scene, *keeper.kept);
    ASSERT_FALSE(resumed->setup_failure());
    ASSERT_EQ(resumed->run(none, cancel).status, RunStatus::succeeded);
    EXPECT_EQ(resumed->cursor().step, whole.cursor().step);
    EXPECT_EQ(resumed->state_hash(), whole.state_hash()) << to_string(type);
  }
}

TEST(Determinism, CancelStopsCleanlyWithACheckpoint) {
  Scene scene = generated_scene(BoundaryType::lees_edwards, 3);
  Simulation sim(scene);
  class CancelAfter : public RunObserver {
   public:
    explicit CancelAfter(CancelToken& t) : token(t) {}
    void on_observables(const ObservableRecord& r) override {
      if (r.stage == "shear") token.request();
    }
    void on_checkpoint(const Snapshot& s) override { last = s; }
    CancelToken& token;
    std::optional<Snapshot> last;
  };
  CancelToken cancel;
  CancelAfter obs(cancel);
  const RunResult r = sim.run(obs, cancel);
  EXPECT_EQ(r.status, RunStatus::cancelled);
  ASSERT_TRUE(obs.last);
  EXPECT_EQ(obs.last->cursor.step, sim.cursor().step);
  EXPECT_EQ(obs.last->cursor.stage_index, 1);
}

}  // namespace
}  // namespace shearcell

namespace shearcell {
namespace {

// The threaded pass sums the readings' extra per-disc sums (f_n n for magnitude_of_sum, the
// rolling torques for sliding_only, R_ij |f_n| for lever R_ij) too: one reading with all
// three, 1, 2 and 3 threads, the same bits.
TEST(Determinism, ThreadCountDoesNotChangeTheRunOfAReadingWithEverySum) {
  Scene scene = generated_scene(BoundaryType::lees_edwards, 12);
  RotationThreshold reading{0.1};
  reading.force_sum = ThresholdForceSum::magnitude_of_sum;
  reading.torque = ThresholdTorque::sliding_only;
  reading.lever = ThresholdLever::R_ij;
  scene.contact.rotation_threshold = reading;
  std::uint64_t reference = 0;
  for (int threads : {1, 2, 3}) {
    EngineOptions options;
    options.threads = threads;
    Simulation sim(scene, options);
    RunObserver none;
    CancelToken cancel;
    ASSERT_EQ(sim.run(none, cancel).status, RunStatus::succeeded);
    if (threads == 1)
      reference = sim.state_hash();
    else
      EXPECT_EQ(sim.state_hash(), reference) << threads << " threads";
  }
}

// The energy ledger's per-disc sums (the spin the threshold blocks, the kinetic shear
// stress of the boundary work) and the kinetic stress of the barostat are summed on the
// threads too: the balance is the same to the bit.
TEST(Determinism, ThreadCountDoesNotChangeTheRun) {
  // Under a confining pressure (the full virial on every step) and at constant volume (the
  // contact virial's xy alone, summed per block of discs: PassMode::shear_virial).
  const Scene scenes[] = {generated_scene(BoundaryType::lees_edwards, 11),
                          generated_scene(BoundaryType::walls, 11),
                          testing::constant_volume_shear(64, 0.05, 11)};
  for (const Scene& scene : scenes) {
    const BoundaryType type = scene.boundary.type;
    std::uint64_t reference = 0;
    EnergyBalance balance;
    for (int threads : {1, 2, 3}) {
      EngineOptions options;
      options.threads = threads;
      Simulation sim(scene, options);
      RunObserver none;
      CancelToken cancel;
      const RunResult r = sim.run(none, cancel);
      ASSERT_EQ(r.status, RunStatus::succeeded);
      const EnergyBalance& e = r.diagnostics.energy;
      if (threads == 1) {
        reference = sim.state_hash();
        balance = e;
        EXPECT_GT(e.steps, 1000) << "the shear's balance is kept";
        EXPECT_GT(e.dissipation, 0);
        if (type == BoundaryType::lees_edwards) {
          EXPECT_NE(e.boundary_work, 0);
        }
        continue;
      }
      const std::string what = std::to_string(threads) + " threads, " + to_string(type) +
                               (scene.boundary.confining_pressure ? "" : " at constant volume");
      EXPECT_EQ(sim.state_hash(), reference) << what;
      EXPECT_EQ(e.boundary_work, balance.boundary_work) << what;
      EXPECT_EQ(e.dissipation, balance.dissipation) << what;
      EXPECT_EQ(e.kinetic_change, balance.kinetic_change) << what;
    }
  }
}

}  // namespace
}  // namespace shearcell

namespace shearcell {
namespace {

// A record outside the output schedule (the one that closes a stage) measures the state
// with a force pass, which would advance the springs and overwrite the forces: it must
// leave them as they were. Records on every step, none but the stage ends, and the same
// without snapshots asked for, end in one state.
TEST(Determinism, OutputsAndSnapshotsDoNotChangeTheRun) {
  for (auto type : {BoundaryType::lees_edwards, BoundaryType::walls}) {
    Scene every_step = generated_scene(type, 5);
    every_step.output.observables_every = Interval{IntervalUnit::steps, 1};
    Scene stage_ends_only = every_step;
    stage_ends_only.output.observables_every = Interval{IntervalUnit::steps, 1e12};
    struct Counter : RunObserver {
      void on_observables(const ObservableRecord&) override { ++records; }
      void on_checkpoint(const Snapshot&) override { ++snapshots; }
      bool wants_snapshots() const override { return wanted; }
      bool wanted = true;
      int records = 0, snapshots = 0;
    };
    std::uint64_t hashes[3];
    int records[3], snapshots[3];
    const Scene* scenes[3] = {&every_step, &stage_ends_only, &stage_ends_only};
    for (int v = 0; v < 3; ++v) {
      Simulation sim(*scenes[v]);
      Counter obs;
      obs.wanted = v != 2;
      CancelToken cancel;
      ASSERT_EQ(sim.run(obs, cancel).status, RunStatus::succeeded);
      hashes[v] = sim.state_hash();
      records[v] = obs.records;
      snapshots[v] = obs.snapshots;
    }
    EXPECT_GT(records[0], 1500) << "a record on every step";
    EXPECT_LE(records[1], 3) << "the start and the two stage ends";
    EXPECT_EQ(hashes[1], hashes[0]) << to_string(type);
    EXPECT_EQ(hashes[2], hashes[0]) << to_string(type);
    EXPECT_EQ(snapshots[1], 1) << "the final state";
    EXPECT_EQ(snapshots[2], 0) << "not built when not wanted";
  }
}

// The shear's contact forces are listed for an observer that reads them and not for one
// that does not (a million discs' list is 40 MB); the run, and the rattler-free coordination
// counted from the contacts' ends, are the same either way.
TEST(Determinism, ContactForcesAreListedOnlyForAnObserverThatReadsThem) {
  struct ForceReader : RunObserver {
    void on_observables(const ObservableRecord& r) override {
      last_no_rattlers = r.coordination_no_rattlers;
    }
    void on_contact_forces(const ObservableRecord& r, const std::vector<ContactForce>& f) override {
      ++calls;
      listed += f.size();
      std::vector<ContactEnds> ends;
      for (const ContactForce& c : f) ends.push_back({c.i, c.j});
      if (reads) {
        EXPECT_EQ(coordination_without_rattlers(sim->discs(), ends), r.coordination_no_rattlers);
      }
    }
    bool wants_contact_forces() const override { return reads; }
    bool reads = true;
    const Simulation* sim = nullptr;
    int calls = 0;
    std::size_t listed = 0;
    double last_no_rattlers = 0;
  };
  const Scene scene = generated_scene(BoundaryType::lees_edwards, 5);
  std::uint64_t hashes[2];
  ForceReader readers[2];
  for (int v = 0; v < 2; ++v) {
    Simulation sim(scene);
    readers[v].reads = v == 0;
    readers[v].sim = &sim;
    CancelToken cancel;
    ASSERT_EQ(sim.run(readers[v], cancel).status, RunStatus::succeeded);
    hashes[v] = sim.state_hash();
  }
  EXPECT_GT(readers[0].calls, 3);
  EXPECT_EQ(readers[1].calls, readers[0].calls) << "called either way, on every shear record";
  EXPECT_GT(readers[0].listed, std::size_t(readers[0].calls) * 40) << "64 discs, z > 1";
  EXPECT_EQ(readers[1].listed, 0u);
  EXPECT_EQ(hashes[1], hashes[0]);
  EXPECT_GT(readers[0].last_no_rattlers, 2.0);
  EXPECT_EQ(readers[1].last_no_rattlers, readers[0].last_no_rattlers);
}

}  // namespace
}  // namespace shearcell
