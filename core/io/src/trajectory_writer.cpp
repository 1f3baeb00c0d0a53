#include "shearcell/io/trajectory_writer.h"

#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

#include "extendable_dataset.h"
#include "h5_file.h"
#include "h5_location.h"
#include "trajectory_layout.h"

namespace shearcell::io {
namespace {

using Clock = std::chrono::steady_clock;

// Per-frame chunks hold exactly one frame: a frame's chunks are then written once, complete,
// and never rewritten, which keeps a SWMR file from growing and every flushed frame intact.
// The cap keeps one chunk <= 512 KiB for large runs (then the disc axis is split).
constexpr hsize_t kMaxDiscsPerChunk = 32768;
// Short series (step, time, observables, cell) are small and rewritten in place as they
// grow: left unfiltered their chunks keep their size and address, so no space is leaked.
constexpr hsize_t kSeriesChunk = 512;
// Contacts: a chunk of about one frame's contacts (~2 per disc), so that a frame
// completes about one chunk and the partial chunk recompressed at each flush stays small.
hsize_t contact_chunk(hsize_t discs) {
  return std::clamp<hsize_t>(2 * discs, 1024, 65536);
}
// Observables are buffered and written in batches: at most a second old (a live reader
// lags by no more), at most 4096 records (memory), and with every frame and before every
// checkpoint. A flush costs milliseconds; records can come thousands a second.
constexpr std::size_t kObservableBatch = 4096;
constexpr double kObservableFlushSeconds = 1.0;

std::vector<std::string> scalar_names() {
  std::vector<std::string> names;
  ObservableRecord{}.for_each_scalar([&](const char* n, double) { names.emplace_back(n); });
  return names;
}
std::vector<std::string> tensor_names() {
  std::vector<std::string> names;
  ObservableRecord{}.for_each_tensor([&](const char* n, const Mat2&) { names.emplace_back(n); });
  return names;
}

std::string default_author() {
  if (const char* u = std::getenv("USER"); u && *u) return u;
  return "unknown";
}

/// A time-independent per-disc dataset, allocated now and written at the first frame: under
/// SWMR no object may be created once appending has started.
H5Handle create_fixed(hid_t loc, const std::string& name, hid_t type, hsize_t n,
                      const H5ErrorContext& ctx) {
  H5Handle space(ctx.check(H5Screate_simple(1, &n, nullptr), "make the space of " + name));
  H5Handle dcpl(ctx.check(H5Pcreate(H5P_DATASET_CREATE), "make dataset properties"));
  H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY);
  return H5Handle(ctx.check(
      H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      "create dataset " + name));
}

void write_whole(const H5Handle& dset, hid_t type, const void* data, const std::string& name,
                 const H5ErrorContext& ctx) {
  ctx.check_status(H5Dwrite(dset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                   "write dataset " + name);
}

}  // namespace

void keep_freed_memory_in_process() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 4 << 20);   // zlib's state comes from the heap, not mmap
  mallopt(M_TRIM_THRESHOLD, 64 << 20);  // and the heap keeps it for the next chunk
#endif
}

struct TrajectoryWriter::Impl {
  H5ErrorContext ctx;
  H5File file;
  hsize_t n = 0;  // discs
  int deflate = 1;

  // frames: one clock (step, time) shared by hard links with every per-frame element
  ExtendableDataset frame_step, frame_time;
  std::map<std::string, ExtendableDataset> frame_values;  // by element name
  ExtendableDataset cell, edges, offset;
  H5Handle edges_fixed;
  bool edges_fixed_written = false;
  H5Handle radius, mass, id, kind;
  bool constants_written = false;
  // contacts (CSR)
  bool has_contacts = false;
  ExtendableDataset c_offset, c_pair, c_normal, c_tangential, c_rolling, c_sliding;
  // observables
  ExtendableDataset obs_step, obs_time, obs_stage;
  std::vector<std::pair<std::string, ExtendableDataset>> obs_scalars, obs_tensors;
  std::vector<ObservableRecord> pending;
  Clock::time_point last_flush = Clock::now();
  std::int64_t observables = 0;  // records accepted (written or pending)

  std::vector<double> scratch;
  std::vector<std::int32_t> scratch_i;
  std::vector<std::uint8_t> scratch_u;

