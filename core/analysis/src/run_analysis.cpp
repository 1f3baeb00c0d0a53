#include "shearcell/analysis/run_analysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <limits>
#include <mutex>
#include <span>
#include <sstream>
#include <stdexcept>

#include "shearcell/analysis/force_histogram.h"
#include "shearcell/analysis/linear_fit.h"
#include "shearcell/analysis/strain_chunks.h"
#include "shearcell/analysis/velocity_profile_bins.h"

namespace shearcell::analysis {
namespace {

constexpr const char* kShear = "shear";

/// The three force histograms of one output step, merged as one.
struct ForceSet {
  ForceHistogram normal, tangential, rolling;
  void merge(const ForceSet& o) {
    normal.merge(o.normal);
    tangential.merge(o.tangential);
    rolling.merge(o.rolling);
  }
  /// In ContactForceState's kind order.
  std::array<ForceHistogram*, 3> kinds() { return {&normal, &tangential, &rolling}; }
  std::array<const ForceHistogram*, 3> kinds() const { return {&normal, &tangential, &rolling}; }
};
static_assert(ContactForceState::kKinds == 3, "ForceSet holds three histograms");

}  // namespace

const std::vector<std::string>& averaged_observables() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& o : kScalarObservables)
      if (o.averaged) out.emplace_back(o.name);
    return out;
  }();
  return names;
}

struct RunAnalysis::Impl {
  explicit Impl(const AnalysisOptions& o)
      : options(o), forces(o.max_chunks), velocity(o.max_chunks), translation(o.max_chunks) {}

  double sheared() const { return shear.empty() ? 0.0 : shear.back().strain - origin_strain; }
  void transient(AnalysisSummary& s, const CriticalStateWindow& w) const;
  void add_translation(const Frame& frame, double strain);
  CriticalStateWindow window() const;
  /// One scalar observable of the shear records from `begin` on.
  std::vector<double> window_series(const std::string& name, std::size_t begin) const;

  AnalysisOptions options;
  mutable std::mutex mutex;
  std::vector<ObservableRecord> shear;
  // The last record before shear started: where the strain is measured from, and q/p's
  // starting point for the transient hardness.
  bool have_pre = false;
  double pre_strain = 0, pre_q_over_p = 0;
  ObservableRecord pre_record;
  bool have_origin = false;
  double origin_strain = 0, origin_q_over_p = 0;
  StrainChunks<ForceSet> forces;
  StrainChunks<VelocityProfileBins> velocity;
  // Walls: the horizontal translation of each disc between successive shear frames over
  // the top wall's, binned by the disc's height at the first (the paper's meanNetTrans).
  StrainChunks<VelocityProfileBins> translation;
  struct LastFrame {
    bool valid = false;
    std::vector<double> x, y;  ///< by disc id; NaN for ids that are not free discs
    double top_x = 0, lx = 0, bottom_y = 0, gap = 0;
  } last_frame;
};

RunAnalysis::RunAnalysis() : RunAnalysis(AnalysisOptions{}) {}
RunAnalysis::RunAnalysis(const AnalysisOptions& options) : impl_(std::make_unique<Impl>(options)) {}
RunAnalysis::~RunAnalysis() = default;

void RunAnalysis::add_record(const ObservableRecord& record) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  if (record.stage != kShear) {
    if (m.shear.empty()) {
      m.have_pre = true;
      m.pre_strain = record.strain;
      m.pre_q_over_p = record.q_over_p;
      m.pre_record = record;
    }
    return;
  }
  if (m.shear.empty()) {
    m.have_origin = m.have_pre;
    m.origin_strain = m.have_pre ? m.pre_strain : 0.0;
    m.origin_q_over_p = m.pre_q_over_p;
  }
  m.shear.push_back(record);
}

void RunAnalysis::add_contact_forces(const ObservableRecord& record,
                                     const std::vector<ContactForce>& f) {
  if (record.stage != kShear || f.empty()) return;
  // Reduced to histograms outside the lock: the contacts are the bulk of the work.
  ForceSet set;
  std::vector<double> v(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) v[k] = f[k].normal_force;
  set.normal.add_normalised(v);
  for (std::size_t k = 0; k < f.size(); ++k) v[k] = f[k].tangential_force;
  set.tangential.add_normalised(v);
  for (std::size_t k = 0; k < f.size(); ++k) v[k] = f[k].rolling_torque;
  set.rolling.add_normalised(v);
  std::lock_guard lock(impl_->mutex);
  impl_->forces.add(record.strain, set);  // fixed-size histograms: a copy
}

