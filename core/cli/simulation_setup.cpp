#include "simulation_setup.h"

#include <filesystem>

#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"

namespace shearcell::cli {
namespace {

/// A packing "from_file" without a frame is a run's final checkpoint; users often name the
/// trajectory instead, so its checkpoint beside it (<trajectory>.ckpt) is taken then.
Snapshot read_packing_checkpoint(const std::string& path) {
  try {
    return io::read_checkpoint(path);
  } catch (const io::IoError& e) {
    const std::string beside = path + ".ckpt";
    if (std::string(e.what()).find("is a trajectory") != std::string::npos &&
        std::filesystem::exists(beside)) {
      return io::read_checkpoint(beside);
    }
    throw;
  }
}

}  // namespace

std::unique_ptr<Simulation> make_simulation(const Scene& scene, const EngineOptions& options,
                                            const std::optional<Snapshot>& resume) {
  if (resume) return Simulation::resume(scene, *resume, options);
  const Particles& p = scene.particles;
  if (p.from_file) {
    if (p.frame) {
      return std::make_unique<Simulation>(scene, io::read_trajectory_frame(*p.from_file, *p.frame),
                                          true, options);
    }
    return std::make_unique<Simulation>(scene, read_packing_checkpoint(*p.from_file), false,
                                        options);
  }
  return std::make_unique<Simulation>(scene, options);
}

}  // namespace shearcell::cli