  Impl(const std::string& path, H5File f) : ctx(path, "trajectory"), file(std::move(f)) {}

  void create_layout(const TrajectoryHeader& h);
  void open_layout();
  void write_observable_batch();
  void write_constants(const DiscState& d);
  void close_datasets();
};

void TrajectoryWriter::Impl::create_layout(const TrajectoryHeader& h) {
  const hid_t root = file.id();
  H5Location top(root, ctx);
  n = static_cast<hsize_t>(h.info.disc_count);
  deflate = std::clamp(h.deflate_level, 1, 9);

  {  // /h5md
    H5Handle g = top.create_group("h5md");
    H5Location h5md(g.get(), ctx);
    h5md.set("version", std::vector<std::int32_t>{1, 1});
    H5Handle author = h5md.create_group("author");
    H5Location(author.get(), ctx).set("name", h.author.empty() ? default_author() : h.author);
    H5Handle creator = h5md.create_group("creator");
    H5Location c(creator.get(), ctx);
    c.set("name", TrajectoryLayout::creator_name);
    c.set("version", h.code_version);
  }
  {  // /parameters: everything needed to reproduce the run
    H5Handle g = top.create_group("parameters");
    H5Location p(g.get(), ctx);
    p.set("scene", h.scene_json);
    p.set("seed", h.seed);
    p.set("dt", h.info.dt);
    p.set("t_c", h.info.t_c);
    p.set("dt_over_t_c", h.info.dt_over_t_c);
    p.set("contact_laws", h.info.contact_laws);
    p.set("disc_count", h.info.disc_count);
    p.set("free_disc_count", h.info.free_disc_count);
    p.set("version", h.code_version);
    p.set("build_flags", h.build_flags);
    p.set("boundary", std::string(to_string(h.boundary)));
  }

  H5Handle particles_root = top.create_group("particles");
  H5Handle discs = H5Location(particles_root.get(), ctx).create_group("discs");
  H5Location pd(discs.get(), ctx);
  const ChunkPolicy per_frame{1, deflate, kMaxDiscsPerChunk};
  const ChunkPolicy series{kSeriesChunk, 0, 0};

  // The frame clock lives in the first element written; the others link to it.
  auto add_clock = [&](H5Location& group) {
    if (!frame_step.valid()) {
      frame_step = ExtendableDataset::create(group.id(), "step", H5T_NATIVE_INT64, {}, series, ctx);
      frame_time =
          ExtendableDataset::create(group.id(), "time", H5T_NATIVE_DOUBLE, {}, series, ctx);
      H5Location(frame_time.id(), ctx).set("unit", "scene units");
    } else {
      group.link(frame_step.id(), "step");
      group.link(frame_time.id(), "time");
    }
  };
  const bool wanted[] = {h.fields.position,         h.fields.velocity, h.fields.angle,
                         h.fields.angular_velocity, h.fields.force,    h.fields.torque,
                         h.fields.angular_velocity};
  static_assert(std::size(wanted) == TrajectoryLayout::frame_elements.size());
  for (std::size_t k = 0; k < TrajectoryLayout::frame_elements.size(); ++k) {
    if (!wanted[k]) continue;
    const std::string name = TrajectoryLayout::frame_elements[k];
    H5Handle g = pd.create_group(name);
    H5Location el(g.get(), ctx);
    add_clock(el);
    const bool vector = name == "position" || name == "velocity" || name == "force";
    std::vector<hsize_t> row{n};
    if (vector) row.push_back(2);
    if (name == "blocked") {
      auto ds = ExtendableDataset::create(g.get(), "value", H5T_NATIVE_UINT8, row, per_frame, ctx);
      H5Location(ds.id(), ctx).set("meaning", "1 where mu_c blocked the disc's rotation");
      frame_values.emplace(name, std::move(ds));
      continue;
    }
    auto ds = ExtendableDataset::create(g.get(), "value", H5T_NATIVE_DOUBLE, row, per_frame, ctx);
    H5Location(ds.id(), ctx).set("unit", name == "angle" ? "rad" : "scene units");
    frame_values.emplace(name, std::move(ds));
  }
  {  // the cell, column by column, for packings read back from a frame
    H5Handle g = pd.create_group("cell");
    H5Location el(g.get(), ctx);
    add_clock(el);
    const auto cols = TrajectoryLayout::cell_columns();
    cell = ExtendableDataset::create(g.get(), "value", H5T_NATIVE_DOUBLE, {cols.size()},
                                     ChunkPolicy{64, 0, 0}, ctx);
    H5Location(cell.id(), ctx).set("columns", cols);
  }
  {  // box
    H5Handle g = pd.create_group("box");
    H5Location box(g.get(), ctx);
    box.set("dimension", std::int64_t{2});
    const bool walls = h.boundary == BoundaryType::walls;
    box.set("boundary", std::vector<std::string>{"periodic", walls ? "none" : "periodic"});
    if (h.box_fixed) {
      edges_fixed = create_fixed(g.get(), "edges", H5T_NATIVE_DOUBLE, 2, ctx);
      // shape [2]: created by create_fixed as [2]
    } else {
      H5Handle eg = box.create_group("edges");
      H5Location el(eg.get(), ctx);
      add_clock(el);
      edges = ExtendableDataset::create(eg.get(), "value", H5T_NATIVE_DOUBLE, {2}, series, ctx);
      H5Location(edges.id(), ctx).set("unit", "scene units");
    }
    if (h.boundary == BoundaryType::lees_edwards) {
      H5Handle og = box.create_group("offset");
      H5Location el(og.get(), ctx);
      add_clock(el);
      offset = ExtendableDataset::create(og.get(), "value", H5T_NATIVE_DOUBLE, {}, series, ctx);
      H5Location(offset.id(), ctx).set("unit", "scene units");
    }
  }
  radius = create_fixed(discs.get(), "radius", H5T_NATIVE_DOUBLE, n, ctx);
  mass = create_fixed(discs.get(), "mass", H5T_NATIVE_DOUBLE, n, ctx);
  id = create_fixed(discs.get(), "id", H5T_NATIVE_INT64, n, ctx);
  kind = create_fixed(discs.get(), "kind", H5T_NATIVE_INT32, n, ctx);
  H5Location(radius.get(), ctx).set("unit", "scene units");
  H5Location(mass.get(), ctx).set("unit", "scene units");
  H5Location(kind.get(), ctx).set("meaning", "0 free disc, 1 bottom-wall disc, 2 top-wall disc");

  if (h.fields.contacts) {
    has_contacts = true;
    H5Handle g = top.create_group("contacts");
    H5Location cg(g.get(), ctx);
    add_clock(cg);
    c_offset = ExtendableDataset::create(g.get(), "offset", H5T_NATIVE_INT64, {}, series, ctx);
    const std::int64_t zero = 0;
    c_offset.append_one(zero);
    const ChunkPolicy pc{contact_chunk(n), deflate, 0};
    c_pair = ExtendableDataset::create(g.get(), "pair", H5T_NATIVE_INT32, {2}, pc, ctx);
    c_normal = ExtendableDataset::create(g.get(), "normal_force", H5T_NATIVE_DOUBLE, {}, pc, ctx);
    c_tangential =
        ExtendableDataset::create(g.get(), "tangential_force", H5T_NATIVE_DOUBLE, {}, pc, ctx);
    c_rolling =
        ExtendableDataset::create(g.get(), "rolling_torque", H5T_NATIVE_DOUBLE, {}, pc, ctx);
    c_sliding = ExtendableDataset::create(g.get(), "sliding", H5T_NATIVE_UINT8, {},
                                          ChunkPolicy{4 * contact_chunk(n), deflate, 0}, ctx);
    cg.set("layout",
           "compressed sparse rows: contacts of frame k are rows offset[k] .. offset[k+1]-1; "
           "pair holds row indices into /particles/discs");
  }

  {  // observables: one clock, linked into every element
    H5Handle g = top.create_group("observables");
    H5Location og(g.get(), ctx);
    // unit: kDimensionless writes no unit attribute.
    auto element = [&](const std::string& name, const std::vector<hsize_t>& row, hid_t type,
                       hsize_t chunk, const char* unit) {
      H5Handle eg = og.create_group(name);
      H5Location el(eg.get(), ctx);
      if (!obs_step.valid()) {
        obs_step = ExtendableDataset::create(eg.get(), "step", H5T_NATIVE_INT64, {}, series, ctx);
        obs_time = ExtendableDataset::create(eg.get(), "time", H5T_NATIVE_DOUBLE, {}, series, ctx);
        H5Location(obs_time.id(), ctx).set("unit", "scene units");
      } else {
        el.link(obs_step.id(), "step");
        el.link(obs_time.id(), "time");
      }
      auto ds =
          ExtendableDataset::create(eg.get(), "value", type, row, ChunkPolicy{chunk, 0, 0}, ctx);
      if (*unit != '\0') H5Location(ds.id(), ctx).set("unit", unit);
      return ds;
    };
    for (const auto& o : kScalarObservables) {
      obs_scalars.emplace_back(o.name,
                               element(o.name, {}, H5T_NATIVE_DOUBLE, kSeriesChunk, o.unit));
    }
    for (const auto& o : kTensorObservables) {
      obs_tensors.emplace_back(o.name, element(o.name, {2, 2}, H5T_NATIVE_DOUBLE, 128, o.unit));
    }
    obs_stage = element("stage_index", {}, H5T_NATIVE_INT32, kSeriesChunk, kDimensionless);
  }
}

