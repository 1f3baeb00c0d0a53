#include "force_pass.h"

#include <algorithm>
#include <cmath>

namespace shearcell {

namespace {

void assign(laws::LudingSpring& spring, const SpringLaw& law) {
  spring.k = law.stiffness;
  spring.gamma = law.damping;
  spring.mu_s = law.mu_static;
  spring.mu_d = law.mu_dynamic;
}

}  // namespace

LawParameters LawParameters::from(const ContactModel& model) {
  LawParameters p;
  p.normal_model = model.normal.model;
  p.hertz = {model.normal.stiffness, model.normal.damping};
  p.linear = {model.normal.stiffness, model.normal.damping};
  p.has_tangential = model.tangential.has_value();
  if (model.tangential) assign(p.tangential, *model.tangential);
  p.has_rolling = model.rolling.has_value();
  if (model.rolling) assign(p.rolling, *model.rolling);
  p.has_threshold = model.rotation_threshold.has_value();
  if (model.rotation_threshold) p.mu_c = model.rotation_threshold->mu_c;
  return p;
}

namespace {

template <class Normal, class Tangential, class Rolling, PassMode Mode>
void force_pass(DiscState& d, NeighborList& list, const CellGeometry& geom,
                const LawParameters& params, double dt, PassTally& tally) {
  const Normal& normal = [&]() -> const Normal& {
    if constexpr (std::is_same_v<Normal, laws::HertzNormal>)
      return params.hertz;
    else
      return params.linear;
  }();
  const auto& tangential = params.tangential;
  const auto& rolling = params.rolling;

  const std::size_t n = d.size();
  std::fill(d.fx.begin(), d.fx.end(), 0.0);
  std::fill(d.fy.begin(), d.fy.end(), 0.0);
  std::fill(d.torque.begin(), d.torque.end(), 0.0);
  std::fill(d.normal_sum.begin(), d.normal_sum.end(), 0.0);
  // Every sum starts afresh; the per-contact buffers keep their capacity.
  tally.clear();
  if constexpr (Mode == PassMode::record) tally.contacts_of.assign(n, 0);
  double max_ratio = 0;
  std::int32_t worst_i = -1, worst_j = -1;

  const double* x = d.x.data();
  const double* y = d.y.data();
  const double* vx = d.vx.data();
  const double* vy = d.vy.data();
  const double* w = d.omega.data();
  const double* rad = d.radius.data();
  const double* inv_m = d.inv_mass.data();
  double* fx = d.fx.data();
  double* fy = d.fy.data();
  double* tq = d.torque.data();
  double* ns = d.normal_sum.data();
  auto& springs = list.springs;
  const std::size_t pairs = list.size();

  for (std::size_t k = 0; k < pairs; ++k) {
    const auto i = static_cast<std::size_t>(list.first_[k]);
    const auto j = static_cast<std::size_t>(list.second_[k]);
    double dx = x[i] - x[j], dy = y[i] - y[j], dvx = vx[i] - vx[j];
    geom.nearest_image(dx, dy, dvx);
    const double r_sum = rad[i] + rad[j];
    const double dist2 = dx * dx + dy * dy;
    if (dist2 >= r_sum * r_sum) {
      // Not touching: the contact (if there was one) ends and its springs with it.
      if constexpr (Tangential::enabled) {
        springs.xi_t[k] = 0;
        springs.sliding[k] = 0;
      }
      if constexpr (Rolling::enabled) {
        springs.xi_r[k] = 0;
        springs.rolling_sliding[k] = 0;
      }
      continue;
    }
    const double dist = std::sqrt(dist2);
    const double nx = dx / dist, ny = dy / dist;
    const double tx = -ny, ty = nx;
    const double h = r_sum - dist;
    const double r_ij = rad[i] * rad[j] / r_sum;
    const double m_ij = 1.0 / (inv_m[i] + inv_m[j]);  // wall discs: inv_m = 0, m_ij = m_free
    const double a_i = rad[i] - 0.5 * h, a_j = rad[j] - 0.5 * h;
    const double dvy = vy[i] - vy[j];
    const double v_n = dvx * nx + dvy * ny;
    const double v_t = dvx * tx + dvy * ty - (a_i * w[i] + a_j * w[j]);
    const double f_n = normal.magnitude(h, r_ij, m_ij, v_n);
    if (h > max_ratio * r_ij) {
      max_ratio = h / r_ij;
      worst_i = static_cast<std::int32_t>(i);
      worst_j = static_cast<std::int32_t>(j);
    }

    double f_t = 0, tau_roll = 0;
    bool slid = false;
    if constexpr (Tangential::enabled) {
      f_t = tangential.force(springs.xi_t[k], v_t, r_ij, m_ij, f_n, dt, slid);
      springs.sliding[k] = slid;
    }
    if constexpr (Rolling::enabled) {
      bool rolled = false;
      const double v_r = r_ij * (w[i] - w[j]);
      const double f_r = rolling.force(springs.xi_r[k], v_r, r_ij, m_ij, f_n, dt, rolled);
      springs.rolling_sliding[k] = rolled;
      tau_roll = r_ij * f_r;  // tau_i = R_ij (n x f_r)_z, tau_j = -tau_i
    }

    const double fxi = f_n * nx + f_t * tx, fyi = f_n * ny + f_t * ty;
    fx[i] += fxi;
    fy[i] += fyi;
    fx[j] -= fxi;
    fy[j] -= fyi;
    ns[i] += f_n;
    ns[j] += f_n;
    if constexpr (Tangential::enabled || Rolling::enabled) {
      // (l_i x f_t)_z = -a_i f_t and (l_j x -f_t)_z = -a_j f_t: same contact point, so the
      // pair's angular momentum is conserved.
      tq[i] += -a_i * f_t + tau_roll;
      tq[j] += -a_j * f_t - tau_roll;
    }
    if constexpr (Mode != PassMode::forces) {
      tally.virial[0][0] += fxi * dx;
      tally.virial[0][1] += fxi * dy;
      tally.virial[1][0] += fyi * dx;
      tally.virial[1][1] += fyi * dy;
    }
    if constexpr (Mode == PassMode::record) {
      ++tally.contacts_of[i];
      ++tally.contacts_of[j];
      const bool free_pair = d.kind[i] == DiscKind::free && d.kind[j] == DiscKind::free;
      if (free_pair) {
        ++tally.free_free;
        tally.fabric[0][0] += nx * nx;
        tally.fabric[0][1] += nx * ny;
        tally.fabric[1][0] += ny * nx;
        tally.fabric[1][1] += ny * ny;
      } else {
        ++tally.free_wall;
      }
      tally.sliding += slid;
      tally.forces.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), f_n, f_t,
                              tau_roll, static_cast<std::uint8_t>(slid)});
    }
  }
  tally.max_overlap_ratio = max_ratio;
  tally.worst_i = worst_i;
  tally.worst_j = worst_j;
}

