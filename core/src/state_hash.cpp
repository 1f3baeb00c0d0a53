#include "state_hash.h"

#include <cstddef>

namespace shearcell {

std::uint64_t state_hash(const World& w, const RunCursor& cursor) {
  const DiscState& d = w.d;
  const CellState& cell = w.cell;
  std::uint64_t h = 1469598103934665603ull;
  auto bytes = [&](const void* p, std::size_t len) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < len; ++k) {
      h ^= c[k];
      h *= 1099511628211ull;
    }
  };
  for (const auto* v : {&d.x, &d.y, &d.vx, &d.vy, &d.angle, &d.omega, &d.fx, &d.fy, &d.torque})
    bytes(v->data(), v->size() * sizeof(double));
  bytes(d.blocked.data(), d.blocked.size());
  for (const auto& s : w.list.export_springs()) {
    bytes(&s.i, sizeof s.i);
    bytes(&s.j, sizeof s.j);
    bytes(&s.xi_t, sizeof s.xi_t);
    bytes(&s.xi_r, sizeof s.xi_r);
    bytes(&s.sliding, 1);
    bytes(&s.rolling_sliding, 1);
  }
  const double cell_values[] = {cell.lx,        cell.ly,    cell.ly_velocity, cell.lx_velocity,
                                cell.le_offset, cell.top_y, cell.top_vy,      cell.top_x};
  bytes(cell_values, sizeof cell_values);
  bytes(&cursor.step, sizeof cursor.step);
  return h;
}

}  // namespace shearcell
