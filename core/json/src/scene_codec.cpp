// The scene's text form: every field name of the scene lives in this file, each block's
// reader beside its writer. The reader checks syntax and types: names (unknown fields, and
// fields a stage kind or boundary type does not take, by the core's tables), value types
// and ranges, required fields, one particle form and one unit per interval by their keys.
// The rules on values and their combinations are the core's (scene_rules.h: validate),
// which the reader calls last, so that a scene built in C++ meets the same ones.
#include "shearcell/json/scene_codec.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

#include "name_suggestion.h"
#include "object_reader.h"
#include "value_reader.h"

namespace shearcell::json {
namespace {

using nlohmann::json;

/// What the trajectory may store, by its JSON name; one row per OutputFields flag.
constexpr std::array<std::pair<std::string_view, bool OutputFields::*>, 7> kOutputFieldFlags{{
    {"position", &OutputFields::position},
    {"velocity", &OutputFields::velocity},
    {"angle", &OutputFields::angle},
    {"angular_velocity", &OutputFields::angular_velocity},
    {"force", &OutputFields::force},
    {"torque", &OutputFields::torque},
    {"contacts", &OutputFields::contacts},
}};
/// Always stored (trajectory.md), so accepted in "fields" and otherwise ignored.
constexpr std::array<std::string_view, 4> kAlwaysStoredFields{"radius", "mass", "id", "kind"};

json write_pair(const Vec2& v) {
  return json::array({v[0], v[1]});
}

// ---------------------------------------------------------------------------------------
// Reading

class SceneReader {
 public:
  explicit SceneReader(const SceneLimits& limits) : limits_(limits) {}

  ParsedScene read(const json& doc) {
    Scene scene;
    {
      ObjectReader root(doc, "", errors_);
      if (root.is_object()) read_root(root, scene);
    }
    // The core's rules, on what could be read (a field with an error of its own, or under
    // one, is a premise they skip); then the defaults the run uses.
    for (const FieldError& e : errors_) unread_.push_back(e.pointer);
    for (SceneError& e : validate(scene, limits_, unread_)) errors_.push_back(std::move(e));
    resolve_defaults(scene, limits_);
    return finish(std::move(scene));
  }

  ParsedScene malformed(std::string detail) {
    errors_.push_back({"", std::move(detail)});
    return finish(Scene{});
  }

 private:
  ParsedScene finish(Scene scene) {
    std::stable_sort(errors_.begin(), errors_.end(), [](const FieldError& a, const FieldError& b) {
      return pointer_less(a.pointer, b.pointer);
    });
    ParsedScene parsed;
    if (errors_.empty()) {
      parsed.scene = std::move(scene);
      parsed.from_job = std::move(from_job_);
    }
    parsed.errors = std::move(errors_);
    return parsed;
  }

