#include "trajectory_reader.h"

#include <algorithm>

#include "extendable_dataset.h"
#include "h5_location.h"
#include "shearcell/io/trajectory_writer.h"
#include "trajectory_layout.h"

namespace shearcell::io {
namespace {

const std::string kDiscs = TrajectoryLayout::particles;

std::int64_t rows_of(const H5Location& top, const std::string& path) {
  const auto dims = top.shape(path);
  return dims.empty() ? 0 : static_cast<std::int64_t>(dims[0]);
}

}  // namespace

TrajectoryReader::TrajectoryReader(const std::string& path)
    : ctx_(path, "trajectory"), file_(H5File::open(ctx_, H5File::Access::read)) {
  H5Location top(file_.id(), ctx_);
  bool ours = top.has("h5md/creator");
  if (ours) {
    H5Handle creator = top.open_group("h5md/creator");
    const H5Location c(creator.get(), ctx_);
    ours = c.has_attribute("name") && c.get_string("name") == TrajectoryLayout::creator_name;
  }
  if (!ours || !top.has(kDiscs + "/radius")) {
    const bool checkpoint = top.has_attribute("shearcell_file");
    ctx_.fail_with(
        "read it",
        checkpoint ? "it is a checkpoint, not a trajectory"
                   : "it is an HDF5 file but not a shearcell trajectory "
                     "(no /h5md/creator named shearcell)",
        checkpoint ? "give the trajectory file" : "give a trajectory written by shearcell");
  }
  discs_ = static_cast<std::int64_t>(top.element_count(kDiscs + "/radius"));
  frames_ = std::min(rows_of(top, kDiscs + "/cell/step"), rows_of(top, kDiscs + "/cell/value"));
  for (const auto& f : frame_fields()) {
    std::string dataset = kDiscs;
    dataset.append("/").append(f).append("/value");
    frames_ = std::min(frames_, rows_of(top, dataset));
  }
  const std::string o = TrajectoryLayout::observables;
  observables_ = std::min(rows_of(top, o + "/p/step"), rows_of(top, o + "/stage_index/value"));
  // A file written before an observable existed lacks it: it reads as 0 (docs/trajectory.md).
  ObservableRecord{}.for_each_scalar([&](const char* name, double) {
    const std::string dataset = o + "/" + name + "/value";
    if (top.has(dataset)) observables_ = std::min(observables_, rows_of(top, dataset));
  });
}

std::vector<std::string> TrajectoryReader::frame_fields() const {
  H5Location top(file_.id(), ctx_);
  std::vector<std::string> out;
  for (const char* name : TrajectoryLayout::frame_elements) {
    if (top.has(kDiscs + "/" + name + "/value")) out.emplace_back(name);
  }
  return out;
}

bool TrajectoryReader::has_contacts() const {
  return H5Location(file_.id(), ctx_).has("contacts/offset");
}

std::vector<std::int64_t> TrajectoryReader::frame_steps() const {
  auto ds = ExtendableDataset::open(file_.id(), kDiscs + "/cell/step", ctx_);
  return ds.read<std::int64_t>(0, static_cast<hsize_t>(frames_));
}

std::vector<double> TrajectoryReader::frame_times() const {
  auto ds = ExtendableDataset::open(file_.id(), kDiscs + "/cell/time", ctx_);
  return ds.read<double>(0, static_cast<hsize_t>(frames_));
}

Snapshot TrajectoryReader::frame(std::int64_t index) const {
  if (index < 0) index += frames_;
  if (frames_ == 0 || index < 0 || index >= frames_) {
    ctx_.fail_with("read frame " + std::to_string(index),
                   "it holds " + std::to_string(frames_) + " complete frames",
                   "give a frame between 0 and " +
                       std::to_string(std::max<std::int64_t>(frames_ - 1, 0)) +
                       ", or -1 for the last");
  }
  const auto k = static_cast<hsize_t>(index);
  H5Location top(file_.id(), ctx_);
  if (!top.has(kDiscs + "/position/value")) {
    ctx_.fail_with("read frame " + std::to_string(index), "the trajectory stores no positions",
                   "start from a trajectory whose scene lists \"position\" in output.fields");
  }
  Snapshot s;
  DiscState& d = s.discs;
  const auto n = static_cast<std::size_t>(discs_);
  d.resize(n);
  d.radius = top.read<double>(kDiscs + "/radius");
  d.mass = top.read<double>(kDiscs + "/mass");
  d.id = top.read<std::int64_t>(kDiscs + "/id");
  const auto kind = top.read<std::int32_t>(kDiscs + "/kind");
  for (std::size_t i = 0; i < n; ++i) {
    d.kind[i] = static_cast<DiscKind>(kind[i]);
    // As DiscState::add: wall discs are kinematic, so their inverse mass and inertia are 0.
    d.inertia[i] = 0.5 * d.mass[i] * d.radius[i] * d.radius[i];
    const bool free = d.kind[i] == DiscKind::free;
    d.inv_mass[i] = free && d.mass[i] > 0 ? 1.0 / d.mass[i] : 0.0;
    d.inv_inertia[i] = free && d.inertia[i] > 0 ? 1.0 / d.inertia[i] : 0.0;
  }
  auto pairs = [&](const char* name, std::vector<double>& a, std::vector<double>& b) {
    if (!top.has(kDiscs + "/" + name + "/value")) return;
    auto ds = ExtendableDataset::open(file_.id(), kDiscs + "/" + name + "/value", ctx_);
    const auto v = ds.read<double>(k, 1);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = v[2 * i];
      b[i] = v[2 * i + 1];
    }
  };
  auto single = [&](const char* name, std::vector<double>& a) {
    if (!top.has(kDiscs + "/" + name + "/value")) return;
    auto ds = ExtendableDataset::open(file_.id(), kDiscs + "/" + name + "/value", ctx_);
    a = ds.read<double>(k, 1);
  };
  pairs("position", d.x, d.y);
  pairs("velocity", d.vx, d.vy);
  single("angle", d.angle);
  single("angular_velocity", d.omega);
  if (top.has(kDiscs + "/blocked/value")) {
    auto ds = ExtendableDataset::open(file_.id(), kDiscs + "/blocked/value", ctx_);
    d.blocked = ds.read<std::uint8_t>(k, 1);
  }
  auto cell = ExtendableDataset::open(file_.id(), kDiscs + "/cell/value", ctx_);
  s.cell = TrajectoryLayout::cell_from_row(cell.read<double>(k, 1));
  H5Handle params = top.open_group("parameters");
  H5Location p(params.get(), ctx_);
  s.dt = p.get_double("dt");
  s.t_c = p.get_double("t_c");
  return s;
}

