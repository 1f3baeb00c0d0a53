#include "instability.h"

#include <cmath>
#include <string>

#include "message_number.h"

namespace shearcell {

namespace {

std::string time_step_hint(double dt_over_t_c) {
  return "either the time step is too large for the stiffness (dt/t_c = " +
         message_number(dt_over_t_c) +
         "): lower integration.dt_fraction or integration.dt; or the packing is loaded beyond "
         "what contact.normal.stiffness allows (a dense constant-volume cell): stiffen the "
         "contacts, lower the solid fraction, or raise integration.max_overlap";
}

}  // namespace

Failure overlap_failure(const PassTally& tally, double max_overlap, double dt_over_t_c,
                        std::int64_t step) {
  Failure f;
  f.kind = "numerical_instability";
  f.step = step;
  f.disc = tally.worst_i;
  f.message = "overlap h/R_ij = " + message_number(tally.max_overlap_ratio) + " between discs " +
              std::to_string(tally.worst_i) + " and " + std::to_string(tally.worst_j) +
              " exceeds integration.max_overlap = " + message_number(max_overlap);
  if (tally.max_overlap_ratio >= 1)
    f.message += ": the discs are passing through each other (h >= R_ij)";
  f.hint = time_step_hint(dt_over_t_c);
  return f;
}

Failure nonfinite_failure(const World& w, double dt_over_t_c, std::int64_t step) {
  const DiscState& d = w.d;
  Failure f;
  f.kind = "numerical_instability";
  f.step = step;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!std::isfinite(d.vx[i] + d.vy[i] + d.x[i] + d.y[i])) {
      f.disc = static_cast<std::int64_t>(i);
      break;
    }
  f.message = "the state became non-finite (NaN or infinity)";
  f.hint = time_step_hint(dt_over_t_c);
  return f;
}

}  // namespace shearcell
