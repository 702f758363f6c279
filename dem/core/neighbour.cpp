#include "dem/core/neighbour.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dem {
namespace {

struct Grid {
  std::array<double, 3> origin{};
  std::array<int, 3> n{};
  double inv_cell = 0.0;

  Grid(const std::vector<Vec3>& position, const Box& box, double cell) { init(position, box, cell); }

  void init(const std::vector<Vec3>& position, const Box& box, double cell) {
    // Cover the spheres' centres only: every pair lies inside their bounding box, so the grid
    // never grows with an empty region of a large box (spheres outside walls are covered too).
    (void)box;
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3& x : position)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], x[k]);
        hi[k] = std::max(hi[k], x[k]);
      }
    // Keep the grid bounded even for absurd inputs (a sphere flung far away): at most
    // ~8 cells per sphere; larger cells stay correct (clamping), just slower.
    const double max_cells = 8.0 * static_cast<double>(position.size()) + 64.0;
    for (int pass = 0; pass < 64; ++pass) {
      double cells = 1.0;
      for (int k = 0; k < 3; ++k) cells *= std::floor(std::min((hi[k] - lo[k]) / cell, 1e6)) + 1.0;
      if (cells <= max_cells) break;
      cell *= 2.0;
    }
    inv_cell = 1.0 / cell;
    for (int k = 0; k < 3; ++k) {
      origin[k] = lo[k];
      n[k] = std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) * inv_cell)) + 1);
    }
  }
  int coord(double x, int k) const {
    int c = static_cast<int>(std::floor((x - origin[k]) * inv_cell));
    return std::clamp(c, 0, n[k] - 1);
  }
  std::size_t index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * n[1] + cy) * n[0] + cx;
  }
  std::size_t cells() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
};

}  // namespace

std::vector<PairIndex> build_pair_list(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                       const Box& box, double skin, int threads) {
  const std::size_t np = position.size();
  if (np < 2) return {};
  const double r_max = *std::max_element(radius.begin(), radius.end());
  // A cell edge of 2 r_max + skin guarantees every candidate lies in the 27 surrounding cells;
  // with clamping, a cell that is larger (capped grid) is still correct, just slower.
  Grid grid(position, box, 2.0 * r_max + skin);
  // Particles sorted by cell (counting sort): cell_start[c] .. cell_start[c+1].
  std::vector<std::size_t> cell_of(np);
  std::vector<std::int32_t> cell_start(grid.cells() + 1, 0);
  std::vector<std::int32_t> sorted(np);
  for (std::size_t a = 0; a < np; ++a) {
    const Vec3& x = position[a];
    cell_of[a] = grid.index(grid.coord(x.x, 0), grid.coord(x.y, 1), grid.coord(x.z, 2));
    ++cell_start[cell_of[a] + 1];
  }
  std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
  {
    std::vector<std::int32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t a = 0; a < np; ++a) sorted[fill[cell_of[a]]++] = static_cast<std::int32_t>(a);
  }

  const int nt = std::max(1, threads);
  std::vector<std::vector<PairIndex>> parts(nt);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
  for (int t = 0; t < nt; ++t) {
    const std::size_t a0 = np * t / nt, a1 = np * (t + 1) / nt;
    std::vector<PairIndex>& out = parts[t];
    out.reserve((a1 - a0) * 16);
    std::vector<std::int32_t> found;
    for (std::size_t a = a0; a < a1; ++a) {
      const Vec3 xa = position[a];
      const double ra = radius[a];
      const int cx = grid.coord(xa.x, 0), cy = grid.coord(xa.y, 1), cz = grid.coord(xa.z, 2);
      found.clear();
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= grid.n[2]) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= grid.n[1]) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = cx + dx;
            if (x < 0 || x >= grid.n[0]) continue;
            const std::size_t c = grid.index(x, y, z);
            for (std::int32_t s = cell_start[c]; s < cell_start[c + 1]; ++s) {
              const std::int32_t b = sorted[s];
              if (static_cast<std::size_t>(b) <= a) continue;
              const double reach = ra + radius[b] + skin;
              if (norm2(position[b] - xa) < reach * reach) found.push_back(b);
            }
          }
        }
      }
      std::sort(found.begin(), found.end());
      for (std::int32_t b : found) out.push_back({static_cast<std::int32_t>(a), b});
    }
  }
  std::vector<PairIndex> pairs;
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  pairs.reserve(total);
  for (const auto& p : parts) pairs.insert(pairs.end(), p.begin(), p.end());
  return pairs;
}

std::vector<PairIndex> brute_force_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                         double skin) {
  std::vector<PairIndex> pairs;
  for (std::size_t a = 0; a < position.size(); ++a)
    for (std::size_t b = a + 1; b < position.size(); ++b) {
      const double reach = radius[a] + radius[b] + skin;
      if (norm2(position[b] - position[a]) < reach * reach)
        pairs.push_back({static_cast<std::int32_t>(a), static_cast<std::int32_t>(b)});
    }
  return pairs;
}

std::vector<std::int32_t> wall_candidates(const std::vector<Vec3>& position,
                                          const std::vector<double>& radius, const Box& box, int axis,
                                          int side, double skin) {
  std::vector<std::int32_t> out;
  for (std::size_t a = 0; a < position.size(); ++a) {
    const double gap = side == 0 ? position[a][axis] - box.lo[axis] : box.hi[axis] - position[a][axis];
    if (gap < radius[a] + skin) out.push_back(static_cast<std::int32_t>(a));
  }
  return out;
}

std::vector<std::size_t> spatial_order(const std::vector<Vec3>& position, const Box& box, double cell) {
  Grid grid(position, box, cell);
  std::vector<std::size_t> key(position.size()), order(position.size());
  for (std::size_t a = 0; a < position.size(); ++a) {
    const Vec3& x = position[a];
    key[a] = grid.index(grid.coord(x.x, 0), grid.coord(x.y, 1), grid.coord(x.z, 2));
  }
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace dem
