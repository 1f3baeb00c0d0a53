#include "neighbor_list.h"

#include <algorithm>
#include <cmath>

#include "worker_team.h"

namespace shearcell {

void PairSprings::resize(std::size_t n) {
  xi_t.assign(n, 0.0);
  xi_r.assign(n, 0.0);
  sliding.assign(n, 0);
  rolling_sliding.assign(n, 0);
}

namespace {

int wrap_index(long c, int n) {
  long m = c % n;
  return static_cast<int>(m < 0 ? m + n : m);
}

}  // namespace

double NeighborList::crossing_share(std::size_t discs, int parts) const {
  if (first_.empty() || parts < 2) return 0;
  const auto part_of = [&](std::int32_t disc) {
    return static_cast<std::size_t>(disc) * static_cast<std::size_t>(parts) / discs;
  };
  std::size_t crossing = 0;
  for (std::size_t k = 0; k < first_.size(); ++k)
    crossing += part_of(first_[k]) != part_of(second_[k]);
  return static_cast<double>(crossing) / static_cast<double>(first_.size());
}

void NeighborList::build(const DiscState& discs, const CellGeometry& geom, double skin,
                         bool keep_springs, WorkerTeam* team) {
  skin_ = skin;
  ++builds_;
  const std::size_t n = discs.size();
  double r_max = 0, y_min = 0, y_max = 0;
  for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, discs.radius[i]);
  if (n > 0) {
    auto [lo, hi] = std::minmax_element(discs.y.begin(), discs.y.end());
    y_min = *lo;
    y_max = *hi;
  }
  const double reach = 2 * r_max + skin;
  const double height = geom.periodic_y ? geom.ly : (y_max - y_min) + 1e-9;
  const double y0 = geom.periodic_y ? 0.0 : y_min;
  const int nx = std::max(1, static_cast<int>(geom.lx / reach));
  const int ny = std::max(1, static_cast<int>(height / reach));
  const double wx = geom.lx / nx, wy = height / ny;

  auto cell_x = [&](double x) {
    return std::clamp(static_cast<int>(std::floor(x / wx)), 0, nx - 1);
  };
  auto cell_y = [&](double y) {
    return std::clamp(static_cast<int>(std::floor((y - y0) / wy)), 0, ny - 1);
  };

