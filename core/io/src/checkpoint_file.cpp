#include "shearcell/io/checkpoint_file.h"

#include <unistd.h>

#include <utility>

#include "atomic_file_replace.h"
#include "h5_file.h"
#include "h5_location.h"
#include "shearcell/io/trajectory_writer.h"
#include "shearcell/version.h"

namespace shearcell::io {
namespace {

// One table per struct, used by both directions, so that a field added to Snapshot and
// to the table is written and read alike. Bumped when the layout changes incompatibly.
constexpr std::int64_t kFormatVersion = 1;
constexpr const char* kMarker = "checkpoint";

using DoubleArray = std::vector<double> DiscState::*;
const std::pair<const char*, DoubleArray> kDiscDoubles[] = {
    {"x", &DiscState::x},
    {"y", &DiscState::y},
    {"vx", &DiscState::vx},
    {"vy", &DiscState::vy},
    {"angle", &DiscState::angle},
    {"omega", &DiscState::omega},
    {"fx", &DiscState::fx},
    {"fy", &DiscState::fy},
    {"torque", &DiscState::torque},
    {"contact_torque", &DiscState::contact_torque},
    {"normal_sum", &DiscState::normal_sum},
    {"radius", &DiscState::radius},
    {"mass", &DiscState::mass},
    {"inertia", &DiscState::inertia},
    {"inv_mass", &DiscState::inv_mass},
    {"inv_inertia", &DiscState::inv_inertia},
};

const std::pair<const char*, double CellState::*> kCellFields[] = {
    {"lx", &CellState::lx},
    {"ly", &CellState::ly},
    {"lx_velocity", &CellState::lx_velocity},
    {"ly_velocity", &CellState::ly_velocity},
    {"stress_xx", &CellState::stress_xx},
    {"stress_yy", &CellState::stress_yy},
    {"le_offset", &CellState::le_offset},
    {"shear_rate", &CellState::shear_rate},
    {"bottom_y", &CellState::bottom_y},
    {"top_y", &CellState::top_y},
    {"top_vy", &CellState::top_vy},
    {"top_x", &CellState::top_x},
    {"top_vx", &CellState::top_vx},
    {"top_mass", &CellState::top_mass},
    {"wall_fx", &CellState::wall_fx},
    {"wall_fy", &CellState::wall_fy},
    {"bottom_fx", &CellState::bottom_fx},
    {"bottom_fy", &CellState::bottom_fy},
};

const std::pair<const char*, std::int64_t RunCursor::*> kCursorInts[] = {
    {"step", &RunCursor::step},
    {"stage_step", &RunCursor::stage_step},
    {"observables_written", &RunCursor::observables_written},
    {"frames_written", &RunCursor::frames_written},
    {"last_record_step", &RunCursor::last_record_step},
};
const std::pair<const char*, double RunCursor::*> kCursorDoubles[] = {
    {"time", &RunCursor::time},
    {"strain", &RunCursor::strain},
    {"stage_time", &RunCursor::stage_time},
    {"stage_strain", &RunCursor::stage_strain},
    {"next_observables", &RunCursor::next_observables},
    {"next_frame", &RunCursor::next_frame},
    {"next_checkpoint", &RunCursor::next_checkpoint},
};

// A field added to these structs without a row above would silently not survive a
// resume: make that a compile error instead.
static_assert(sizeof(CellState) == std::size(kCellFields) * sizeof(double),
              "CellState changed: update kCellFields (and the trajectory's cell columns)");
static_assert(sizeof(RunCursor) == (std::size(kCursorInts) + std::size(kCursorDoubles) + 2) * 8,
              "RunCursor changed: update kCursorInts / kCursorDoubles (+2: the two int fields)");
static_assert(sizeof(ContactSpring) == 32, "ContactSpring changed: update the springs group");
static_assert(sizeof(ContactForceState) == 8 + 7 * sizeof(std::vector<double>),
              "ContactForceState changed: update the analysis group (write/read_contact_forces)");

// The optional /analysis/contact_forces group: the run analysis's force accumulator.
constexpr const char* kAnalysisGroup = "analysis";
constexpr const char* kForcesGroup = "contact_forces";

void write_contact_forces(const H5Location& root, const ContactForceState& st,
                          const H5ErrorContext& ctx) {
  H5Handle a = root.create_group(kAnalysisGroup);
  H5Handle g = H5Location(a.get(), ctx).create_group(kForcesGroup);
  H5Location f(g.get(), ctx);
  const auto n = static_cast<hsize_t>(st.chunk_count());
  const auto kinds = static_cast<hsize_t>(ContactForceState::kKinds);
  f.set("items_per_chunk", st.items_per_chunk);
  f.set("kinds", static_cast<std::int64_t>(ContactForceState::kKinds));
  f.set("bins", static_cast<std::int64_t>(ContactForceState::kBins));
  f.write("strain_begin", st.strain_begin);
  f.write("strain_end", st.strain_end);
  f.write("items", st.items);
  f.write("counts", st.counts, {n, kinds, static_cast<hsize_t>(ContactForceState::kBins)});
  f.write("total", st.totals, {n, kinds});
  f.write("records", st.records, {n, kinds});
  f.write("zero_records", st.zero_records, {n, kinds});
}

std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

void write_contents(H5File& file, const Snapshot& s, const std::string& scene_json,
                    const ContactForceState* forces, const H5ErrorContext& ctx) {
  H5Location root(file.id(), ctx);
  root.set("shearcell_file", kMarker);
  root.set("format_version", kFormatVersion);
  root.set("version", shearcell::version_string());
  root.set("scene", scene_json);
  root.set("dt", s.dt);
  root.set("t_c", s.t_c);
  {
    H5Handle g = root.create_group("discs");
    H5Location d(g.get(), ctx);
    for (const auto& [name, member] : kDiscDoubles) d.write(name, s.discs.*member);
    d.write("blocked", s.discs.blocked);
    std::vector<std::int32_t> kind(s.discs.kind.size());
    for (std::size_t i = 0; i < kind.size(); ++i) {
      kind[i] = static_cast<std::int32_t>(s.discs.kind[i]);
    }
    d.write("kind", kind);
    d.write("id", s.discs.id);
  }
  {
    H5Handle g = root.create_group("springs");
    H5Location sp(g.get(), ctx);
    const std::size_t n = s.springs.size();
    std::vector<std::int32_t> i(n), j(n);
    std::vector<double> xt(n), xr(n);
    std::vector<std::uint8_t> sl(n), rs(n);
    for (std::size_t k = 0; k < n; ++k) {
      const ContactSpring& c = s.springs[k];
      i[k] = c.i;
      j[k] = c.j;
      xt[k] = c.xi_t;
      xr[k] = c.xi_r;
      sl[k] = c.sliding;
      rs[k] = c.rolling_sliding;
    }
    sp.write("i", i);
    sp.write("j", j);
    sp.write("xi_t", xt);
    sp.write("xi_r", xr);
    sp.write("sliding", sl);
    sp.write("rolling_sliding", rs);
  }
  {
    H5Handle g = root.create_group("cell");
    H5Location c(g.get(), ctx);
    for (const auto& [name, member] : kCellFields) c.set(name, s.cell.*member);
  }
  {
    H5Handle g = root.create_group("cursor");
    H5Location c(g.get(), ctx);
    for (const auto& [name, member] : kCursorInts) c.set(name, s.cursor.*member);
    for (const auto& [name, member] : kCursorDoubles) c.set(name, s.cursor.*member);
    // int fields: stage_index and compress_phase, stored as 64-bit integers.
    c.set("stage_index", static_cast<std::int64_t>(s.cursor.stage_index));
    c.set("compress_phase", static_cast<std::int64_t>(s.cursor.compress_phase));
  }
  // Bytes rather than a string: the engine's random state must come back byte for byte.
  root.write("rng_state", bytes_of(s.rng_state));
  if (forces) write_contact_forces(root, *forces, ctx);
}

}  // namespace

std::string checkpoint_temp_path(const std::string& path) {
  return path + ".tmp-" + std::to_string(::getpid());
}

void write_checkpoint(const std::string& path, const Snapshot& snapshot,
                      const std::string& scene_json, const ContactForceState* contact_forces) {
  H5ErrorContext ctx(path, "checkpoint");
  H5ErrorContext temp_ctx(checkpoint_temp_path(path), "checkpoint");
  H5File::check_creatable(ctx);  // name the checkpoint, not its temporary, in errors
  AtomicFileReplace replace(path, temp_ctx.path(), ctx);
  {
    H5File file = H5File::create(temp_ctx);
    write_contents(file, snapshot, scene_json, contact_forces, temp_ctx);
    file.close();
  }
  replace.commit();
}

namespace {

// Opens a checkpoint and checks that it is one this build reads.
H5File open_checkpoint(const H5ErrorContext& ctx) {
  H5File file = H5File::open(ctx, H5File::Access::read);
  H5Location root(file.id(), ctx);
  if (!root.has_attribute("shearcell_file") || root.get_string("shearcell_file") != kMarker) {
    if (root.has("h5md")) {
      throw TrajectoryNotCheckpoint(
          ctx.message("read it", "it is a trajectory, not a checkpoint",
                      "give the checkpoint (by default the trajectory's name + .ckpt)"));
    }
    ctx.fail_with("read it", "it is an HDF5 file but not a shearcell checkpoint",
                  "give a checkpoint written by shearcell");
  }
  const std::int64_t format = root.get_int("format_version");
  if (format != kFormatVersion) {
    ctx.fail_with("read it",
                  "its format version is " + std::to_string(format) + ", this build reads " +
                      std::to_string(kFormatVersion),
                  "use the shearcell version that wrote it");
  }
  return file;
}

}  // namespace

Snapshot read_checkpoint(const std::string& path, std::string* scene_json) {
  H5ErrorContext ctx(path, "checkpoint");
  H5File file = open_checkpoint(ctx);
  H5Location root(file.id(), ctx);
  Snapshot s;
  if (scene_json) *scene_json = root.get_string("scene");
  s.dt = root.get_double("dt");
  s.t_c = root.get_double("t_c");
  {
    H5Handle g = root.open_group("discs");
    H5Location d(g.get(), ctx);
    for (const auto& [name, member] : kDiscDoubles) s.discs.*member = d.read<double>(name);
    s.discs.blocked = d.read<std::uint8_t>("blocked");
    const auto kind = d.read<std::int32_t>("kind");
    s.discs.kind.resize(kind.size());
    for (std::size_t i = 0; i < kind.size(); ++i) s.discs.kind[i] = static_cast<DiscKind>(kind[i]);
    s.discs.id = d.read<std::int64_t>("id");
  }
  {
    H5Handle g = root.open_group("springs");
    H5Location sp(g.get(), ctx);
    const auto i = sp.read<std::int32_t>("i");
    const auto j = sp.read<std::int32_t>("j");
    const auto xt = sp.read<double>("xi_t");
    const auto xr = sp.read<double>("xi_r");
    const auto sl = sp.read<std::uint8_t>("sliding");
    const auto rs = sp.read<std::uint8_t>("rolling_sliding");
    const std::size_t n = i.size();
    if (j.size() != n || xt.size() != n || xr.size() != n || sl.size() != n || rs.size() != n) {
      ctx.fail_with("read its springs", "their arrays differ in length",
                    "the file is corrupt; use an earlier checkpoint");
    }
    s.springs.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      s.springs[k] = ContactSpring{i[k], j[k], xt[k], xr[k], sl[k], rs[k]};
    }
  }
  {
    H5Handle g = root.open_group("cell");
    H5Location c(g.get(), ctx);
    for (const auto& [name, member] : kCellFields) s.cell.*member = c.get_double(name);
  }
  {
    H5Handle g = root.open_group("cursor");
    H5Location c(g.get(), ctx);
    for (const auto& [name, member] : kCursorInts) s.cursor.*member = c.get_int(name);
    for (const auto& [name, member] : kCursorDoubles) s.cursor.*member = c.get_double(name);
    s.cursor.stage_index = static_cast<int>(c.get_int("stage_index"));
    s.cursor.compress_phase = static_cast<std::int32_t>(c.get_int("compress_phase"));
  }
  const auto rng = root.read<std::uint8_t>("rng_state");
  s.rng_state.assign(rng.begin(), rng.end());
  return s;
}