void RunAnalysis::add_frame(const Frame& frame, const ObservableRecord& last_record) {
  if (last_record.stage != kShear) return;
  const CellState& cell = frame.cell;
  const bool walls = cell.top_y > cell.bottom_y;
  const double l = walls ? cell.top_y - cell.bottom_y : cell.ly;
  const double v = walls ? cell.top_vx : cell.shear_rate * cell.ly;
  if (!(l > 0) || !(std::abs(v) > 0) || !std::isfinite(v)) return;
  VelocityProfileBins bins(impl_->options.velocity_bins);
  const DiscState& d = frame.discs;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.kind[i] != DiscKind::free) continue;
    double y = walls ? (d.y[i] - cell.bottom_y) / l : d.y[i] / l;
    if (!walls) y -= std::floor(y);  // periodic in y: fold into [0, 1)
    bins.add(y, d.vx[i] / v);
  }
  bins.add_frame_count(1);
  std::lock_guard lock(impl_->mutex);
  impl_->velocity.add(last_record.strain, std::move(bins));
  if (walls) impl_->add_translation(frame, last_record.strain);
}

void RunAnalysis::Impl::add_translation(const Frame& frame, double strain) {
  const CellState& cell = frame.cell;
  const DiscState& d = frame.discs;
  LastFrame& last = last_frame;
  const double top_shift = cell.top_x - last.top_x;
  if (last.valid && std::abs(top_shift) > 0 && std::isfinite(top_shift)) {
    VelocityProfileBins bins(options.velocity_bins);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const auto id = static_cast<std::size_t>(d.id[i]);
      if (d.kind[i] != DiscKind::free || id >= last.x.size() || std::isnan(last.x[id])) continue;
      double dx = d.x[i] - last.x[id];
      dx -= last.lx * std::round(dx / last.lx);  // periodic in x: the shorter way
      bins.add((last.y[id] - last.bottom_y) / last.gap, dx / top_shift);
    }
    bins.add_frame_count(1);
    translation.add(strain, std::move(bins));
  }
  std::size_t ids = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    ids = std::max(ids, static_cast<std::size_t>(d.id[i]) + 1);
  last.x.assign(ids, std::numeric_limits<double>::quiet_NaN());
  last.y.assign(ids, 0.0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.kind[i] != DiscKind::free) continue;
    last.x[static_cast<std::size_t>(d.id[i])] = d.x[i];
    last.y[static_cast<std::size_t>(d.id[i])] = d.y[i];
  }
  last.top_x = cell.top_x;
  last.lx = cell.lx;
  last.bottom_y = cell.bottom_y;
  last.gap = cell.top_y - cell.bottom_y;
  last.valid = true;
}

double RunAnalysis::sheared_strain() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->sheared();
}

ContactForceState RunAnalysis::contact_force_state() const {
  constexpr std::size_t kinds = ContactForceState::kKinds, bins = ContactForceState::kBins;
  std::lock_guard lock(impl_->mutex);
  const auto& chunks = impl_->forces.chunks();
  ContactForceState st;
  st.items_per_chunk = impl_->forces.items_per_chunk();
  const std::size_t n = chunks.size();
  st.strain_begin.reserve(n);
  st.strain_end.reserve(n);
  st.items.reserve(n);
  st.counts.reserve(n * kinds * bins);
  for (auto* v : {&st.totals, &st.records, &st.zero_records}) v->reserve(n * kinds);
  for (const auto& c : chunks) {
    st.strain_begin.push_back(c.strain_begin);
    st.strain_end.push_back(c.strain_end);
    st.items.push_back(c.items);
    for (const ForceHistogram* h : c.data.kinds()) {
      for (std::size_t b = 0; b < bins; ++b) st.counts.push_back(h->count(b));
      st.totals.push_back(h->total());
      st.records.push_back(h->records());
      st.zero_records.push_back(h->zero_records());
    }
  }
  return st;
}

void RunAnalysis::restore_contact_force_state(const ContactForceState& st) {
  constexpr std::size_t kinds = ContactForceState::kKinds, bins = ContactForceState::kBins;
  const std::size_t n = st.items.size();
  if (st.strain_begin.size() != n || st.strain_end.size() != n ||
      st.counts.size() != n * kinds * bins || st.totals.size() != n * kinds ||
      st.records.size() != n * kinds || st.zero_records.size() != n * kinds) {
    throw std::invalid_argument("contact-force state: arrays of different chunk counts");
  }
  using Chunks = StrainChunks<ForceSet>;
  std::vector<Chunks::Chunk> chunks;
  chunks.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    ForceSet set;
    std::size_t j = 0;
    for (ForceHistogram* h : set.kinds()) {
      const std::size_t at = k * kinds + j++;
      *h = ForceHistogram::from_counts(
          std::span<const std::int64_t, bins>(st.counts.data() + at * bins, bins), st.totals[at],
          st.records[at], st.zero_records[at]);
    }
    chunks.push_back(Chunks::Chunk{st.strain_begin[k], st.strain_end[k], st.items[k], set});
  }
  std::lock_guard lock(impl_->mutex);
  // Restored into a copy first, so that a rejected state leaves the accumulator as it was.
  Chunks restored(impl_->options.max_chunks);
  restored.restore(st.items_per_chunk, std::move(chunks));
  impl_->forces = std::move(restored);
}

