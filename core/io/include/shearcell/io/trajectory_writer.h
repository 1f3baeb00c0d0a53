// Writes one run's trajectory in the H5MD 1.1 layout of shared design trajectory.md.
// The only code in the project that includes hdf5.h lives in core/io.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "shearcell/observables.h"
#include "shearcell/scene.h"
#include "shearcell/simulation.h"

namespace shearcell::io {

/// Every I/O failure: the message names the file and what to do.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrajectoryHeader {
  std::string scene_json;  ///< the submitted scene, verbatim
  std::uint64_t seed = 0;
  RunInfo info;
  OutputFields fields;
  BoundaryType boundary = BoundaryType::periodic;
  std::string code_version;  ///< SHEARCELL_VERSION_STRING
  std::string build_flags;
  /// The cell never changes size (a listed periodic box, no compression, no pressure):
  /// box/edges is then one [2] dataset instead of a time-dependent element.
  bool box_fixed = false;
  int deflate_level = 1;  ///< 1-4: shuffle + deflate of the per-disc and contact datasets
  std::string author;     ///< /h5md/author name; "" = the user running the process
};

/// Keeps freed heap memory in the process (glibc mallopt). zlib allocates and frees about
/// 270 KiB of state for every compressed chunk, and glibc by default hands that back to the
/// kernel each time (brk shrink, TLB flush, page faults), which costs more than the
/// compression itself: about 3x the recorder's time in bench/trajectory_overhead. It changes
/// the allocator of the whole process, so the library never calls it: programs that write
/// trajectories call it once at start (the CLI does). Idempotent; a no-op off glibc.
void keep_freed_memory_in_process();

class TrajectoryWriter {
 public:
  /// Creates (truncating) `path`. Throws IoError with a clear message on failure.
  TrajectoryWriter(const std::string& path, const TrajectoryHeader& header);
  /// Reopens an existing trajectory to continue a resumed run: frames and observable
  /// records beyond the given counts are dropped first.
  static std::unique_ptr<TrajectoryWriter> reopen_for_resume(const std::string& path,
                                                             std::int64_t frames_kept,
                                                             std::int64_t observables_kept);
  /// Opens `path` for writing and closes it again, which clears the "open for writing"
  /// mark a writer killed outside SWMR mode leaves in the superblock (between
  /// reopen_for_resume's open and its start of SWMR writing): no reader, not even a SWMR
  /// one, opens such a file until then. A resume calls this before it reads the file back.
  static void clear_open_mark(const std::string& path);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  /// The first frame also writes the time-independent radius, mass, id and kind.
  void write_frame(const Frame& frame);
  void write_observables(const ObservableRecord& record);
  /// Writes radius, mass, id and kind now, if no frame did yet: for runs that store no
  /// frames (the recorder calls it with the discs of a checkpoint).
  void write_particle_constants(const DiscState& discs);
  /// Flushes to disk: after it returns, a reader sees everything written so far, even if
  /// this process is then killed.
  void flush();
  void close();

  std::int64_t frames_written() const;
  std::int64_t observables_written() const;

 private:
  TrajectoryWriter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearcell::io
