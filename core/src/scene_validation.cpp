// validate (scene_rules.h): the rules a scene's values must meet, whoever built it. Each
// error points into the scene's JSON form; a rule whose premises the caller could not read
// (`unread`, the codec's own errors) is skipped, since it would only repeat that error.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <string_view>
#include <utility>

#include "laws/normal_laws.h"
#include "shearcell/scene_rules.h"

namespace shearcell {
namespace {

/// Shortest text that reads back as the same double, as the codec writes numbers.
std::string shortest(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string child(const std::string& parent, std::string_view name) {
  return parent + "/" + std::string(name);
}

/// Whether the stage sets a field: `until` when it names any criterion.
bool stage_sets(const Stage& s, StageField field) {
  switch (field) {
    case StageField::until:
      return s.until.kinetic_energy_per_disc || s.until.pressure_tolerance ||
             s.until.critical_state;
    case StageField::solid_fraction:
      return s.solid_fraction.has_value();
    case StageField::max_steps:
      return s.max_steps.has_value();
    case StageField::inertial_number:
      return s.inertial_number.has_value();
    case StageField::shear_rate:
      return s.shear_rate.has_value();
    case StageField::strain:
      return s.strain.has_value();
    case StageField::steps:
      return s.steps.has_value();
    case StageField::time:
      return s.time.has_value();
  }
  return false;
}

/// Whether the boundary sets a field: a value, or one away from the struct's default.
bool boundary_sets(const Boundary& b, BoundaryField field) {
  switch (field) {
    case BoundaryField::solid_fraction:
      return b.solid_fraction.has_value();
    case BoundaryField::box:
      return b.box.has_value();
    case BoundaryField::barostat:
      return b.barostat.mass || b.barostat.damping;
    case BoundaryField::aspect_ratio:
      return b.aspect_ratio != Boundary{}.aspect_ratio;
    case BoundaryField::wall_disc_radius:
      return b.wall_disc_radius.has_value();
    case BoundaryField::wall_mass:
      return b.wall_mass.has_value();
    case BoundaryField::wall_discs:
      return b.wall_discs != Boundary{}.wall_discs;
  }
  return false;
}

class SceneChecker {
 public:
  SceneChecker(const Scene& scene, const SceneLimits& limits,
               const std::vector<std::string>& unread)
      : scene_(scene), limits_(limits), unread_(unread) {}

  std::vector<SceneError> run() {
    check_particle_limits();
    const bool one_form = check_particle_form();
    if (one_form) check_radius();
    check_boundary(one_form);
    check_springs(scene_.contact, "/contact", nullptr);
    for (std::size_t i = 0; i < scene_.protocol.size(); ++i) {
      const Stage& stage = scene_.protocol[i];
      const std::string at = "/protocol/" + std::to_string(i);
      check_stage(stage, at);
      check_step_limit(stage.steps, at + "/steps");
      check_step_limit(stage.max_steps, at + "/max_steps");
      if (stage.contact) check_springs(*stage.contact, at + "/contact", &scene_.contact);
    }
    if (scene_.integration.dt && scene_.integration.dt_fraction &&
        readable({"/integration/dt", "/integration/dt_fraction"})) {
      add("/integration/dt_fraction", "give dt or dt_fraction, not both");
    }
    check_output();
    check_hertz_time_scale();
    return std::move(errors_);
  }

 private:
  /// Whether `inner` is `outer` or a field under it.
  static bool within(std::string_view inner, std::string_view outer) {
    return inner.starts_with(outer) && (inner.size() == outer.size() || inner[outer.size()] == '/');
  }
  /// A premise the caller could not read whole: `pointer` is at or under an unread field,
  /// or an unread field is under it (a rule on an object whose field failed to parse would
  /// judge that field's default, not what the user wrote).
  bool unread(std::string_view pointer) const {
    return std::any_of(unread_.begin(), unread_.end(), [&](const std::string& u) {
      return within(pointer, u) || within(u, pointer);
    });
  }
  bool readable(std::initializer_list<std::string_view> premises) const {
    return std::none_of(premises.begin(), premises.end(),
                        [&](std::string_view p) { return unread(p); });
  }

  void add(std::string pointer, std::string detail, SceneErrorKind kind = SceneErrorKind::invalid) {
    errors_.push_back({std::move(pointer), std::move(detail), kind});
  }

  // --- particles -----------------------------------------------------------------------

  void check_particle_limits() {
    const std::string detail =
        "exceeds the limit max_particles = " + std::to_string(limits_.max_particles);
    const Particles& p = scene_.particles;
    if (p.count > limits_.max_particles) {
      add("/particles/count", detail, SceneErrorKind::particle_limit);
    }
    if (static_cast<std::int64_t>(p.discs.size()) > limits_.max_particles) {
      add("/particles/discs", detail, SceneErrorKind::particle_limit);
    }
  }

  /// Generated (count), listed (discs) or a packing: exactly one. True when that holds.
  bool check_particle_form() {
    const Particles& p = scene_.particles;
    if (!readable({"/particles/count", "/particles/discs", "/particles/from_file"})) return false;
    const int forms = int{p.count > 0} + int{p.listed()} + int{p.from_packing()};
    if (forms == 0) {
      add("/particles",
          "needs one form: count and radius (generated discs), discs (listed), or from_file "
          "(a packing)");
    } else if (forms > 1) {
      add("/particles",
          "give exactly one form of count (generated), discs (listed) and from_file (a "
          "packing)");
    }
    if (p.frame && !p.from_packing() && readable({"/particles/frame"})) {
      add("/particles/frame", "only with a packing: the frame of its trajectory (from_file)");
    }
    return forms == 1;
  }

  void check_radius() {
    const Particles& p = scene_.particles;
    const RadiusSpec& r = p.radius;
    if (p.count == 0 || !readable({"/particles/radius"})) return;
    if (r.distribution == RadiusDistribution::monodisperse) {
      if (r.max != r.min) {
        add("/particles/radius/max",
            "must equal min (" + shortest(r.min) + ") for monodisperse discs, or be left out");
      }
    } else if (r.max < r.min) {
      add("/particles/radius/max",
          "must be >= min (" + shortest(r.min) + "), got " + shortest(r.max));
    }
  }

  /// Listed discs: each centre inside the box, no two at one point (n = d / |d| is 0/0).
  void check_listed_discs(const Vec2& box) {
    const std::vector<ListedDisc>& discs = scene_.particles.discs;
    const auto position_of = [](std::size_t i) {
      return "/particles/discs/" + std::to_string(i) + "/position";
    };
    for (std::size_t i = 0; i < discs.size(); ++i) {
      const Vec2 p = discs[i].position;
      if (!(p[0] >= 0 && p[0] < box[0] && p[1] >= 0 && p[1] < box[1]) &&
          readable({position_of(i)})) {
        add(position_of(i),
            "lies outside the box [0, " + shortest(box[0]) + ") x [0, " + shortest(box[1]) + ")");
      }
    }
    std::vector<std::size_t> order(discs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return discs[a].position < discs[b].position ||
             (discs[a].position == discs[b].position && a < b);
    });
    for (std::size_t k = 1; k < order.size(); ++k) {
      if (discs[order[k]].position != discs[order[k - 1]].position) continue;
      if (!readable({position_of(order[k]), position_of(order[k - 1])})) continue;
      add(position_of(order[k]), "has the same centre as disc " + std::to_string(order[k - 1]) +
                                     ": coincident discs have no contact normal; move one of them");
    }
  }

  // --- boundary ------------------------------------------------------------------------

  void check_boundary(bool one_form) {
    const Boundary& b = scene_.boundary;
    const Particles& p = scene_.particles;
    if (!readable({"/boundary/type"})) return;
    for (const BoundaryField field : kBoundaryFields) {
      const std::string at = child("/boundary", to_string(field));
      if (!boundary_sets(b, field) || !readable({at})) continue;
      if (const auto refusal = boundary_refusal(b.type, field)) add(at, "not allowed " + *refusal);
    }
    const bool listed = one_form && p.listed();
    if (b.type == BoundaryType::walls) {
      if (!b.confining_pressure && readable({"/boundary/confining_pressure"})) {
        add("/boundary/confining_pressure",
            "required: a number > 0 (walls are pressure controlled)");
      }
      if (b.wall_discs == WallDiscs::polydisperse && b.wall_disc_radius &&
          readable({"/boundary/wall_discs", "/boundary/wall_disc_radius"})) {
        add("/boundary/wall_disc_radius",
            "not allowed with wall_discs 'polydisperse': its radii are drawn like the grains'");
      }
      if (listed) {
        add("/boundary/type",
            "walls need generated discs or a packing; listed discs go in a periodic or "
            "lees_edwards box");
      }
      return;
    }
    if (b.type == BoundaryType::lees_edwards && boundary_sets(b, BoundaryField::barostat) &&
        !b.confining_pressure && readable({"/boundary/barostat", "/boundary/confining_pressure"})) {
      add("/boundary/barostat", "only with confining_pressure: it controls the cell height");
    }
    const int controls = int{b.confining_pressure.has_value()} + int{b.solid_fraction.has_value()} +
                         int{b.box.has_value()};
    if (controls != 1 &&
        readable({"/boundary/confining_pressure", "/boundary/solid_fraction", "/boundary/box"})) {
      add("/boundary", std::string(controls == 0 ? "needs" : "give exactly") +
                           " one of confining_pressure, solid_fraction and box");
    }
    if (!readable({"/boundary/box"})) return;
    if (listed && !b.box) {
      add("/boundary/box", "required: [Lx, Ly]: listed discs need the box they lie in");
    }
    if (one_form && p.count > 0 && b.box) {
      add("/boundary/box",
          "not allowed with generated discs (their box follows from count and "
          "initial_solid_fraction; give solid_fraction or confining_pressure)");
    }
    if (listed && b.box) check_listed_discs(*b.box);
  }

  // --- protocol ------------------------------------------------------------------------

  void check_stage(const Stage& s, const std::string& at) {
    if (!readable({child(at, "stage")})) return;
    const Boundary& b = scene_.boundary;
    const std::string kind = to_string(s.kind);
    const auto pointer = [&](StageField f) { return child(at, to_string(f)); };
    for (const StageField field : kStageFields) {
      if (stage_sets(s, field) && !stage_takes(s.kind, field) && readable({pointer(field)})) {
        add(pointer(field), "not allowed in a '" + kind + "' stage");
      }
    }
    check_until(s, child(at, "until"));
    const auto exactly_one = [&](StageField a, StageField c) {
      if (!readable({pointer(a), pointer(c)})) return;
      const bool has_a = stage_sets(s, a);
      const bool has_c = stage_sets(s, c);
      if (has_a && has_c) {
        add(pointer(c), std::string("give ") + to_string(a) + " or " + to_string(c) + ", not both");
      } else if (!has_a && !has_c) {
        add(at, "a '" + kind + "' stage needs " + to_string(a) + " or " + to_string(c));
      }
    };
    // critical_state counts as an end here: outside a shear stage check_until refuses it
    // by name, and one error is enough.
    const bool has_end =
        s.until.kinetic_energy_per_disc || s.until.pressure_tolerance || s.until.critical_state;
    using enum StageField;
    switch (s.kind) {
      case StageKind::compress: {
        if (!readable({pointer(solid_fraction), pointer(until), "/boundary/solid_fraction",
                       "/boundary/confining_pressure"})) {
          break;
        }
        const bool target_fraction = s.solid_fraction || b.solid_fraction;
        if (!target_fraction && !b.confining_pressure) {
          add(at,
              "a compress stage needs a target: boundary.confining_pressure, "
              "boundary.solid_fraction or its own solid_fraction");
        } else if (!target_fraction && !has_end) {
          add(at, "a compress stage to a pressure needs an end: until");
        }
        break;
      }
      case StageKind::shear:
        if (b.type == BoundaryType::periodic && readable({"/boundary/type"})) {
          add(child(at, "stage"),
              "a shear stage needs a lees_edwards or walls boundary, not periodic");
        }
        exactly_one(inertial_number, shear_rate);
        exactly_one(strain, steps);
        if (s.until.critical_state && s.steps && readable({pointer(until), pointer(steps)})) {
          add(pointer(steps),
              "until.critical_state caps the stage by strain: give strain, not steps");
        }
        if (s.inertial_number && !b.confining_pressure &&
            readable({pointer(inertial_number), "/boundary/confining_pressure"})) {
          add(pointer(inertial_number),
              "needs boundary.confining_pressure (I = <d> shear_rate "
              "sqrt(density / confining_pressure)); use shear_rate");
        }
        break;
      case StageKind::relax:
        if (!has_end && !s.steps && readable({pointer(until), pointer(steps)})) {
          add(at, "a relax stage needs until, steps, or both");
        }
        if (s.steps && s.max_steps && readable({pointer(steps), pointer(max_steps)})) {
          add(pointer(max_steps), "not allowed with steps: the stage ends after them");
        }
        break;
      case StageKind::run:
        exactly_one(steps, time);
        break;
    }
  }

  /// A shear stage ends on the critical state (its strain the cap); compress and relax on
  /// a kinetic energy or a pressure.
  void check_until(const Stage& s, const std::string& at) {
    if (!stage_takes(s.kind, StageField::until) || !readable({at})) return;
    const StopCriteria& u = s.until;
    if (s.kind == StageKind::shear) {
      const auto refuse = [&](bool set, const char* name) {
        if (set)
          add(child(at, name),
              "not allowed in a shear stage (it ends on critical_state or its strain)");
      };
      refuse(u.kinetic_energy_per_disc.has_value(), "kinetic_energy_per_disc");
      refuse(u.pressure_tolerance.has_value(), "pressure_tolerance");
      if (u.mu_star_error && !u.critical_state)
        add(child(at, "mu_star_error"),
            "needs critical_state: true (the error bar is mu*'s over the critical-state window)");
      return;
    }
    if (u.critical_state) add(child(at, "critical_state"), "not allowed outside a shear stage");
    if (u.mu_star_error) add(child(at, "mu_star_error"), "not allowed outside a shear stage");
    if (u.pressure_tolerance && !scene_.boundary.confining_pressure &&
        readable({"/boundary/confining_pressure"})) {
      add(child(at, "pressure_tolerance"), "needs boundary.confining_pressure to compare against");
    }
  }

  void check_step_limit(const std::optional<std::int64_t>& steps, std::string pointer) {
    if (steps && *steps > limits_.max_steps) {
      add(std::move(pointer), "exceeds the limit max_steps = " + std::to_string(limits_.max_steps),
          SceneErrorKind::step_limit);
    }
  }

  /// physics.md: mu_d > mu_s would break the saturation bound of the rotation threshold.
  /// A stage's block inherited unchanged from the scene is checked once, at the scene's.
  void check_springs(const ContactModel& model, const std::string& at,
                     const ContactModel* inherited_from) {
    const auto check = [&](const char* name, const std::optional<SpringLaw>& law,
                           const std::optional<SpringLaw>* parent) {
      if (!law || (parent && *parent == law)) return;
      const std::string block = child(at, name);
      if (law->mu_dynamic && *law->mu_dynamic > law->mu_static &&
          readable({child(block, "mu_static")})) {
        add(child(block, "mu_dynamic"), "must be <= mu_static (" + shortest(law->mu_static) +
                                            "), got " + shortest(*law->mu_dynamic));
      }
    };
    check("tangential", model.tangential, inherited_from ? &inherited_from->tangential : nullptr);
    check("rolling", model.rolling, inherited_from ? &inherited_from->rolling : nullptr);
  }

  // --- output and time step ------------------------------------------------------------

  void check_output() {
    const Output& o = scene_.output;
    const std::array intervals{&o.observables_every, &o.frames_every, &o.checkpoint_every};
    bool stages_readable = readable({"/protocol"});
    for (std::size_t i = 0; i < scene_.protocol.size(); ++i) {
      stages_readable = stages_readable && readable({"/protocol/" + std::to_string(i) + "/stage"});
    }
    const bool has_shear = std::any_of(scene_.protocol.begin(), scene_.protocol.end(),
                                       [](const Stage& s) { return s.kind == StageKind::shear; });
    for (std::size_t k = 0; k < kOutputIntervals.size(); ++k) {
      const std::optional<Interval>& interval = *intervals[k];
      if (!interval) continue;
      const std::string at =
          child(child("/output", to_string(kOutputIntervals[k])), to_string(interval->unit));
      if (!readable({at})) continue;
      const auto& units = interval_units(kOutputIntervals[k]);
      if (std::find(units.begin(), units.end(), interval->unit) == units.end()) {
        std::string listing;
        for (const IntervalUnit unit : units) {
          listing += (listing.empty() ? "" : ", ") + std::string(to_string(unit));
        }
        add(at, std::string("not allowed: ") + to_string(kOutputIntervals[k]) + " takes one of " +
                    listing);
      } else if (interval->unit == IntervalUnit::strain && !has_shear && stages_readable) {
        add(at, "a strain interval needs a shear stage in the protocol");
      }
    }
  }

  /// A dt_fraction of a contact time whose stiffness depends on the overlap (Hertz) needs
  /// h* (hertz_overlap_source); a packing's velocities are unknown until it is read, so the
  /// engine reports that case at setup.
  void check_hertz_time_scale() {
    const Particles& p = scene_.particles;
    if (scene_.integration.dt || p.from_packing() ||
        !readable(
            {"/particles", "/boundary/type", "/boundary/confining_pressure", "/integration/dt"})) {
      return;
    }
    const auto needs_overlap = [](const NormalLaw& law) {
      return laws::NormalLaws::visit(law.model, [](auto l) {
        return decltype(l)::stiffness_needs_overlap ? decltype(l)::name : nullptr;
      });
    };
    const char* law = needs_overlap(scene_.contact.normal);
    for (const Stage& stage : scene_.protocol) {
      if (!law && stage.contact) law = needs_overlap(stage.contact->normal);
    }
    double max_speed = 0;
    for (const ListedDisc& d : p.discs) {
      max_speed = std::max(max_speed, std::hypot(d.velocity[0], d.velocity[1]));
    }
    if (!law || hertz_overlap_source(scene_, max_speed) != HertzOverlapSource::none) return;
    // At the dt_fraction that asks for t_c, when the scene gives one (even unreadable).
    const bool given = scene_.integration.dt_fraction || unread("/integration/dt_fraction");
    add(given ? "/integration/dt_fraction" : "/integration",
        std::string("dt_fraction of a ") + law +
            " contact time needs a force scale: give boundary.confining_pressure, "
            "integration.characteristic_overlap, moving discs, or an absolute dt");
  }

  const Scene& scene_;
  const SceneLimits& limits_;
  const std::vector<std::string>& unread_;
  std::vector<SceneError> errors_;
};

}  // namespace

std::vector<SceneError> validate(const Scene& scene, const SceneLimits& limits,
                                 const std::vector<std::string>& unread) {
  return SceneChecker(scene, limits, unread).run();
}

}  // namespace shearcell
