#include "shearcell/scene.h"

#include "shearcell/simulation.h"

#include "laws/normal_laws.h"

namespace shearcell {

const char* to_string(NormalModel m) {
  const char* name = laws::NormalLaws::visit(m, [](auto law) { return decltype(law)::name; });
  return name ? name : "unregistered";
}

const std::vector<NormalModel>& normal_models() {
  static const std::vector<NormalModel> models = laws::NormalLaws::models();
  return models;
}

const char* to_string(RadiusDistribution d) {
  switch (d) {
    case RadiusDistribution::uniform_mass:
      return "uniform_mass";
    case RadiusDistribution::uniform_radius:
      return "uniform_radius";
    case RadiusDistribution::monodisperse:
      return "monodisperse";
  }
  return "?";
}

const char* to_string(BoundaryType t) {
  switch (t) {
    case BoundaryType::periodic:
      return "periodic";
    case BoundaryType::lees_edwards:
      return "lees_edwards";
    case BoundaryType::walls:
      return "walls";
  }
  return "?";
}

const char* to_string(StageKind k) {
  switch (k) {
    case StageKind::compress:
      return "compress";
    case StageKind::shear:
      return "shear";
    case StageKind::relax:
      return "relax";
    case StageKind::run:
      return "run";
  }
  return "?";
}

const char* to_string(IntervalUnit u) {
  switch (u) {
    case IntervalUnit::steps:
      return "steps";
    case IntervalUnit::strain:
      return "strain";
    case IntervalUnit::time:
      return "time";
    case IntervalUnit::seconds:
      return "seconds";
  }
  return "?";
}

const char* to_string(Preset p) {
  switch (p) {
    case Preset::none:
      return "none";
    case Preset::fast:
      return "fast";
    case Preset::balanced:
      return "balanced";
    case Preset::accurate:
      return "accurate";
  }
  return "?";
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::succeeded:
      return "succeeded";
    case RunStatus::failed:
      return "failed";
    case RunStatus::cancelled:
      return "cancelled";
  }
  return "?";
}

const char* to_string(ThresholdForceSum v) {
  return v == ThresholdForceSum::sum_of_magnitudes ? "sum_of_magnitudes" : "magnitude_of_sum";
}

const char* to_string(ThresholdTorque v) {
  return v == ThresholdTorque::total ? "total" : "sliding_only";
}

const char* to_string(ThresholdLever v) {
  return v == ThresholdLever::R_i ? "R_i" : "R_ij";
}

const char* to_string(ThresholdReset v) {
  switch (v) {
    case ThresholdReset::torque_and_omega:
      return "torque_and_omega";
    case ThresholdReset::omega_only:
      return "omega_only";
    case ThresholdReset::torque_only:
      return "torque_only";
  }
  return "?";
}

const char* to_string(WallDiscs w) {
  return w == WallDiscs::uniform ? "uniform" : "polydisperse";
}

}  // namespace shearcell