  /// Document order: member by member, array elements by index (not as text: 10 after 9).
  static bool pointer_less(std::string_view a, std::string_view b) {
    while (!a.empty() && !b.empty()) {
      const auto next_token = [](std::string_view& p) {
        p.remove_prefix(1);  // the '/'
        const auto end = p.find('/');
        const auto token = p.substr(0, end);
        p = end == std::string_view::npos ? std::string_view{} : p.substr(end);
        return token;
      };
      const auto ta = next_token(a);
      const auto tb = next_token(b);
      if (ta == tb) continue;
      const auto numeric = [](std::string_view t) {
        return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c)) != 0;
        });
      };
      if (numeric(ta) && numeric(tb) && ta.size() != tb.size()) return ta.size() < tb.size();
      return ta < tb;
    }
    return a.empty() && !b.empty();
  }

  void error(std::string pointer, std::string detail) {
    errors_.push_back({std::move(pointer), std::move(detail)});
  }

  void read_root(ObjectReader& root, Scene& scene) {
    scene.name = root.string("name", true).value_or("");
    scene.seed = root.unsigned_integer("seed").value_or(1);

    if (const auto* particles = root.field("particles")) {
      read_particles(*particles, root.pointer("particles"), scene.particles);
    } else {
      root.require("particles",
                   "an object: generated (count, radius), listed (discs) or a "
                   "packing (from_file / from_job)");
    }
    if (const auto* contact = root.field("contact")) {
      ObjectReader r(*contact, root.pointer("contact"), errors_);
      read_contact_blocks(r, scene.contact, /*is_override=*/false);
    } else {
      root.require("contact", "an object with at least a normal law");
    }
    if (const auto* boundary = root.field("boundary")) {
      scene.boundary = read_boundary(*boundary, root.pointer("boundary"));
    } else {
      root.require("boundary", "an object with a type");
    }
    // Stage rules depend on the boundary; without one they would only repeat its absence.
    if (const auto* protocol = root.field("protocol")) {
      if (root.has("boundary")) {
        scene.protocol = read_protocol(*protocol, root.pointer("protocol"), scene);
      } else {
        unread_.push_back(root.pointer("protocol"));
      }
    } else {
      root.require("protocol", "a non-empty array of stages");
    }
    const json empty_object = json::object();
    const auto* integration = root.field("integration");
    scene.integration =
        read_integration(integration ? *integration : empty_object, root.pointer("integration"));
    if (const auto* output = root.field("output")) {
      scene.output = read_output(*output, root.pointer("output"));
    }
  }

  // --- particles -----------------------------------------------------------------------

  /// One form by its keys: the keys of two forms cannot be read as either.
  void read_particles(const json& value, const std::string& pointer, Particles& out) {
    ObjectReader r(value, pointer, errors_);
    if (!r.is_object()) return;
    const bool generated = r.has("count") || r.has("radius") || r.has("initial_solid_fraction");
    const bool listed = r.has("discs");
    const bool packing = r.has("from_file") || r.has("from_job") || r.has("frame");
    const int forms = int{generated} + int{listed} + int{packing};
    if (forms != 1) {
      std::string found;
      const auto mention = [&](bool present, const char* what) {
        if (present) found += (found.empty() ? "" : " and ") + std::string(what);
      };
      mention(generated, "generated (count, radius, initial_solid_fraction)");
      mention(listed, "listed (discs)");
      mention(packing, "packing (from_file, from_job, frame)");
      r.error_here(forms == 0 ? "needs one form: count and radius (generated discs), discs "
                                "(listed), or from_file / from_job (a packing)"
                              : "give exactly one form, found " + found);
      r.has("density");  // known in every form; checked once the form is clear
      return;
    }

    if (packing) {
      r.forbid("density", "with a packing: its discs bring their masses");
      out.from_file = r.string("from_file", false);
      // A job id is the service's to resolve: it stays beside the scene (ParsedScene).
      from_job_ = r.string("from_job", false);
      out.external_packing = r.has("from_job") && !r.has("from_file");
      out.frame = r.integer("frame", IntegerRange::at_least(0));
      if (r.has("from_file") && r.has("from_job")) {
        r.error("from_job", "give from_file or from_job, not both");
      } else if (!r.has("from_file") && !r.has("from_job")) {
        r.error_here("a packing needs from_file or from_job");
      }
      return;
    }

    out.density = r.number("density", NumberRange::positive()).value_or(1.0);
    if (listed) {
      read_discs(*r.field("discs"), r.pointer("discs"), out.discs);
      return;
    }

    const auto count = r.integer("count", IntegerRange::at_least(1), Presence::required);
    out.count = count.value_or(0);
    if (const auto* radius = r.field("radius")) {
      out.radius = read_radius(*radius, r.pointer("radius"));
    } else {
      r.require("radius", "an object {distribution, min, max}");
    }
    out.initial_solid_fraction =
        r.number("initial_solid_fraction", NumberRange::open_closed(0, 0.9)).value_or(0.3);
  }

  RadiusSpec read_radius(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    RadiusSpec spec;
    const auto distribution =
        r.choice("distribution",
                 {RadiusDistribution::uniform_mass, RadiusDistribution::uniform_radius,
                  RadiusDistribution::monodisperse},
                 Presence::required);
    const auto min = r.number("min", NumberRange::positive(), Presence::required);
    const auto max = r.number("max", NumberRange::positive());
    spec.distribution = distribution.value_or(RadiusDistribution::uniform_mass);
    spec.min = min.value_or(spec.min);
    // Monodisperse discs have one radius: max may be left out (validate: max == min).
    if (distribution != RadiusDistribution::monodisperse) r.require("max", "a number >= min");
    spec.max = max.value_or(spec.min);
    return spec;
  }

  void read_discs(const json& value, const std::string& pointer, std::vector<ListedDisc>& out) {
    if (!value.is_array()) {
      error(pointer, "expected an array of discs, got " + describe_value(value));
      return;
    }
    if (value.empty()) {
      error(pointer, "must list at least one disc");
      return;
    }
    if (static_cast<std::int64_t>(value.size()) > limits_.max_particles) {
      // Not read at all: a huge array would cost its full size before the rules reject it.
      errors_.push_back(
          {pointer, "exceeds the limit max_particles = " + std::to_string(limits_.max_particles),
           SceneErrorKind::particle_limit});
      return;
    }
    out.reserve(value.size());
    for (std::size_t i = 0; i < value.size(); ++i) {
      ObjectReader r(value[i], child_pointer(pointer, i), errors_);
      ListedDisc disc;
      disc.position = r.pair("position", NumberRange::any(), Presence::required).value_or(Vec2{});
      disc.radius = r.number("radius", NumberRange::positive(), Presence::required).value_or(0);
      disc.velocity = r.pair("velocity", NumberRange::any()).value_or(Vec2{0, 0});
      disc.angular_velocity = r.number("angular_velocity", NumberRange::any()).value_or(0);
      out.push_back(disc);
    }
  }

  // --- contact -------------------------------------------------------------------------

  /// The scene's contact and a stage's override share one list of block names; in an
  /// override a named block replaces the scene's, null removes it, an unnamed one stays.
  void read_contact_blocks(ObjectReader& r, ContactModel& model, bool is_override) {
    if (!r.is_object()) return;
    if (const auto* normal = r.field("normal")) {
      if (is_override && normal->is_null()) {
        r.error("normal", "cannot be removed: every stage needs a normal law");
      } else {
        model.normal = read_normal(*normal, r.pointer("normal"));
      }
    } else if (!is_override) {
      r.require("normal", "an object {model, stiffness, damping}");
    }
    read_optional_block(r, "tangential", model.tangential, is_override,
                        [this](const json& v, const std::string& p) { return read_spring(v, p); });
    read_optional_block(r, "rolling", model.rolling, is_override,
                        [this](const json& v, const std::string& p) { return read_spring(v, p); });
    read_optional_block(
        r, "rotation_threshold", model.rotation_threshold, is_override,
        [this](const json& v, const std::string& p) { return read_threshold(v, p); });
  }

  template <class Block, class ReadBlock>
  void read_optional_block(ObjectReader& r, std::string_view name, std::optional<Block>& block,
                           bool is_override, ReadBlock read_block) {
    const auto* value = r.field(name);
    if (value == nullptr) return;
    if (is_override && value->is_null()) {
      block.reset();
    } else {
      block = read_block(*value, r.pointer(name));
    }
  }

  NormalLaw read_normal(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    NormalLaw law;
    // The engine's law table names the models (a new law needs no edit here).
    law.model = r.choice("model", normal_models()).value_or(NormalModel::hertz);
    law.stiffness = r.number("stiffness", NumberRange::positive(), Presence::required).value_or(0);
    law.damping = r.number("damping", NumberRange::non_negative()).value_or(0);
    return law;
  }

  SpringLaw read_spring(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    SpringLaw law;
    law.stiffness = r.number("stiffness", NumberRange::positive(), Presence::required).value_or(0);
    law.damping = r.number("damping", NumberRange::non_negative()).value_or(0);
    const auto mu_static = r.number("mu_static", NumberRange::non_negative(), Presence::required);
    const auto mu_dynamic = r.number("mu_dynamic", NumberRange::non_negative());
    law.mu_static = mu_static.value_or(0);
    law.mu_dynamic = mu_dynamic;  // its default and its bound are the core's rules
    return law;
  }

  RotationThreshold read_threshold(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    RotationThreshold t;
    t.mu_c = r.number("mu_c", NumberRange::non_negative(), Presence::required).value_or(0);
    t.force_sum = r.choice("force_sum", {ThresholdForceSum::sum_of_magnitudes,
                                         ThresholdForceSum::magnitude_of_sum})
                      .value_or(t.force_sum);
    t.torque = r.choice("torque", {ThresholdTorque::total, ThresholdTorque::sliding_only})
                   .value_or(t.torque);
    t.lever = r.choice("lever", {ThresholdLever::R_i, ThresholdLever::R_ij}).value_or(t.lever);
    t.reset = r.choice("reset", {ThresholdReset::torque_and_omega, ThresholdReset::omega_only,
                                 ThresholdReset::torque_only})
                  .value_or(t.reset);
    return t;
  }

  // --- boundary ------------------------------------------------------------------------

  /// The fields a boundary type does not take are refused by name (boundary_refusal);
  /// its controls, its wall rows and its box against the discs are validate's.
  Boundary read_boundary(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    Boundary boundary;
    const auto type =
        r.choice("type", {BoundaryType::periodic, BoundaryType::lees_edwards, BoundaryType::walls},
                 Presence::required);
    boundary.type = type.value_or(BoundaryType::periodic);
    boundary.confining_pressure = r.number("confining_pressure", NumberRange::positive());
    boundary.solid_fraction = r.number("solid_fraction", NumberRange::open(0, 1));
    boundary.box = r.pair("box", NumberRange::positive());
    boundary.aspect_ratio =
        r.number("aspect_ratio", NumberRange::positive()).value_or(boundary.aspect_ratio);
    boundary.wall_disc_radius = r.number("wall_disc_radius", NumberRange::positive());
    boundary.wall_mass = r.number("wall_mass", NumberRange::positive());
    boundary.wall_discs = r.choice("wall_discs", {WallDiscs::uniform, WallDiscs::polydisperse})
                              .value_or(boundary.wall_discs);
    if (const auto* barostat = r.field("barostat")) {
      ObjectReader b(*barostat, r.pointer("barostat"), errors_);
      boundary.barostat.mass = b.number("mass", NumberRange::positive());
      boundary.barostat.damping = b.number("damping", NumberRange::non_negative());
    }
    if (!type) return boundary;
    for (const BoundaryField field : kBoundaryFields) {
      if (const auto refusal = boundary_refusal(*type, field)) r.forbid(to_string(field), *refusal);
    }
    return boundary;
  }

  // --- protocol ------------------------------------------------------------------------

  std::vector<Stage> read_protocol(const json& value, const std::string& pointer,
                                   const Scene& scene) {
    std::vector<Stage> stages;
    if (!value.is_array()) {
      error(pointer, "expected an array of stages, got " + describe_value(value));
      return stages;
    }
    if (value.empty()) {
      error(pointer, "needs at least one stage");
      return stages;
    }
    for (std::size_t i = 0; i < value.size(); ++i) {
      stages.push_back(read_stage(value[i], child_pointer(pointer, i), scene));
    }
    return stages;
  }

  /// The fields of another stage kind are refused by name (stage_takes); what a stage
  /// needs to end, and with what, is validate's.
  Stage read_stage(const json& value, const std::string& pointer, const Scene& scene) {
    ObjectReader r(value, pointer, errors_);
    Stage stage;
    if (!r.is_object()) return stage;
    const auto kind =
        r.choice("stage", {StageKind::compress, StageKind::shear, StageKind::relax, StageKind::run},
                 Presence::required);
    stage.kind = kind.value_or(StageKind::run);
    // A field of another stage kind is named as such, not as unknown.
    const auto takes = [&](StageField field) {
      const char* name = to_string(field);
      if (!kind || stage_takes(*kind, field)) return true;
      r.forbid(name, std::string("in a '") + to_string(*kind) + "' stage");
      return false;
    };
    using enum StageField;
    if (const auto* until_value = takes(until) ? r.field("until") : nullptr) {
      stage.until = read_until(*until_value, r.pointer("until"), kind);
    }
    if (takes(solid_fraction)) {
      stage.solid_fraction = r.number("solid_fraction", NumberRange::open(0, 1));
    }
    if (takes(max_steps)) stage.max_steps = r.integer("max_steps", IntegerRange::at_least(1));
    if (takes(inertial_number)) {
      stage.inertial_number = r.number("inertial_number", NumberRange::positive());
    }
    if (takes(shear_rate)) stage.shear_rate = r.number("shear_rate", NumberRange::positive());
    if (takes(strain)) stage.strain = r.number("strain", NumberRange::positive());
    if (takes(steps)) stage.steps = r.integer("steps", IntegerRange::at_least(1));
    if (takes(time)) stage.time = r.number("time", NumberRange::positive());
    if (const auto* contact = r.field("contact")) {
      ObjectReader c(*contact, r.pointer("contact"), errors_);
      if (c.is_object()) {
        stage.contact = scene.contact;
        read_contact_blocks(c, *stage.contact, /*is_override=*/true);
      }
    }
    return stage;
  }

  /// An until object names at least one criterion; which ones a stage kind may use is
  /// validate's (a shear stage ends on the critical state, the others on kinetic energy or
  /// pressure).
  StopCriteria read_until(const json& value, const std::string& pointer,
                          std::optional<StageKind> kind) {
    ObjectReader r(value, pointer, errors_);
    StopCriteria until;
    until.kinetic_energy_per_disc = r.number("kinetic_energy_per_disc", NumberRange::positive());
    until.pressure_tolerance = r.number("pressure_tolerance", NumberRange::positive());
    until.mu_star_error = r.number("mu_star_error", NumberRange::positive());
    if (const json* critical = r.field("critical_state")) {
      if (critical->is_boolean() && critical->get<bool>()) {
        until.critical_state = true;
      } else if (kind && kind != StageKind::shear) {
        r.error("critical_state",
                "not allowed outside a shear stage (a compress or relax stage ends on "
                "kinetic_energy_per_disc or pressure_tolerance)");
      } else {
        r.error("critical_state",
                "must be true (end the stage at the critical state, strain is the cap), got " +
                    describe_value(*critical) + "; leave until out to shear the whole strain");
      }
    }
    if (r.is_object() && !r.has("kinetic_energy_per_disc") && !r.has("pressure_tolerance") &&
        !r.has("critical_state")) {
      r.error_here(kind == StageKind::shear
                       ? "a shear stage's until needs critical_state: true (or leave until out)"
                       : "needs at least one criterion: kinetic_energy_per_disc, "
                         "pressure_tolerance");
    }
    return until;
  }

  // --- integration ---------------------------------------------------------------------

  Integration read_integration(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    Integration integration;
    integration.dt = r.number("dt", NumberRange::positive());
    integration.dt_fraction = r.number("dt_fraction", NumberRange::open_closed(0, 0.5));
    integration.preset = r.choice("preset", {Preset::fast, Preset::balanced, Preset::accurate})
                             .value_or(Preset::none);
    integration.characteristic_overlap =
        r.number("characteristic_overlap", NumberRange::positive());
    integration.max_overlap = r.number("max_overlap", NumberRange::open_closed(0, 1)).value_or(1.0);
    integration.skin = r.number("skin", NumberRange::non_negative()).value_or(0.0);
    return integration;
  }

  // --- output --------------------------------------------------------------------------

  Output read_output(const json& value, const std::string& pointer) {
    ObjectReader r(value, pointer, errors_);
    Output output;
    const auto interval = [&](OutputInterval which) {
      const auto* field = r.field(to_string(which));
      if (field == nullptr) return std::optional<Interval>{};
      return read_interval(*field, r.pointer(to_string(which)), interval_units(which));
    };
    output.observables_every = interval(OutputInterval::observables_every);
    output.frames_every = interval(OutputInterval::frames_every);
    output.checkpoint_every = interval(OutputInterval::checkpoint_every);
    if (const auto* fields = r.field("fields")) {
      output.fields = read_output_fields(*fields, r.pointer("fields"));
    }
    return output;
  }

  /// One of the units the interval takes, by its key.
  std::optional<Interval> read_interval(const json& value, const std::string& pointer,
                                        const std::vector<IntervalUnit>& units) {
    ObjectReader r(value, pointer, errors_);
    std::optional<Interval> interval;
    std::string listing;
    int given = 0;
    for (const IntervalUnit unit : units) {
      const char* name = to_string(unit);
      listing += (listing.empty() ? "" : ", ") + std::string(name);
      if (!r.has(name)) continue;
      ++given;
      std::optional<double> amount;
      if (unit == IntervalUnit::steps) {
        if (const auto steps = r.integer(name, IntegerRange::at_least(1))) {
          amount = static_cast<double>(*steps);
        }
      } else {
        amount = r.number(name, NumberRange::positive());
      }
      if (amount) interval = Interval{unit, *amount};
    }
    if (r.is_object() && given != 1) {
      r.error_here(std::string(given == 0 ? "needs" : "give exactly") + " one of " + listing);
    }
    return interval;
  }

  OutputFields read_output_fields(const json& value, const std::string& pointer) {
    OutputFields fields;
    if (!value.is_array()) {
      error(pointer, "expected an array of field names, got " + describe_value(value));
      return fields;
    }
    for (const auto& [name, flag] : kOutputFieldFlags) fields.*flag = false;
    std::vector<std::string> known;
    known.reserve(kOutputFieldFlags.size() + kAlwaysStoredFields.size());
    for (const auto& row : kOutputFieldFlags) known.emplace_back(row.first);
    for (const auto name : kAlwaysStoredFields) known.emplace_back(name);
    for (std::size_t i = 0; i < value.size(); ++i) {
      const auto text = read_string(value[i], child_pointer(pointer, i), true, errors_);
      if (!text) continue;
      const auto row = std::find_if(kOutputFieldFlags.begin(), kOutputFieldFlags.end(),
                                    [&](const auto& r) { return r.first == *text; });
      if (row != kOutputFieldFlags.end()) {
        fields.*(row->second) = true;
      } else if (std::find(kAlwaysStoredFields.begin(), kAlwaysStoredFields.end(), *text) ==
                 kAlwaysStoredFields.end()) {
        std::string listing;
        for (const auto& name : known) listing += (listing.empty() ? "" : ", ") + name;
        error(child_pointer(pointer, i), "unknown output field '" + *text + "' (one of " + listing +
                                             ")" + did_you_mean(*text, known));
      }
    }
    return fields;
  }

  const SceneLimits& limits_;
  std::vector<FieldError> errors_;
  /// Fields with an error of their own (or not read): the core's rules that start from
  /// them are skipped.
  std::vector<std::string> unread_;
  std::optional<std::string> from_job_;
};