std::optional<ContactForceState> read_checkpoint_contact_forces(const std::string& path) {
  H5ErrorContext ctx(path, "checkpoint");
  H5File file = open_checkpoint(ctx);
  H5Location root(file.id(), ctx);
  if (!root.has(kAnalysisGroup)) return std::nullopt;  // older checkpoint, or no analysis
  H5Handle a = root.open_group(kAnalysisGroup);
  H5Location analysis_group(a.get(), ctx);
  if (!analysis_group.has(kForcesGroup)) return std::nullopt;
  H5Handle g = analysis_group.open_group(kForcesGroup);
  H5Location f(g.get(), ctx);
  const std::int64_t kinds = f.get_int("kinds"), bins = f.get_int("bins");
  if (kinds != static_cast<std::int64_t>(ContactForceState::kKinds) ||
      bins != static_cast<std::int64_t>(ContactForceState::kBins)) {
    ctx.fail_with("read its contact-force histograms",
                  "they have " + std::to_string(kinds) + " kinds of " + std::to_string(bins) +
                      " bins, this build uses " + std::to_string(ContactForceState::kKinds) +
                      " of " + std::to_string(ContactForceState::kBins),
                  "use the shearcell version that wrote it");
  }
  ContactForceState st;
  st.items_per_chunk = f.get_int("items_per_chunk");
  st.strain_begin = f.read<double>("strain_begin");
  st.strain_end = f.read<double>("strain_end");
  st.items = f.read<std::int64_t>("items");
  st.counts = f.read<std::int64_t>("counts");
  st.totals = f.read<std::int64_t>("total");
  st.records = f.read<std::int64_t>("records");
  st.zero_records = f.read<std::int64_t>("zero_records");
  const std::size_t n = st.items.size(), per = ContactForceState::kKinds;
  if (st.strain_begin.size() != n || st.strain_end.size() != n ||
      st.counts.size() != n * per * ContactForceState::kBins || st.totals.size() != n * per ||
      st.records.size() != n * per || st.zero_records.size() != n * per) {
    ctx.fail_with("read its contact-force histograms", "their arrays differ in length",
                  "the file is corrupt; use an earlier checkpoint");
  }
  return st;
}

}  // namespace shearcell::io
