// Minimum-image geometry of the cell: periodic in x always; in y periodic (with the
// Lees-Edwards offset) or open (walls). physics.md "Contact geometry".
#pragma once

#include <cmath>

namespace shearcell {

struct CellGeometry {
  double lx = 0, ly = 0;
  bool periodic_y = true;
  double offset = 0;          ///< Lees-Edwards: x shift of the image above, in [0, lx)
  double shear_velocity = 0;  ///< gamma_dot * ly: x velocity of the image above

  /// Turns the raw separation r_i - r_j (and relative velocity v_i - v_j) into that of the
  /// nearest image of j. Springs belong to the pair, so nothing else changes with images.
  void nearest_image(double& dx, double& dy, double& dvx) const {
    if (periodic_y) {
      if (dy > 0.5 * ly) {  // j's image above i is nearer
        dy -= ly;
        dx -= offset;
        dvx -= shear_velocity;
      } else if (dy < -0.5 * ly) {
        dy += ly;
        dx += offset;
        dvx += shear_velocity;
      }
    }
    // Most pairs need no x image: skip the division. dx + 0.0 is what subtracting lx * (+-0)
    // gives, to the bit (-0 becomes +0), so both branches agree with the division's result.
    if (std::abs(dx) < 0.5 * lx)
      dx += 0.0;
    else
      dx -= lx * round_to_nearest_even(dx / lx);
  }

  /// std::nearbyint in the default rounding mode, to the bit, for |q| < 2^51, without the
  /// library call it costs where SSE4.1 is not assumed (2% of a full-model step): adding and
  /// subtracting 1.5 * 2^52 leaves q rounded to an integer, ties to even.
  static double round_to_nearest_even(double q) {
    constexpr double shift = 6755399441055744.0;  // 1.5 * 2^52
    return (q + shift) - shift;
  }
};

}  // namespace shearcell