// ---------------------------------------------------------------------------------------
// Writing: the same names, every default explicit.

json write_normal(const NormalLaw& law) {
  return {{"model", to_string(law.model)}, {"stiffness", law.stiffness}, {"damping", law.damping}};
}

json write_spring(const SpringLaw& law) {
  return {{"stiffness", law.stiffness},
          {"damping", law.damping},
          {"mu_static", law.mu_static},
          {"mu_dynamic", dynamic_friction(law)}};
}

json write_threshold(const RotationThreshold& threshold) {
  return {{"mu_c", threshold.mu_c},
          {"force_sum", to_string(threshold.force_sum)},
          {"torque", to_string(threshold.torque)},
          {"lever", to_string(threshold.lever)},
          {"reset", to_string(threshold.reset)}};
}

/// An override names every block, so the stage's model is explicit: absent blocks are null.
json write_contact(const ContactModel& model, bool as_override) {
  json out{{"normal", write_normal(model.normal)}};
  const auto block = [&](const char* name, const auto& value, auto write) {
    if (value) {
      out[name] = write(*value);
    } else if (as_override) {
      out[name] = nullptr;
    }
  };
  block("tangential", model.tangential, write_spring);
  block("rolling", model.rolling, write_spring);
  block("rotation_threshold", model.rotation_threshold, write_threshold);
  return out;
}