void RunAnalysis::Impl::transient(AnalysisSummary& s, const CriticalStateWindow& w) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.transient_hardness = s.peak_q_over_p = nan;
  if (shear.empty()) {
    s.transient_reason = "no shear records yet";
    return;
  }
  // The peak is looked for before the critical state starts, so that a fluctuation of the
  // steady state is not taken for it.
  std::size_t last = shear.size() - 1;
  if (w.reached && w.begin_index >= 1) last = static_cast<std::size_t>(w.begin_index);
  std::size_t top = 0;
  for (std::size_t k = 1; k <= last; ++k) {
    if (shear[k].q_over_p > shear[top].q_over_p) top = k;
  }
  s.peak_q_over_p = shear[top].q_over_p;
  // On a rounded or flat-topped peak the maximum is wherever the noise put it; the rise
  // ends at the first record within 2 noise deviations of it. The noise is the scatter
  // over the critical state, or else that of successive differences.
  double noise = 0;
  if (w.reached && shear.size() - static_cast<std::size_t>(w.begin_index) >= 2) {
    std::vector<double> tail;
    for (auto k = static_cast<std::size_t>(w.begin_index); k < shear.size(); ++k) {
      tail.push_back(shear[k].q_over_p);
    }
    noise = block_average(tail).stddev;
  } else if (last >= 2) {
    double ss = 0;
    for (std::size_t k = 1; k <= last; ++k) {
      const double dq = shear[k].q_over_p - shear[k - 1].q_over_p;
      ss += dq * dq;
    }
    noise = std::sqrt(ss / static_cast<double>(last) / 2.0);
  }
  std::size_t peak = top;
  for (std::size_t k = 0; k < top; ++k) {
    if (shear[k].q_over_p >= s.peak_q_over_p - 2 * noise) {
      peak = k;
      break;
    }
  }
  std::vector<double> x, y;
  if (have_origin) {
    x.push_back(origin_strain);
    y.push_back(origin_q_over_p);
  }
  const double q0 = have_origin ? origin_q_over_p : shear[0].q_over_p;
  const double level = q0 + options.hardness_rise_fraction * (s.peak_q_over_p - q0);
  for (std::size_t k = 0; k <= peak; ++k) {
    x.push_back(shear[k].strain);
    y.push_back(shear[k].q_over_p);
    if (shear[k].q_over_p >= level && x.size() >= 2) break;
  }
  const LinearFit fit = fit_line(x, y);
  if (!fit.ok) {
    s.transient_reason = "fewer than 2 records before the peak of q/p";
    return;
  }
  s.transient_hardness = fit.slope;
}

namespace {

void judge_homogeneity(VelocityProfile& p, const AnalysisOptions& options) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const LinearFit fit = fit_line(p.y_over_l, p.vx_over_v);
  if (!fit.ok) {
    p.slope = p.residual = nan;
    p.reason = "fewer than 2 bins of the velocity profile";
    return;
  }
  p.slope = fit.slope;
  p.residual = std::sqrt(fit.chi2 / static_cast<double>(p.y_over_l.size()));
  p.homogeneous = std::abs(p.slope - 1) <= options.profile_slope_tolerance &&
                  p.residual <= options.profile_residual_tolerance;
  if (!p.homogeneous) {
    std::ostringstream why;
    why << std::setprecision(3) << "not homogeneous shear: a line through the velocity profile has "
        << "slope " << p.slope << " (imposed 1, tolerance " << options.profile_slope_tolerance
        << ") and an rms residual of " << p.residual << " (tolerance "
        << options.profile_residual_tolerance << "): the wall layers slip or a shear band formed";
    p.reason = why.str();
  }
}

}  // namespace

AnalysisOptions analysis_options_for(const Scene& scene) {
  AnalysisOptions o;
  for (const Stage& st : scene.protocol) {
    if (st.kind == StageKind::shear && st.until.critical_state && st.strain) {
      o.critical_state_strain_cap = *st.strain;
      o.critical_state_mu_star_error = st.until.mu_star_error;
    }
  }
  return o;
}

