// The laws of one stage, read from its contact block: the normal law's block (the pass
// builds the law from it), the springs, and the rotation threshold's policy.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "laws/normal_laws.h"
#include "laws/rolling_spring.h"
#include "laws/rotation_threshold.h"
#include "laws/tangential_spring.h"
#include "shearcell/scene.h"

namespace shearcell {

struct LawParameters {
  NormalLaw normal;  ///< model, k_n, gamma_n: NormalLaws builds the law from it
  laws::Tangential tangential;
  laws::Rolling rolling;
  bool has_tangential = false, has_rolling = false;
  laws::ThresholdPolicy threshold;

  static LawParameters from(const ContactModel& model) {
    LawParameters p;
    p.normal = model.normal;
    p.has_tangential = model.tangential.has_value();
    if (model.tangential) p.tangential = laws::Tangential::from(*model.tangential);
    p.has_rolling = model.rolling.has_value();
    if (model.rolling) p.rolling = laws::Rolling::from(*model.rolling);
    p.threshold = laws::ThresholdPolicy::from(model.rotation_threshold, p.has_rolling);
    return p;
  }

  bool makes_torque() const { return has_tangential || has_rolling; }

  /// "hertz+tangential+rolling+threshold": the names of the laws, as RunInfo reports them.
  std::string describe() const {
    std::string text = to_string(normal.model);
    if (has_tangential) text += std::string("+") + laws::Tangential::name;
    if (has_rolling) text += std::string("+") + laws::Rolling::name;
    if (threshold.enabled) text += "+" + threshold.describe();
    return text;
  }
};

/// The contact models the run uses, stage by stage (the scene's where a stage has none).
inline std::vector<const ContactModel*> stage_contact_models(const Scene& scene) {
  std::vector<const ContactModel*> models;
  for (const auto& st : scene.protocol)
    models.push_back(st.contact ? &*st.contact : &scene.contact);
  return models;
}

/// "hertz+tangential" for one law set; "compress: hertz; shear: hertz+tangential" when
/// the stages differ.
inline std::string describe_laws(const Scene& scene) {
  std::vector<std::string> per_stage;
  for (const ContactModel* m : stage_contact_models(scene))
    per_stage.push_back(LawParameters::from(*m).describe());
  if (per_stage.empty()) return LawParameters::from(scene.contact).describe();
  const bool uniform = std::all_of(per_stage.begin(), per_stage.end(),
                                   [&](const std::string& x) { return x == per_stage[0]; });
  if (uniform) return per_stage[0];
  std::string text;
  for (std::size_t k = 0; k < per_stage.size(); ++k)
    text += (k ? "; " : "") + std::string(to_string(scene.protocol[k].kind)) + ": " + per_stage[k];
  return text;
}

/// What the laws of a scene warn about before it runs.
inline std::vector<std::string> law_warnings(const Scene& scene) {
  bool omega_only = laws::ThresholdPolicy::keeps_torque(scene.contact.rotation_threshold);
  for (const auto& st : scene.protocol)
    omega_only =
        omega_only ||
        (st.contact && laws::ThresholdPolicy::keeps_torque(st.contact->rotation_threshold));
  if (!omega_only) return {};
  return {
      "contact.rotation_threshold.reset = omega_only keeps the torque of a blocked disc, so "
      "it spins up by about T dt / J each step: the threshold acts as a rotational viscosity "
      "that changes with dt; check the result at a smaller integration.dt_fraction"};
}

}  // namespace shearcell