void TrajectoryWriter::Impl::open_layout() {
  const hid_t root = file.id();
  H5Location top(root, ctx);
  if (!top.has("h5md") || !top.has("particles/discs/cell/value") || !top.has("observables")) {
    ctx.fail_with("reopen it to resume", "it is not a complete shearcell trajectory",
                  "start the run again without --resume");
  }
  const std::string pd = TrajectoryLayout::particles;
  for (const char* name : TrajectoryLayout::frame_elements) {
    const std::string path = pd + "/" + name + "/value";
    if (top.has(path)) frame_values.emplace(name, ExtendableDataset::open(root, path, ctx));
  }
  cell = ExtendableDataset::open(root, pd + "/cell/value", ctx);
  frame_step = ExtendableDataset::open(root, pd + "/cell/step", ctx);
  frame_time = ExtendableDataset::open(root, pd + "/cell/time", ctx);
  if (top.is_group(pd + "/box/edges")) {
    edges = ExtendableDataset::open(root, pd + "/box/edges/value", ctx);
  } else if (top.has(pd + "/box/edges")) {
    edges_fixed = top.open_dataset(pd + "/box/edges");
    edges_fixed_written = true;
  }
  if (top.has(pd + "/box/offset/value")) {
    offset = ExtendableDataset::open(root, pd + "/box/offset/value", ctx);
  }
  radius = top.open_dataset(pd + "/radius");
  mass = top.open_dataset(pd + "/mass");
  id = top.open_dataset(pd + "/id");
  kind = top.open_dataset(pd + "/kind");
  n = static_cast<hsize_t>(H5Location(root, ctx).element_count(pd + "/radius"));
  if (top.has("contacts/offset")) {
    has_contacts = true;
    const std::string c = TrajectoryLayout::contacts;
    c_offset = ExtendableDataset::open(root, c + "/offset", ctx);
    c_pair = ExtendableDataset::open(root, c + "/pair", ctx);
    c_normal = ExtendableDataset::open(root, c + "/normal_force", ctx);
    c_tangential = ExtendableDataset::open(root, c + "/tangential_force", ctx);
    c_rolling = ExtendableDataset::open(root, c + "/rolling_torque", ctx);
    c_sliding = ExtendableDataset::open(root, c + "/sliding", ctx);
  }
  const std::string o = TrajectoryLayout::observables;
  const auto scalars = scalar_names();
  obs_step = ExtendableDataset::open(root, o + "/" + scalars.front() + "/step", ctx);
  obs_time = ExtendableDataset::open(root, o + "/" + scalars.front() + "/time", ctx);
  const auto value_path = [&o](const std::string& name) {
    std::string path = o;
    path.append("/").append(name).append("/value");
    return path;
  };
  for (const auto& name : scalars) {
    obs_scalars.emplace_back(name, ExtendableDataset::open(root, value_path(name), ctx));
  }
  for (const auto& name : tensor_names()) {
    obs_tensors.emplace_back(name, ExtendableDataset::open(root, value_path(name), ctx));
  }
  obs_stage = ExtendableDataset::open(root, o + "/stage_index/value", ctx);
}

