// The laws of one stage, read from its contact block: the normal law's block (the pass
// builds the law from it), the springs, and the rotation threshold's policy.
#pragma once

#include <string>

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

}  // namespace shearcell
