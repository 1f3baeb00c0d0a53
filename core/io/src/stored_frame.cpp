#include "shearcell/io/stored_frame.h"

#include <algorithm>

#include "extendable_dataset.h"
#include "h5_location.h"
#include "trajectory_layout.h"
#include "trajectory_reader.h"

namespace shearcell::io {
namespace {

std::optional<FrameContacts> read_contacts(const TrajectoryReader& reader, std::int64_t index,
                                           const H5ErrorContext& ctx) {
  if (!reader.has_contacts()) return std::nullopt;
  const hid_t file = reader.file().id();
  const std::string c = TrajectoryLayout::contacts;
  auto offsets = ExtendableDataset::open(file, c + "/offset", ctx);
  const auto k = static_cast<hsize_t>(index);
  if (offsets.rows() < k + 2) return std::nullopt;  // a live writer's ragged tail
  const auto bounds = offsets.read<std::int64_t>(k, 2);
  const auto first = static_cast<hsize_t>(bounds[0]);
  const auto count = static_cast<hsize_t>(std::max<std::int64_t>(bounds[1] - bounds[0], 0));
  auto column = [&](const char* name) {
    return ExtendableDataset::open(file, c + "/" + name, ctx);
  };
  FrameContacts out;
  const auto pairs = column("pair").read<std::int32_t>(first, count);
  out.i.resize(count);
  out.j.resize(count);
  for (hsize_t r = 0; r < count; ++r) {
    out.i[r] = pairs[2 * r];
    out.j[r] = pairs[2 * r + 1];
  }
  out.normal_force = column("normal_force").read<double>(first, count);
  out.tangential_force = column("tangential_force").read<double>(first, count);
  out.sliding = column("sliding").read<std::uint8_t>(first, count);
  return out;
}

// The record of the same output step when frames and observables share a schedule,
// else the last one before it.
void find_strain(const TrajectoryReader& reader, StoredFrame& f, const H5ErrorContext& ctx) {
  const auto records = static_cast<hsize_t>(reader.observable_count());
  if (records == 0) return;
  const std::string o = TrajectoryLayout::observables;
  const auto steps = ExtendableDataset::open(reader.file().id(), o + "/p/step", ctx)
                         .read<std::int64_t>(0, records);
  const auto after = std::upper_bound(steps.begin(), steps.end(), f.step);
  if (after == steps.begin()) return;
  const auto r = static_cast<hsize_t>(std::distance(steps.begin(), after) - 1);
  f.strain = ExtendableDataset::open(reader.file().id(), o + "/strain/value", ctx)
                 .read<double>(r, 1)
                 .front();
  f.strain_step = steps[r];
}

}  // namespace

StoredFrame read_stored_frame(const std::string& path, std::int64_t index) {
  const TrajectoryReader reader(path);
  const std::int64_t frames = reader.frame_count();
  const std::int64_t resolved = index < 0 ? index + frames : index;
  if (resolved < 0 || resolved >= frames) {
    throw FrameOutOfRange(frames == 0 ? "the trajectory holds no complete frame yet"
                                      : "frame " + std::to_string(index) +
                                            " is out of range: the trajectory holds " +
                                            std::to_string(frames) + " frames (0 .. " +
                                            std::to_string(frames - 1) + ", or -1 for the latest)",
                          frames);
  }
  const H5ErrorContext& ctx = reader.file().context();
  StoredFrame f;
  f.index = resolved;
  f.frame_count = frames;
  f.snapshot = reader.frame(resolved);
  const auto k = static_cast<std::size_t>(resolved);
  f.step = reader.frame_steps()[k];
  f.time = reader.frame_times()[k];
  const auto fields = reader.frame_fields();
  f.has_blocked = std::find(fields.begin(), fields.end(), "blocked") != fields.end();
  f.contacts = read_contacts(reader, resolved, ctx);
  find_strain(reader, f, ctx);
  return f;
}

}  // namespace shearcell::io