void TrajectoryWriter::Impl::write_constants(const DiscState& d) {
  std::vector<std::int32_t> k(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) k[i] = static_cast<std::int32_t>(d.kind[i]);
  write_whole(radius, H5T_NATIVE_DOUBLE, d.radius.data(), "radius", ctx);
  write_whole(mass, H5T_NATIVE_DOUBLE, d.mass.data(), "mass", ctx);
  write_whole(id, H5T_NATIVE_INT64, d.id.data(), "id", ctx);
  write_whole(kind, H5T_NATIVE_INT32, k.data(), "kind", ctx);
  constants_written = true;
}

void TrajectoryWriter::Impl::write_observable_batch() {
  if (pending.empty()) return;
  const std::size_t m = pending.size();
  std::vector<double> column(m);
  // Values first, the clock last: a reader of a live file sees a value at least as long
  // as its step and time, and reads min(len(step), len(value)).
  std::size_t s = 0;
  for (auto& [name, ds] : obs_scalars) {
    for (std::size_t r = 0; r < m; ++r) {
      std::size_t k = 0;
      pending[r].for_each_scalar([&](const char*, double v) {
        if (k++ == s) column[r] = v;
      });
    }
    ds.append(column);
    ++s;
  }
  std::vector<double> tensor(4 * m);
  std::size_t t = 0;
  for (auto& [name, ds] : obs_tensors) {
    for (std::size_t r = 0; r < m; ++r) {
      std::size_t k = 0;
      pending[r].for_each_tensor([&](const char*, const Mat2& v) {
        if (k++ == t) {
          tensor[4 * r + 0] = v[0][0];
          tensor[4 * r + 1] = v[0][1];
          tensor[4 * r + 2] = v[1][0];
          tensor[4 * r + 3] = v[1][1];
        }
      });
    }
    ds.append(tensor);
    ++t;
  }
  std::vector<std::int32_t> stage(m);
  std::vector<std::int64_t> step(m);
  std::vector<double> time(m);
  for (std::size_t r = 0; r < m; ++r) {
    stage[r] = pending[r].stage_index;
    step[r] = pending[r].step;
    time[r] = pending[r].time;
  }
  obs_stage.append(stage);
  obs_step.append(step);
  obs_time.append(time);
  pending.clear();
}