json write_particles(const Particles& particles, const std::optional<std::string>& from_job) {
  if (particles.from_packing()) {
    if (!particles.from_file && !from_job) {
      // Written without its source the document would not parse back.
      throw std::invalid_argument(
          "to_json: the scene's packing comes from a job; pass its from_job");
    }
    json out = json::object();
    if (particles.from_file) out["from_file"] = *particles.from_file;
    if (from_job) out["from_job"] = *from_job;
    if (particles.frame) out["frame"] = *particles.frame;
    return out;
  }
  if (particles.listed()) {
    json discs = json::array();
    for (const ListedDisc& disc : particles.discs) {
      discs.push_back({{"position", write_pair(disc.position)},
                       {"radius", disc.radius},
                       {"velocity", write_pair(disc.velocity)},
                       {"angular_velocity", disc.angular_velocity}});
    }
    return {{"density", particles.density}, {"discs", std::move(discs)}};
  }
  return {{"count", particles.count},
          {"radius",
           {{"distribution", to_string(particles.radius.distribution)},
            {"min", particles.radius.min},
            {"max", particles.radius.max}}},
          {"density", particles.density},
          {"initial_solid_fraction", particles.initial_solid_fraction}};
}

json write_boundary(const Boundary& boundary) {
  json out{{"type", to_string(boundary.type)}};
  if (boundary.confining_pressure) out["confining_pressure"] = *boundary.confining_pressure;
  if (boundary.type == BoundaryType::walls) {
    out["aspect_ratio"] = boundary.aspect_ratio;
    if (boundary.wall_disc_radius) out["wall_disc_radius"] = *boundary.wall_disc_radius;
    if (boundary.wall_mass) out["wall_mass"] = *boundary.wall_mass;
    out["wall_discs"] = to_string(boundary.wall_discs);
    return out;
  }
  if (boundary.solid_fraction) out["solid_fraction"] = *boundary.solid_fraction;
  if (boundary.box) out["box"] = write_pair(*boundary.box);
  // The barostat's defaults belong to the engine, so only what the scene set is written.
  json barostat = json::object();
  if (boundary.barostat.mass) barostat["mass"] = *boundary.barostat.mass;
  if (boundary.barostat.damping) barostat["damping"] = *boundary.barostat.damping;
  if (!barostat.empty()) out["barostat"] = std::move(barostat);
  return out;
}

