#include "shearcell/run/run_recorder.h"

#include <algorithm>
#include <stdexcept>

#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/version.h"

#ifndef SHEARCELL_BUILD_FLAGS
#define SHEARCELL_BUILD_FLAGS ""
#endif

namespace shearcell::run {
namespace {

// The cell keeps its size only when the scene gives the box and nothing drives it: no
// compression stage and no confining pressure (walls always move).
bool box_is_fixed(const Scene& scene) {
  const Boundary& b = scene.boundary;
  if (b.type == BoundaryType::walls || !b.box || b.confining_pressure) return false;
  for (const Stage& s : scene.protocol) {
    if (s.kind == StageKind::compress) return false;
  }
  return true;
}

}  // namespace

struct RunRecorder::Impl {
  const Scene& scene;
  RecorderOptions options;
  RunObserver* downstream;
  analysis::RunAnalysis* analysis;
  std::unique_ptr<io::TrajectoryWriter> writer;
  std::optional<ObservableRecord> last_record;

  void refeed_analysis(const std::string& path, const RunCursor& c);
  void restore_contact_forces();
};

void RunRecorder::Impl::restore_contact_forces() {
  const std::string& path = options.checkpoint_path;
  if (path.empty()) return;
  const std::optional<analysis::ContactForceState> forces =
      io::read_checkpoint_contact_forces(path);
  if (!forces) return;  // an older checkpoint: the distributions restart (see below)
  try {
    analysis->restore_contact_force_state(*forces);
  } catch (const std::invalid_argument& e) {
    throw io::IoError("cannot restore the contact-force histograms of checkpoint " + path + ": " +
                      e.what() + "; the file is corrupt, use an earlier checkpoint");
  }
}

// Records and frames go back in the order the engine emitted them (at one step, the record
// before the frame), so the analysis sees what it saw in the uninterrupted run. Contact
// forces of steps before the checkpoint are not in the trajectory (only frames' are): their
// accumulated histograms are restored from the checkpoint the run resumes from, which holds
// them as they were at its cursor. A checkpoint written before they were stored has none;
// then the force distributions of the resumed run cover only the part after it.
void RunRecorder::Impl::refeed_analysis(const std::string& path, const RunCursor& c) {
  restore_contact_forces();
  if (c.observables_written <= 0) return;
  std::vector<ObservableRecord> records =
      io::read_trajectory_observables(path, c.observables_written);
  for (ObservableRecord& r : records) {
    const auto k = static_cast<std::size_t>(r.stage_index);
    if (k < scene.protocol.size()) r.stage = to_string(scene.protocol[k].kind);
  }
  const auto fields = io::read_trajectory_frame_fields(path);
  const bool velocities = std::find(fields.begin(), fields.end(), "velocity") != fields.end();
  std::size_t next = 0;
  if (velocities) {
    io::read_trajectory_frames(path, c.frames_written, [&](const Frame& frame) {
      while (next < records.size() && records[next].step <= frame.step)
        analysis->add_record(records[next++]);
      if (next > 0) analysis->add_frame(frame, records[next - 1]);
    });
  }
  while (next < records.size()) analysis->add_record(records[next++]);
  last_record = records.back();
}

RunRecorder::RunRecorder(const Scene& scene, RecorderOptions options, RunObserver* downstream,
                         analysis::RunAnalysis* analysis)
    : impl_(std::make_unique<Impl>(Impl{scene, std::move(options), downstream, analysis, {}, {}})) {
}

RunRecorder::~RunRecorder() {
  try {
    finish();
  } catch (const io::IoError&) {
    // Reported by finish() to callers that call it; a destructor must not throw.
  }
}

void RunRecorder::on_start(const RunInfo& info) {
  Impl& m = *impl_;
  const std::string& path = m.options.trajectory_path;
  if (!path.empty()) {
    if (m.options.resume_from) {
      const RunCursor& c = *m.options.resume_from;
      // The analysis starts empty in this process: give it what was logged before the
      // checkpoint, read back before the writer reopens the file. A process killed while it
      // reopened the file left it marked open for writing, which no reader opens: clear it.
      if (m.analysis) {
        io::TrajectoryWriter::clear_open_mark(path);
        m.refeed_analysis(path, c);
      }
      m.writer =
          io::TrajectoryWriter::reopen_for_resume(path, c.frames_written, c.observables_written);
    } else {
      io::TrajectoryHeader h;
      h.scene_json = m.options.scene_json;
      h.seed = m.scene.seed;
      h.info = info;
      h.fields = m.scene.output.fields;
      h.boundary = m.scene.boundary.type;
      h.code_version = shearcell::version_string();
      h.build_flags = SHEARCELL_BUILD_FLAGS;
      h.box_fixed = box_is_fixed(m.scene);
      m.writer = std::make_unique<io::TrajectoryWriter>(path, h);
    }
  }
  if (m.downstream) m.downstream->on_start(info);
}

void RunRecorder::on_progress(const Progress& progress) {
  if (impl_->downstream) impl_->downstream->on_progress(progress);
}

void RunRecorder::on_observables(const ObservableRecord& record) {
  Impl& m = *impl_;
  if (m.writer) m.writer->write_observables(record);
  if (m.analysis) m.analysis->add_record(record);
  m.last_record = record;
  if (m.downstream) m.downstream->on_observables(record);
}

void RunRecorder::on_frame(const Frame& frame) {
  Impl& m = *impl_;
  if (m.writer) m.writer->write_frame(frame);
  // The analysis keeps only shear-stage frames (it checks the record's stage).
  if (m.analysis && m.last_record) m.analysis->add_frame(frame, *m.last_record);
  if (m.downstream) m.downstream->on_frame(frame);
}

void RunRecorder::on_checkpoint(const Snapshot& snapshot) {
  Impl& m = *impl_;
  // Trajectory first: a checkpoint must never count frames or records the file lacks,
  // or a resume after a crash would leave a hole.
  if (m.writer) {
    m.writer->write_particle_constants(snapshot.discs);  // runs without frames need them too
    m.writer->flush();
  }
  if (!m.options.checkpoint_path.empty()) {
    // With the analysis's force histograms, which no trajectory holds, for a resume.
    const std::optional<analysis::ContactForceState> forces =
        m.analysis ? std::optional(m.analysis->contact_force_state()) : std::nullopt;
    io::write_checkpoint(m.options.checkpoint_path, snapshot, m.options.scene_json,
                         forces ? &*forces : nullptr);
  }
  if (m.downstream) m.downstream->on_checkpoint(snapshot);
}

void RunRecorder::on_contact_forces(const ObservableRecord& record,
                                    const std::vector<ContactForce>& forces) {
  Impl& m = *impl_;
  if (m.analysis) m.analysis->add_contact_forces(record, forces);
  if (m.downstream) m.downstream->on_contact_forces(record, forces);
}

bool RunRecorder::wants_contact_forces() const {
  return impl_->analysis || (impl_->downstream && impl_->downstream->wants_contact_forces());
}

bool RunRecorder::stage_may_end(const ObservableRecord&) {
  return impl_->analysis &&
         impl_->analysis->critical_state().ended_by == analysis::StageEnd::critical_state;
}

void RunRecorder::finish() {
  Impl& m = *impl_;
  if (!m.writer) return;
  auto writer = std::move(m.writer);
  writer->close();
}

}  // namespace shearcell::run
