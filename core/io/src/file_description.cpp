// describe_file: the text of `shearcell info`, for trajectories and checkpoints alike.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "h5_file.h"
#include "h5_location.h"
#include "shearcell/io/checkpoint_file.h"
#include "shearcell/io/trajectory_writer.h"
#include "trajectory_reader.h"

namespace shearcell::io {
namespace {

std::string scene_name(const std::string& scene_json) {
  const auto doc = nlohmann::json::parse(scene_json, nullptr, false);
  if (doc.is_object() && doc.contains("name") && doc["name"].is_string()) {
    return doc["name"].get<std::string>();
  }
  return "(unnamed)";
}

void count_kinds(const DiscState& d, std::ostringstream& out) {
  std::int64_t free = 0, walls = 0;
  for (auto k : d.kind) (k == DiscKind::free ? free : walls)++;
  out << "  discs:        " << d.size() << " (" << free << " free, " << walls << " wall)\n";
}

std::string describe_trajectory(const std::string& path) {
  TrajectoryReader r(path);
  H5ErrorContext ctx(path, "trajectory");
  H5Location top(r.file().id(), ctx);
  H5Handle params = top.open_group("parameters");
  H5Location p(params.get(), ctx);
  std::ostringstream out;
  out << "shearcell trajectory (H5MD 1.1): " << path << "\n";
  out << "  scene:        " << scene_name(p.get_string("scene")) << "\n";
  out << "  code version: " << p.get_string("version") << "\n";
  out << "  boundary:     " << p.get_string("boundary") << "\n";
  out << "  contact laws: " << p.get_string("contact_laws") << "\n";
  out.precision(6);
  out << "  dt:           " << p.get_double("dt") << " (t_c " << p.get_double("t_c") << ", dt/t_c "
      << p.get_double("dt_over_t_c") << ")\n";
  out << "  seed:         " << p.get_uint("seed") << "\n";
  out << "  discs:        " << r.disc_count() << " (" << p.get_int("free_disc_count") << " free)\n";
  out << "  frames:       " << r.frame_count();
  if (r.frame_count() > 0) {
    const auto steps = r.frame_steps();
    out << " (steps " << steps.front() << " .. " << steps.back() << ")";
  }
  out << "\n  fields:       ";
  const auto fields = r.frame_fields();
  for (std::size_t k = 0; k < fields.size(); ++k) out << (k ? ", " : "") << fields[k];
  if (r.has_contacts()) out << (fields.empty() ? "" : ", ") << "contacts";
  out << "\n  observables:  " << r.observable_count() << " records";
  if (r.observable_count() > 0) {
    const auto recs = r.observables(-1);
    out << " (steps " << recs.front().step << " .. " << recs.back().step << ", strain up to "
        << recs.back().strain << ")";
  }
  out << "\n";
  if (r.file().opened_as_swmr_reader()) {
    out << "  note:         the file was not closed: its writer is still running or was killed;"
           " it is complete up to the counts above\n";
  }
  return out.str();
}

std::string describe_checkpoint(const std::string& path) {
  std::string scene;
  const Snapshot s = read_checkpoint(path, &scene);
  H5ErrorContext ctx(path, "checkpoint");
  H5File file = H5File::open(ctx, H5File::Access::read);
  const std::string version = H5Location(file.id(), ctx).get_string("version");
  std::ostringstream out;
  out.precision(6);
  out << "shearcell checkpoint: " << path << "\n";
  out << "  scene:        " << scene_name(scene) << "\n";
  out << "  code version: " << version << "\n";
  out << "  dt:           " << s.dt << " (t_c " << s.t_c << ")\n";
  count_kinds(s.discs, out);
  out << "  springs:      " << s.springs.size() << "\n";
  out << "  position:     step " << s.cursor.step << ", time " << s.cursor.time << ", strain "
      << s.cursor.strain << ", stage " << s.cursor.stage_index << " (step " << s.cursor.stage_step
      << " of the stage)\n";
  out << "  output so far: " << s.cursor.frames_written << " frames, "
      << s.cursor.observables_written << " observable records\n";
  if (const auto forces = read_checkpoint_contact_forces(path)) {
    std::int64_t steps = 0;
    for (std::int64_t n : forces->items) steps += n;
    out << "  analysis:     contact-force histograms of " << steps << " output steps in "
        << forces->chunk_count() << " chunks\n";
  } else {
    out << "  analysis:     no contact-force histograms (a resume restarts the distributions)\n";
  }
  return out.str();
}

}  // namespace

std::string describe_file(const std::string& path) {
  H5ErrorContext ctx(path, "file");
  bool checkpoint = false;
  {
    H5File file = H5File::open(ctx, H5File::Access::read);
    const H5Location top(file.id(), ctx);
    checkpoint = top.has_attribute("shearcell_file");
    if (!checkpoint && !top.has("h5md")) {
      ctx.fail_with("describe it",
                    "it is an HDF5 file but not a shearcell trajectory or checkpoint",
                    "give a file written by shearcell");
    }
  }
  return checkpoint ? describe_checkpoint(path) : describe_trajectory(path);
}

Snapshot read_trajectory_frame(const std::string& trajectory_path, std::int64_t frame) {
  return TrajectoryReader(trajectory_path).frame(frame);
}

std::vector<ObservableRecord> read_trajectory_observables(const std::string& trajectory_path,
                                                          std::int64_t limit) {
  return TrajectoryReader(trajectory_path).observables(limit);
}

std::vector<std::string> read_trajectory_frame_fields(const std::string& trajectory_path) {
  return TrajectoryReader(trajectory_path).frame_fields();
}

void read_trajectory_frames(const std::string& trajectory_path, std::int64_t limit,
                            const std::function<void(const Frame&)>& visit) {
  const TrajectoryReader reader(trajectory_path);
  const std::int64_t frames = std::min(limit, reader.frame_count());
  if (frames <= 0) return;
  const std::vector<std::int64_t> steps = reader.frame_steps();
  const std::vector<double> times = reader.frame_times();
  for (std::int64_t f = 0; f < frames; ++f) {
    const Snapshot s = reader.frame(f);
    const auto k = static_cast<std::size_t>(f);
    visit(Frame{f, steps[k], times[k], s.discs, s.cell, nullptr});
  }
}

}  // namespace shearcell::io