json write_stage(const Stage& stage) {
  json out{{"stage", to_string(stage.kind)}};
  json until = json::object();
  if (stage.until.kinetic_energy_per_disc) {
    until["kinetic_energy_per_disc"] = *stage.until.kinetic_energy_per_disc;
  }
  if (stage.until.pressure_tolerance) until["pressure_tolerance"] = *stage.until.pressure_tolerance;
  if (stage.until.critical_state) until["critical_state"] = true;
  if (stage.until.mu_star_error) until["mu_star_error"] = *stage.until.mu_star_error;
  if (!until.empty()) out["until"] = std::move(until);
  const auto optional = [&](const char* name, const auto& value) {
    if (value) out[name] = *value;
  };
  optional("solid_fraction", stage.solid_fraction);
  optional("max_steps", stage.max_steps);
  optional("inertial_number", stage.inertial_number);
  optional("shear_rate", stage.shear_rate);
  optional("strain", stage.strain);
  optional("steps", stage.steps);
  optional("time", stage.time);
  if (stage.contact) out["contact"] = write_contact(*stage.contact, /*as_override=*/true);
  return out;
}

json write_integration(const Integration& integration) {
  json out = json::object();
  if (integration.dt) out["dt"] = *integration.dt;
  if (integration.dt_fraction) out["dt_fraction"] = *integration.dt_fraction;
  if (integration.preset != Preset::none) out["preset"] = to_string(integration.preset);
  if (integration.characteristic_overlap) {
    out["characteristic_overlap"] = *integration.characteristic_overlap;
  }
  out["max_overlap"] = integration.max_overlap;
  out["skin"] = integration.skin;
  return out;
}