void TrajectoryWriter::Impl::close_datasets() {
  frame_values.clear();
  for (auto* d : {&frame_step, &frame_time, &cell, &edges, &offset, &c_offset, &c_pair, &c_normal,
                  &c_tangential, &c_rolling, &c_sliding, &obs_step, &obs_time, &obs_stage}) {
    d->close();
  }
  obs_scalars.clear();
  obs_tensors.clear();
  for (auto* h : {&edges_fixed, &radius, &mass, &id, &kind}) h->reset();
}

TrajectoryWriter::TrajectoryWriter() = default;

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryHeader& header) {
  H5ErrorContext ctx(path, "trajectory");
  if (header.info.disc_count <= 0) {
    ctx.fail_with("create the file", "the run's disc count is not known yet",
                  "create the writer in on_start (RunInfo carries the count)");
  }
  impl_ = std::make_unique<Impl>(path, H5File::create(ctx));
  impl_->create_layout(header);
  // The whole tree exists now; from here on the file only grows, and a killed writer
  // leaves it readable up to the last flush.
  impl_->file.start_swmr_write();
  impl_->file.flush();
}

std::unique_ptr<TrajectoryWriter> TrajectoryWriter::reopen_for_resume(
    const std::string& path, std::int64_t frames_kept, std::int64_t observables_kept) {
  H5ErrorContext ctx(path, "trajectory");
  std::unique_ptr<TrajectoryWriter> w(new TrajectoryWriter());
  w->impl_ = std::make_unique<Impl>(path, H5File::open(ctx, H5File::Access::read_write));
  Impl& m = *w->impl_;
  m.open_layout();
  const auto frames_kept_u = static_cast<hsize_t>(std::max<std::int64_t>(frames_kept, 0));
  const auto obs_kept_u = static_cast<hsize_t>(std::max<std::int64_t>(observables_kept, 0));
  // Every dataset of a frame must reach the kept count: shorter ones mean frames the
  // checkpoint counts were lost, and the resumed file would have a hole.
  hsize_t frames_have = std::min(m.frame_step.rows(), m.cell.rows());
  for (auto& [name, ds] : m.frame_values) frames_have = std::min(frames_have, ds.rows());
  hsize_t obs_have = std::min(m.obs_step.rows(), m.obs_stage.rows());
  for (auto& [name, ds] : m.obs_scalars) obs_have = std::min(obs_have, ds.rows());
  if (frames_have < frames_kept_u || obs_have < obs_kept_u) {
    ctx.fail_with("resume it",
                  "it holds " + std::to_string(frames_have) + " frames and " +
                      std::to_string(obs_have) + " observable records, the checkpoint expects " +
                      std::to_string(frames_kept_u) + " and " + std::to_string(obs_kept_u),
                  "the trajectory and checkpoint do not belong together; start the run again");
  }
  for (auto& [name, ds] : m.frame_values) ds.truncate(frames_kept_u);
  for (auto* d : {&m.cell, &m.edges, &m.offset, &m.frame_step, &m.frame_time}) {
    if (d->valid()) d->truncate(frames_kept_u);
  }
  if (m.has_contacts) {
    std::int64_t kept_contacts = 0;
    if (m.c_offset.rows() > frames_kept_u) {
      kept_contacts = m.c_offset.read<std::int64_t>(frames_kept_u, 1)[0];
    }
    const auto c = static_cast<hsize_t>(kept_contacts);
    m.c_offset.truncate(frames_kept_u + 1);
    for (auto* d : {&m.c_pair, &m.c_normal, &m.c_tangential, &m.c_rolling, &m.c_sliding}) {
      d->truncate(c);
    }
  }
  for (auto& [name, ds] : m.obs_scalars) ds.truncate(obs_kept_u);
  for (auto& [name, ds] : m.obs_tensors) ds.truncate(obs_kept_u);
  for (auto* d : {&m.obs_stage, &m.obs_step, &m.obs_time}) d->truncate(obs_kept_u);
  m.observables = static_cast<std::int64_t>(obs_kept_u);
  m.constants_written = frames_kept_u > 0;
  m.file.flush();
  m.file.start_swmr_write();
  return w;
}