std::vector<ObservableRecord> TrajectoryReader::observables(std::int64_t limit) const {
  const std::int64_t count = limit < 0 ? observables_ : std::min(limit, observables_);
  const auto m = static_cast<hsize_t>(count);
  std::vector<ObservableRecord> out(m);
  const std::string o = TrajectoryLayout::observables;
  auto open = [&](const std::string& name) {
    return ExtendableDataset::open(file_.id(), o + "/" + name, ctx_);
  };
  const auto step = open("p/step").read<std::int64_t>(0, m);
  const auto time = open("p/time").read<double>(0, m);
  const auto stage = open("stage_index/value").read<std::int32_t>(0, m);
  for (std::size_t r = 0; r < m; ++r) {
    out[r].step = step[r];
    out[r].time = time[r];
    out[r].stage_index = stage[r];
  }
  H5Location top(file_.id(), ctx_);
  ObservableRecord{}.for_each_scalar([&](const char* name, double) {
    if (!top.has(o + "/" + name + "/value")) return;
    const auto v = open(std::string(name) + "/value").read<double>(0, m);
    for (std::size_t r = 0; r < m; ++r) {
      out[r].for_each_scalar([&](const char* n2, double& field) {
        if (std::string_view(n2) == name) field = v[r];
      });
    }
  });
  ObservableRecord{}.for_each_tensor([&](const char* name, const Mat2&) {
    const auto v = open(std::string(name) + "/value").read<double>(0, m);
    for (std::size_t r = 0; r < m; ++r) {
      out[r].for_each_tensor([&](const char* n2, Mat2& field) {
        if (std::string_view(n2) == name) {
          field = Mat2{{{v[4 * r], v[4 * r + 1]}, {v[4 * r + 2], v[4 * r + 3]}}};
        }
      });
    }
  });
  return out;
}

}  // namespace shearcell::io
