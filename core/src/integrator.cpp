#include "integrator.h"

#include <cmath>

namespace shearcell {

void kick_and_drift(World& w, double dt, SpinSettings spin) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const std::size_t n = d.size(), free = w.free_count;
  double* x = d.x.data();
  double* y = d.y.data();
  double* vx = d.vx.data();
  double* vy = d.vy.data();
  const double* fx = d.fx.data();
  const double* fy = d.fy.data();
  const double* im = d.inv_mass.data();
  for (std::size_t i = 0; i < free; ++i) {
    vx[i] += fx[i] * im[i] * half;
    vy[i] += fy[i] * im[i] * half;
    const double ddx = vx[i] * dt, ddy = vy[i] * dt;
    x[i] += ddx;
    y[i] += ddy;
    w.displace(i, ddx, ddy);
  }
  double* omega = d.omega.data();
  if (spin.torque_active) {
    const double* tq = d.torque.data();
    const double* ij = d.inv_inertia.data();
    for (std::size_t i = 0; i < n; ++i) omega[i] += tq[i] * ij[i] * half;
  }
  if (spin.spin_any) {
    double* th = d.angle.data();
    for (std::size_t i = 0; i < n; ++i) th[i] += omega[i] * dt;
  }
}

double second_kick(World& w, double dt, SpinSettings spin) {
  DiscState& d = w.d;
  const double half = 0.5 * dt;
  const std::size_t n = d.size(), free = w.free_count;
  double* vx = d.vx.data();
  double* vy = d.vy.data();
  const double* fx = d.fx.data();
  const double* fy = d.fy.data();
  const double* im = d.inv_mass.data();
  double check = 0;
  for (std::size_t i = 0; i < free; ++i) {
    vx[i] += fx[i] * im[i] * half;
    vy[i] += fy[i] * im[i] * half;
    check += vx[i] + vy[i];
  }
  if (spin.torque_active) {
    double* omega = d.omega.data();
    const double* tq = d.torque.data();
    const double* ij = d.inv_inertia.data();
    for (std::size_t i = 0; i < n; ++i) omega[i] += tq[i] * ij[i] * half;
  }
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