void TrajectoryWriter::clear_open_mark(const std::string& path) {
  H5ErrorContext ctx(path, "trajectory");
  H5File file = H5File::open(ctx, H5File::Access::read_write);  // clears the mark
  file.close();  // a file opened without SWMR closes with a clean superblock
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (const IoError&) {
    // A destructor cannot report; callers that care call close() themselves.
  }
}

void TrajectoryWriter::write_frame(const Frame& frame) {
  Impl& m = *impl_;
  if (!m.file.is_open()) m.ctx.fail_with("write a frame", "the file is closed", "");
  const DiscState& d = frame.discs;
  if (d.size() != m.n) {
    m.ctx.fail_with(
        "write a frame",
        "the frame has " + std::to_string(d.size()) + " discs, the file " + std::to_string(m.n),
        "the disc count of a run is fixed");
  }
  if (!m.constants_written) m.write_constants(d);
  auto& buf = m.scratch;
  auto write_pair = [&](const std::string& name, const std::vector<double>& a,
                        const std::vector<double>& b) {
    auto it = m.frame_values.find(name);
    if (it == m.frame_values.end()) return;
    buf.resize(2 * m.n);
    for (std::size_t i = 0; i < m.n; ++i) {
      buf[2 * i] = a[i];
      buf[2 * i + 1] = b[i];
    }
    it->second.append(buf.data(), 1, H5T_NATIVE_DOUBLE);
  };
  auto write_one = [&](const std::string& name, const std::vector<double>& a) {
    auto it = m.frame_values.find(name);
    if (it == m.frame_values.end()) return;
    it->second.append(a.data(), 1, H5T_NATIVE_DOUBLE);
  };
  write_pair("position", d.x, d.y);
  write_pair("velocity", d.vx, d.vy);
  write_one("angle", d.angle);
  write_one("angular_velocity", d.omega);
  if (auto it = m.frame_values.find("blocked"); it != m.frame_values.end()) {
    m.scratch_u.assign(m.n, 0);
    std::copy_n(d.blocked.begin(), std::min(d.blocked.size(), m.scratch_u.size()),
                m.scratch_u.begin());
    it->second.append(m.scratch_u.data(), 1, H5T_NATIVE_UINT8);
  }
  if (m.frame_values.count("force") || m.frame_values.count("torque")) {
    if (d.fx.size() != m.n || d.torque.size() != m.n) {
      m.ctx.fail_with("write a frame", "the frame carries no forces", "");
    }
    write_pair("force", d.fx, d.fy);
    write_one("torque", d.torque);
  }
  const CellState& c = frame.cell;
  const auto row = TrajectoryLayout::cell_row(c);
  m.cell.append(row.data(), 1, H5T_NATIVE_DOUBLE);
  // H5MD's box: the periodic length and the height (the wall gap for walls).
  const double height = c.ly > 0 ? c.ly : c.top_y - c.bottom_y;
  const double e[2] = {c.lx, height};
  if (m.edges.valid()) m.edges.append(e, 1, H5T_NATIVE_DOUBLE);
  if (m.edges_fixed.valid() && !m.edges_fixed_written) {
    write_whole(m.edges_fixed, H5T_NATIVE_DOUBLE, e, "box/edges", m.ctx);
    m.edges_fixed_written = true;
  }
  if (m.offset.valid()) m.offset.append_one(c.le_offset);
  if (m.has_contacts) {
    static const std::vector<ContactForce> none;
    const auto& cf = frame.contacts ? *frame.contacts : none;
    const std::size_t nc = cf.size();
    m.scratch_i.resize(2 * nc);
    m.scratch_u.resize(nc);
    for (std::size_t k = 0; k < nc; ++k) {
      m.scratch_i[2 * k] = cf[k].i;
      m.scratch_i[2 * k + 1] = cf[k].j;
      m.scratch_u[k] = cf[k].sliding;
    }
    m.c_pair.append(m.scratch_i.data(), nc, H5T_NATIVE_INT32);
    m.c_sliding.append(m.scratch_u.data(), nc, H5T_NATIVE_UINT8);
    auto column = [&](ExtendableDataset& ds, double ContactForce::*field) {
      buf.resize(nc);
      for (std::size_t k = 0; k < nc; ++k) buf[k] = cf[k].*field;
      ds.append(buf.data(), nc, H5T_NATIVE_DOUBLE);
    };
    column(m.c_normal, &ContactForce::normal_force);
    column(m.c_tangential, &ContactForce::tangential_force);
    column(m.c_rolling, &ContactForce::rolling_torque);
    m.c_offset.append_one(static_cast<std::int64_t>(m.c_pair.rows()));
  }
  m.frame_step.append_one(frame.step);
  m.frame_time.append_one(frame.time);
  flush();
}