  // Counting sort of discs into cells.
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  cell_start_.assign(cells + 1, 0);
  std::vector<std::int32_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_y(discs.y[i]) * nx + cell_x(discs.x[i]);
    cell_of[i] = c;
    ++cell_start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  {
    std::vector<std::int32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      cell_items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] =
          static_cast<std::int32_t>(i);
  }

  // The pairs of the first discs [begin, end), in canonical order.
  auto list_range = [&](std::vector<std::int32_t>& first_out, std::vector<std::int32_t>& second_out,
                        std::vector<std::int32_t>& candidates, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      candidates.clear();
      const bool i_wall = discs.kind[i] != DiscKind::free;
      const double xi = discs.x[i], yi = discs.y[i], reach_i = discs.radius[i] + skin;
      // The candidates within reach, tested as the cells are scanned: of the twenty-odd
      // discs with a larger index in the nine cells (about five per cell at the benchmark's
      // solid fraction), 3.6 on average are kept (16384 discs, the benchmark scene).
      auto consider = [&](std::int32_t j) {
        const auto ju = static_cast<std::size_t>(j);
        if (ju <= i || (i_wall && discs.kind[ju] != DiscKind::free)) return;
        double dx = xi - discs.x[ju], dy = yi - discs.y[ju], dvx = 0;
        geom.nearest_image(dx, dy, dvx);
        const double reach_ij = reach_i + discs.radius[ju];
        if (dx * dx + dy * dy < reach_ij * reach_ij) candidates.push_back(j);
      };
      const int cx = cell_x(xi);
      const int cy = cell_y(yi);
      for (int dyc = -1; dyc <= 1; ++dyc) {
        int row = cy + dyc;
        int col_begin = cx - 1, col_count = 3;
        if (row < 0 || row >= ny) {
          if (!geom.periodic_y) continue;
          // Across the y boundary the row's images are shifted by the Lees-Edwards offset:
          // scan four columns around the shifted position.
          const double shift = (row >= ny ? -geom.offset : geom.offset) / wx;
          col_begin = static_cast<int>(std::floor(cx - 1 + shift));
          col_count = geom.offset != 0.0 ? 4 : 3;
          row = wrap_index(row, ny);
        }
        for (int k = 0; k < std::min(col_count, nx); ++k) {
          const int cell = row * nx + wrap_index(col_begin + k, nx);
          const auto c = static_cast<std::size_t>(cell);
          for (auto s = cell_start_[c]; s < cell_start_[c + 1]; ++s)
            consider(cell_items_[static_cast<std::size_t>(s)]);
        }
      }
      // A cell scanned twice (a narrow cell, the shifted rows of Lees-Edwards) lists its
      // discs twice.
      std::sort(candidates.begin(), candidates.end());
      const auto last = std::unique(candidates.begin(), candidates.end());
      for (auto it = candidates.begin(); it != last; ++it) {
        first_out.push_back(static_cast<std::int32_t>(i));
        second_out.push_back(*it);
      }
    }
  };
  std::vector<std::int32_t> new_first, new_second;
  const int threads = team ? team->size() : 1;
  if (threads == 1) {
    new_first.reserve(first_.size() + n);
    new_second.reserve(first_.size() + n);
    list_range(new_first, new_second, candidates_, 0, n);
  } else {
    // Each thread lists a slice of the first discs; the slices, joined in order, are the
    // serial list.
    parts_.resize(static_cast<std::size_t>(threads));
    team->run([&](int t) {
      Part& part = parts_[static_cast<std::size_t>(t)];
      part.first.clear();
      part.second.clear();
      const auto [begin, end] = slice(n, t, threads);
      list_range(part.first, part.second, part.candidates, begin, end);
    });
    std::size_t total = 0;
    for (const Part& part : parts_) total += part.first.size();
    new_first.reserve(total);
    new_second.reserve(total);
    for (const Part& part : parts_) {
      new_first.insert(new_first.end(), part.first.begin(), part.first.end());
      new_second.insert(new_second.end(), part.second.begin(), part.second.end());
    }
    parts_.clear();  // not held between builds: a million discs' list is 29 MB
  }

  // Carry springs over: both lists are in canonical order, so one merge pass suffices.
  PairSprings carried;
  carried.resize(new_first.size());
  if (keep_springs) {
    std::size_t old = 0;
    for (std::size_t k = 0; k < new_first.size(); ++k) {
      while (old < first_.size() && (first_[old] < new_first[k] ||
                                     (first_[old] == new_first[k] && second_[old] < new_second[k])))
        ++old;
      if (old < first_.size() && first_[old] == new_first[k] && second_[old] == new_second[k]) {
        carried.xi_t[k] = springs.xi_t[old];
        carried.xi_r[k] = springs.xi_r[old];
        carried.sliding[k] = springs.sliding[old];
        carried.rolling_sliding[k] = springs.rolling_sliding[old];
      }
    }
  }
  first_ = std::move(new_first);
  second_ = std::move(new_second);
  springs = std::move(carried);
}

bool NeighborList::stale(double max_displacement, double box_motion) const {
  return 2 * max_displacement + box_motion > skin_;
}

std::vector<ContactSpring> NeighborList::export_springs() const {
  auto at_rest = [&](std::size_t k) {
    return springs.xi_t[k] == 0 && springs.xi_r[k] == 0 && !springs.sliding[k] &&
           !springs.rolling_sliding[k];
  };
  // Sized exactly: grown by doubling, a million discs' springs held 1.5 copies at the end.
  std::size_t active = 0;
  for (std::size_t k = 0; k < first_.size(); ++k) active += !at_rest(k);
  std::vector<ContactSpring> out;
  out.reserve(active);
  for (std::size_t k = 0; k < first_.size(); ++k) {
    if (at_rest(k)) continue;
    out.push_back({first_[k], second_[k], springs.xi_t[k], springs.xi_r[k], springs.sliding[k],
                   springs.rolling_sliding[k]});
  }
  return out;
}

void NeighborList::import_springs(const std::vector<ContactSpring>& list) {
  auto pair_order = [](const ContactSpring& a, const ContactSpring& b) {
    return a.i < b.i || (a.i == b.i && a.j < b.j);
  };
  // export_springs() gives them in order: sort (a copy) only a list from elsewhere.
  std::vector<ContactSpring> sorted_copy;
  const bool in_order = std::is_sorted(list.begin(), list.end(), pair_order);
  if (!in_order) {
    sorted_copy = list;
    std::sort(sorted_copy.begin(), sorted_copy.end(), pair_order);
  }
  const std::vector<ContactSpring>& sorted = in_order ? list : sorted_copy;
  springs.resize(first_.size());
  std::size_t k = 0;
  for (const auto& s : sorted) {
    while (k < first_.size() && (first_[k] < s.i || (first_[k] == s.i && second_[k] < s.j))) ++k;
    if (k < first_.size() && first_[k] == s.i && second_[k] == s.j) {
      springs.xi_t[k] = s.xi_t;
      springs.xi_r[k] = s.xi_r;
      springs.sliding[k] = s.sliding;
      springs.rolling_sliding[k] = s.rolling_sliding;
    }
  }
}

}  // namespace shearcell