CriticalStateWindow RunAnalysis::Impl::window() const {
  CriticalStateWindow w = detect_critical_state(shear, sheared(), options.critical_state);
  const auto& cap = options.critical_state_strain_cap;
  if (!cap) return w;
  w.strain_cap = *cap;
  w.mu_star_error = options.critical_state_mu_star_error;
  bool precise = true;
  if (w.reached && w.mu_star_error) {
    const std::vector<double> series =
        window_series("mu_star", static_cast<std::size_t>(w.begin_index));
    w.mu_star_window_error = block_average(series).estimate().error;
    // NaN (too few records for an error bar) is not precise enough.
    precise = *w.mu_star_window_error <= *w.mu_star_error;
  }
  char text[64];
  if (w.reached && precise) {
    w.ended_by = StageEnd::critical_state;
  } else if (w.sheared_strain >= *cap * (1 - 1e-9)) {
    w.ended_by = StageEnd::strain_cap;
    std::snprintf(text, sizeof text, "%.4g", *cap);
    w.reason = std::string("the strain cap ") + text +
               (w.reached ? " was sheared before mu*'s error bar met until.mu_star_error; "
                          : " was sheared without a critical state; ") +
               w.reason;
  }
  if (w.reached && !precise) {
    std::snprintf(text, sizeof text, "%.3g above the target %.3g", *w.mu_star_window_error,
                  *w.mu_star_error);
    w.reason += std::string("; mu*'s error bar over the window is ") + text;
  }
  return w;
}

std::vector<double> RunAnalysis::Impl::window_series(const std::string& name,
                                                     std::size_t begin) const {
  std::vector<double> series;
  series.reserve(shear.size() - std::min(begin, shear.size()));
  for (std::size_t k = begin; k < shear.size(); ++k) {
    shear[k].for_each_scalar([&](const char* key, double v) {
      if (name == key) series.push_back(v);
    });
  }
  return series;
}

CriticalStateWindow RunAnalysis::critical_state() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->window();
}

AnalysisSummary RunAnalysis::finish() const {
  std::lock_guard lock(impl_->mutex);
  const Impl& m = *impl_;
  AnalysisSummary s;
  s.window = m.window();
  const bool reached = s.window.reached;
  const double from = reached ? s.window.strain_begin : -std::numeric_limits<double>::infinity();
  const char* over = reached ? "critical_state" : "all_shear";

  if (reached) {
    const auto begin = static_cast<std::size_t>(s.window.begin_index);
    for (const std::string& name : averaged_observables()) {
      s.averages[name] = block_average(m.window_series(name, begin)).estimate();
    }
  }

  const ForceSet forces = m.forces.merged_from(from, ForceSet{});
  s.normal_force = fit_distribution(forces.normal, m.options.distribution);
  s.tangential_force = fit_distribution(forces.tangential, m.options.distribution);
  s.rolling_torque = fit_distribution(forces.rolling, m.options.distribution);
  for (Distribution* d : {&s.normal_force, &s.tangential_force, &s.rolling_torque}) d->over = over;

  s.velocity_profile =
      m.velocity.merged_from(from, VelocityProfileBins(m.options.velocity_bins)).profile();
  s.velocity_profile.over = over;
  s.translation_profile =
      m.translation.merged_from(from, VelocityProfileBins(m.options.velocity_bins)).profile();
  s.translation_profile.over = over;
  // Homogeneity is judged on the translations where there are any (walls): a frame's
  // velocities carry the grains' fluctuations, which a translation averages out.
  if (s.translation_profile.frames > 0) {
    judge_homogeneity(s.translation_profile, m.options);
    s.velocity_profile.slope = s.velocity_profile.residual =
        std::numeric_limits<double>::quiet_NaN();
    s.velocity_profile.homogeneous = s.translation_profile.homogeneous;
    s.velocity_profile.reason = s.translation_profile.reason;
  } else {
    judge_homogeneity(s.velocity_profile, m.options);
    s.translation_profile.slope = s.translation_profile.residual =
        std::numeric_limits<double>::quiet_NaN();
    s.translation_profile.reason = "no successive shear frames between walls";
  }
  if (m.have_pre) {
    m.pre_record.for_each_scalar([&](const char* key, double v) {
      for (const char* name :
           {"coordination", "coordination_no_rattlers", "coordination_free", "solid_fraction",
            "solid_fraction_bulk", "void_ratio", "p", "q_over_p", "anisotropy"})
        if (std::string_view(name) == key) s.before_shear[name] = v;
    });
  }

  m.transient(s, s.window);
  return s;
}

}  // namespace shearcell::analysis
