#include "scene_equality.h"

#include <tuple>

namespace shearcell::json::testing {
namespace {

auto fields(const NormalLaw& n) {
  return std::tie(n.model, n.stiffness, n.damping);
}
auto fields(const SpringLaw& s) {
  return std::tie(s.stiffness, s.damping, s.mu_static, s.mu_dynamic);
}
auto fields(const RotationThreshold& t) {
  return std::tie(t.mu_c, t.force_sum, t.torque, t.lever, t.reset);
}
auto fields(const RadiusSpec& r) {
  return std::tie(r.distribution, r.min, r.max);
}
auto fields(const ListedDisc& d) {
  return std::tie(d.position, d.radius, d.velocity, d.angular_velocity);
}
auto fields(const StopCriteria& u) {
  return std::tie(u.kinetic_energy_per_disc, u.pressure_tolerance, u.critical_state);
}
auto fields(const Interval& i) {
  return std::tie(i.unit, i.value);
}
auto fields(const OutputFields& f) {
  return std::tie(f.position, f.velocity, f.angle, f.angular_velocity, f.force, f.torque,
                  f.contacts);
}
auto fields(const Integration& i) {
  return std::tie(i.dt, i.dt_fraction, i.characteristic_overlap, i.max_overlap, i.preset, i.skin);
}
auto fields(const Barostat& b) {
  return std::tie(b.mass, b.damping);
}

template <class T>
bool same(const T& a, const T& b) {
  return fields(a) == fields(b);
}
template <class T>
bool same(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

std::string contact_difference(const ContactModel& a, const ContactModel& b,
                               const std::string& at) {
  if (!same(a.normal, b.normal)) return at + ".normal";
  if (!same(a.tangential, b.tangential)) return at + ".tangential";
  if (!same(a.rolling, b.rolling)) return at + ".rolling";
  if (!same(a.rotation_threshold, b.rotation_threshold)) return at + ".rotation_threshold";
  return "";
}

std::string stage_difference(const Stage& a, const Stage& b, const std::string& at) {
  if (a.kind != b.kind) return at + ".kind";
  if (!same(a.until, b.until)) return at + ".until";
  if (std::tie(a.max_steps, a.solid_fraction, a.inertial_number, a.shear_rate, a.strain, a.steps,
               a.time) != std::tie(b.max_steps, b.solid_fraction, b.inertial_number, b.shear_rate,
                                   b.strain, b.steps, b.time)) {
    return at + " (a number)";
  }
  if (a.contact.has_value() != b.contact.has_value()) return at + ".contact";
  return a.contact ? contact_difference(*a.contact, *b.contact, at + ".contact") : "";
}

}  // namespace

std::string first_difference(const Scene& a, const Scene& b) {
  if (a.name != b.name) return "name";
  if (a.seed != b.seed) return "seed";
  const Particles& p = a.particles;
  const Particles& q = b.particles;
  if (std::tie(p.density, p.count, p.initial_solid_fraction, p.from_file, p.external_packing,
               p.frame) != std::tie(q.density, q.count, q.initial_solid_fraction, q.from_file,
                                    q.external_packing, q.frame)) {
    return "particles (a scalar)";
  }
  if (!same(p.radius, q.radius)) return "particles.radius";
  if (p.discs.size() != q.discs.size()) return "particles.discs (count)";
  for (std::size_t i = 0; i < p.discs.size(); ++i) {
    if (!same(p.discs[i], q.discs[i])) return "particles.discs[" + std::to_string(i) + "]";
  }
  if (auto d = contact_difference(a.contact, b.contact, "contact"); !d.empty()) return d;
  const Boundary& s = a.boundary;
  const Boundary& t = b.boundary;
  if (std::tie(s.type, s.confining_pressure, s.solid_fraction, s.box, s.aspect_ratio,
               s.wall_disc_radius, s.wall_mass) != std::tie(t.type, t.confining_pressure,
                                                            t.solid_fraction, t.box, t.aspect_ratio,
                                                            t.wall_disc_radius, t.wall_mass)) {
    return "boundary (a scalar)";
  }
  if (!same(s.barostat, t.barostat)) return "boundary.barostat";
  if (a.protocol.size() != b.protocol.size()) return "protocol (count)";
  for (std::size_t i = 0; i < a.protocol.size(); ++i) {
    const auto d =
        stage_difference(a.protocol[i], b.protocol[i], "protocol[" + std::to_string(i) + "]");
    if (!d.empty()) return d;
  }
  if (!same(a.integration, b.integration)) return "integration";
  if (!same(a.output.observables_every, b.output.observables_every)) {
    return "output.observables_every";
  }
  if (!same(a.output.frames_every, b.output.frames_every)) return "output.frames_every";
  if (!same(a.output.checkpoint_every, b.output.checkpoint_every)) {
    return "output.checkpoint_every";
  }
  if (!same(a.output.fields, b.output.fields)) return "output.fields";
  return "";
}

}  // namespace shearcell::json::testing