template <class Normal, class Tangential, class Rolling>
ForcePassFn pick_mode(PassMode mode) {
  switch (mode) {
    case PassMode::forces:
      return &force_pass<Normal, Tangential, Rolling, PassMode::forces>;
    case PassMode::virial:
      return &force_pass<Normal, Tangential, Rolling, PassMode::virial>;
    case PassMode::record:
      return &force_pass<Normal, Tangential, Rolling, PassMode::record>;
  }
  return nullptr;
}

template <class Normal, class Tangential>
ForcePassFn pick_rolling(const LawParameters& p, PassMode mode) {
  return p.has_rolling ? pick_mode<Normal, Tangential, laws::Rolling>(mode)
                       : pick_mode<Normal, Tangential, laws::NoRolling>(mode);
}

template <class Normal>
ForcePassFn pick_tangential(const LawParameters& p, PassMode mode) {
  return p.has_tangential ? pick_rolling<Normal, laws::Tangential>(p, mode)
                          : pick_rolling<Normal, laws::NoTangential>(p, mode);
}

}  // namespace

ForcePassFn select_force_pass(const LawParameters& laws, PassMode mode) {
  return laws.normal_model == NormalModel::hertz ? pick_tangential<laws::HertzNormal>(laws, mode)
                                                 : pick_tangential<laws::LinearNormal>(laws, mode);
}

}  // namespace shearcell
