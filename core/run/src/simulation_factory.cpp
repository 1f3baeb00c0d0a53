#include "shearcell/run/simulation_factory.h"

#include <filesystem>
#include <stdexcept>

#include "shearcell/io/checkpoint_file.h"

namespace shearcell::run {
namespace {

Snapshot read_packing_checkpoint(const std::string& path) {
  try {
    return io::read_checkpoint(path);
  } catch (const io::TrajectoryNotCheckpoint&) {
    const std::string beside = path + ".ckpt";
    if (!std::filesystem::exists(beside)) throw;
    return io::read_checkpoint(beside);
  }
}

}  // namespace

PackingSource PackingSource::of(const Scene& scene) {
  const Particles& p = scene.particles;
  if (!p.from_file) return {};
  return packing_file(*p.from_file, p.frame);
}

PackingSource PackingSource::packing_file(const std::string& path,
                                          std::optional<std::int64_t> frame) {
  if (frame) return {Kind::trajectory_frame, path, *frame, nullptr};
  return {Kind::checkpoint, path, -1, nullptr};
}

PackingSource PackingSource::resuming(const Snapshot& checkpoint) {
  return {Kind::resume, "", -1, &checkpoint};
}

std::unique_ptr<Simulation> make_simulation(const Scene& scene, const PackingSource& source,
                                            const EngineOptions& options) {
  switch (source.kind) {
    case PackingSource::Kind::resume:
      return Simulation::resume(scene, *source.resume, options);
    case PackingSource::Kind::trajectory_frame:
      return std::make_unique<Simulation>(
          scene, io::read_trajectory_frame(source.path, source.frame), true, options);
    case PackingSource::Kind::checkpoint:
      return std::make_unique<Simulation>(scene, read_packing_checkpoint(source.path), false,
                                          options);
    case PackingSource::Kind::scene:
      if (scene.particles.external_packing) {
        throw std::invalid_argument(
            "the scene's discs come from an external packing (from_job): pass its PackingSource");
      }
      break;
  }
  return std::make_unique<Simulation>(scene, options);
}

}  // namespace shearcell::run
