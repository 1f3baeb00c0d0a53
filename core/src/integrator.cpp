#include "integrator.h"

#include <algorithm>
#include <cmath>

namespace shearcell {

namespace {

/// The arrays of the translational kick (raw pointers: the loops vectorise).
struct Translation {
  double* vx;
  double* vy;
  const double* fx;
  const double* fy;
  const double* im;
  explicit Translation(DiscState& d)
      : vx(d.vx.data()), vy(d.vy.data()), fx(d.fx.data()), fy(d.fy.data()), im(d.inv_mass.data()) {}
};

/// omega += T / J dt/2 for every disc of the range: the wall discs are glued in position,
/// not in spin.
void kick_spin(DiscState& d, double half, DiscRange range) {
  double* omega = d.omega.data();
  const double* tq = d.torque.data();
  const double* ij = d.inv_inertia.data();
  for (std::size_t i = range.begin; i < range.end; ++i) omega[i] += tq[i] * ij[i] * half;
}

/// The free discs of a range.
std::size_t free_end(const World& w, DiscRange range) {
  return std::min(range.end, w.free_count);
}

}  // namespace

double kick_and_drift(World& w, double dt, SpinSettings spin, DiscRange range) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const Translation t(d);
  double* x = d.x.data();
  double* y = d.y.data();
  // The list's displacements are taken about the streaming profile (World::streaming_rate).
  const double profile_dt = w.streaming_rate() * dt, middle = 0.5 * w.cell.ly;
  double max_disp2 = 0;
  for (std::size_t i = range.begin, end = free_end(w, range); i < end; ++i) {
    t.vx[i] += t.fx[i] * t.im[i] * half;
    t.vy[i] += t.fy[i] * t.im[i] * half;
    const double ddx = t.vx[i] * dt, ddy = t.vy[i] * dt;
    x[i] += ddx;
    y[i] += ddy;
    max_disp2 = std::max(max_disp2, w.record_move(i, ddx - profile_dt * (y[i] - middle), ddy));
  }
  if (spin.torque_active) kick_spin(d, half, range);
  if (spin.spin_any) {
    double* th = d.angle.data();
    const double* omega = d.omega.data();
    for (std::size_t i = range.begin; i < range.end; ++i) th[i] += omega[i] * dt;
  }
  return max_disp2;
}

double second_kick(World& w, double dt, SpinSettings spin, DiscRange range) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const Translation t(d);
  double check = 0;
  for (std::size_t i = range.begin, end = free_end(w, range); i < end; ++i) {
    t.vx[i] += t.fx[i] * t.im[i] * half;
    t.vy[i] += t.fy[i] * t.im[i] * half;
    check += t.vx[i] + t.vy[i];
  }
  if (spin.torque_active) kick_spin(d, half, range);
  return check;
}

void wrap_free_discs(World& w, DiscRange range) {
  DiscState& d = w.d;
  const bool le = w.lees_edwards(), periodic_y = w.periodic_y();
  const double lx = w.cell.lx, ly = w.cell.ly;
  for (std::size_t i = range.begin, end = free_end(w, range); i < end; ++i) {
    if (periodic_y) {
      if (d.y[i] >= ly) {
        d.y[i] -= ly;
        if (le) {
          d.x[i] -= w.cell.le_offset;
          d.vx[i] -= w.cell.shear_rate * ly;
        }
      } else if (d.y[i] < 0) {
        d.y[i] += ly;
        if (le) {
          d.x[i] += w.cell.le_offset;
          d.vx[i] += w.cell.shear_rate * ly;
        }
      }
    }
    if (d.x[i] >= lx || d.x[i] < 0) d.x[i] -= lx * std::floor(d.x[i] / lx);
  }
}

void drag_free_discs(World& w, double factor, DiscRange range) {
  DiscState& d = w.d;
  for (std::size_t i = range.begin, end = free_end(w, range); i < end; ++i) {
    d.vx[i] *= factor;
    d.vy[i] *= factor;
    d.omega[i] *= factor;
  }
}

}  // namespace shearcell