json write_interval(const Interval& interval) {
  const char* unit = to_string(interval.unit);
  if (interval.unit == IntervalUnit::steps) {
    return {{unit, static_cast<std::int64_t>(interval.value)}};
  }
  return {{unit, interval.value}};
}

json write_output(const Output& output) {
  json out = json::object();
  if (output.observables_every)
    out["observables_every"] = write_interval(*output.observables_every);
  if (output.frames_every) out["frames_every"] = write_interval(*output.frames_every);
  if (output.checkpoint_every) out["checkpoint_every"] = write_interval(*output.checkpoint_every);
  json fields = json::array();
  for (const auto& [name, flag] : kOutputFieldFlags) {
    if (output.fields.*flag) fields.push_back(name);
  }
  out["fields"] = std::move(fields);
  return out;
}

}  // namespace

ParsedScene parse_scene(const nlohmann::json& doc, const SceneLimits& limits) {
  return SceneReader(limits).read(doc);
}

ParsedScene parse_scene(const std::string& text, const SceneLimits& limits) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() already says "parse error at line L, column C: ..."; keep that part.
    std::string message = e.what();
    if (const auto at = message.find("parse error"); at != std::string::npos) {
      message = message.substr(at);
    }
    return SceneReader(limits).malformed("malformed JSON at byte " + std::to_string(e.byte) + ": " +
                                         message);
  } catch (const nlohmann::json::exception& e) {
    // Number overflow (1e400) is reported as out_of_range, without a position.
    std::string message = e.what();
    if (const auto end = message.find("] "); end != std::string::npos) {
      message = message.substr(end + 2);
    }
    return SceneReader(limits).malformed("malformed JSON: " + message);
  }
  return parse_scene(doc, limits);
}

nlohmann::json to_json(const Scene& scene, const std::optional<std::string>& from_job) {
  json protocol = json::array();
  for (const Stage& stage : scene.protocol) protocol.push_back(write_stage(stage));
  return {{"name", scene.name},
          {"seed", scene.seed},
          {"particles", write_particles(scene.particles, from_job)},
          {"contact", write_contact(scene.contact, /*as_override=*/false)},
          {"boundary", write_boundary(scene.boundary)},
          {"protocol", std::move(protocol)},
          {"integration", write_integration(scene.integration)},
          {"output", write_output(scene.output)}};
}

}  // namespace shearcell::json