void TrajectoryWriter::write_particle_constants(const DiscState& discs) {
  Impl& m = *impl_;
  if (m.constants_written || !m.file.is_open()) return;
  if (discs.size() != m.n) {
    m.ctx.fail_with(
        "write radius, mass, id and kind",
        "the state has " + std::to_string(discs.size()) + " discs, the file " + std::to_string(m.n),
        "the disc count of a run is fixed");
  }
  m.write_constants(discs);
  flush();
}

void TrajectoryWriter::write_observables(const ObservableRecord& record) {
  Impl& m = *impl_;
  if (!m.file.is_open()) m.ctx.fail_with("write observables", "the file is closed", "");
  m.pending.push_back(record);
  ++m.observables;
  const double since = std::chrono::duration<double>(Clock::now() - m.last_flush).count();
  if (m.pending.size() >= kObservableBatch || since >= kObservableFlushSeconds) flush();
}

void TrajectoryWriter::flush() {
  Impl& m = *impl_;
  if (!m.file.is_open()) return;
  m.write_observable_batch();
  m.file.flush();
  m.last_flush = Clock::now();
}

void TrajectoryWriter::close() {
  if (!impl_ || !impl_->file.is_open()) return;
  Impl& m = *impl_;
  try {
    m.write_observable_batch();
  } catch (...) {
    m.close_datasets();
    m.file.close();
    throw;
  }
  m.close_datasets();
  m.file.close();
}

std::int64_t TrajectoryWriter::frames_written() const {
  return static_cast<std::int64_t>(impl_->frame_step.rows());
}

std::int64_t TrajectoryWriter::observables_written() const {
  return impl_->observables;
}

}  // namespace shearcell::io
