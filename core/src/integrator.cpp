#include "integrator.h"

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

/// omega += T / J dt/2 for every disc: the wall discs are glued in position, not in spin.
void kick_spin(DiscState& d, double half) {
  double* omega = d.omega.data();
  const double* tq = d.torque.data();
  const double* ij = d.inv_inertia.data();
  for (std::size_t i = 0; i < d.size(); ++i) omega[i] += tq[i] * ij[i] * half;
}

}  // namespace

void kick_and_drift(World& w, double dt, SpinSettings spin) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const Translation t(d);
  double* x = d.x.data();
  double* y = d.y.data();
  // The list's displacements are taken about the streaming profile (World::streaming_rate).
  const double profile_dt = w.streaming_rate() * dt, middle = 0.5 * w.cell.ly;
  for (std::size_t i = 0; i < w.free_count; ++i) {
    t.vx[i] += t.fx[i] * t.im[i] * half;
    t.vy[i] += t.fy[i] * t.im[i] * half;
    const double ddx = t.vx[i] * dt, ddy = t.vy[i] * dt;
    x[i] += ddx;
    y[i] += ddy;
    w.displace(i, ddx - profile_dt * (y[i] - middle), ddy);
  }
  if (spin.torque_active) kick_spin(d, half);
  if (spin.spin_any) {
    double* th = d.angle.data();
    const double* omega = d.omega.data();
    for (std::size_t i = 0; i < d.size(); ++i) th[i] += omega[i] * dt;
  }
}

double second_kick(World& w, double dt, SpinSettings spin) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const Translation t(d);
  double check = 0;
  for (std::size_t i = 0; i < w.free_count; ++i) {
    t.vx[i] += t.fx[i] * t.im[i] * half;
    t.vy[i] += t.fy[i] * t.im[i] * half;
    check += t.vx[i] + t.vy[i];
  }
  if (spin.torque_active) kick_spin(d, half);
  return check;
}

void wrap_free_discs(World& w) {
  DiscState& d = w.d;
  const bool le = w.lees_edwards(), periodic_y = w.periodic_y();
  const double lx = w.cell.lx, ly = w.cell.ly;
  for (std::size_t i = 0; i < w.free_count; ++i) {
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

void drag_free_discs(World& w, double factor) {
  DiscState& d = w.d;
  for (std::size_t i = 0; i < w.free_count; ++i) {
    d.vx[i] *= factor;
    d.vy[i] *= factor;
    d.omega[i] *= factor;
  }
}

}  // namespace shearcell
