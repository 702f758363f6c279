// Neighbour search: a linked-cell grid gives, for each sphere, the spheres whose surfaces are
// closer than `skin`; those pairs form the Verlet list that the force loop walks until some
// sphere has moved more than half the skin since the build (see Engine::update_neighbours).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/core/box.hpp"
#include "dem/core/vec3.hpp"

namespace dem {

struct PairIndex {
  std::int32_t i, j;  // i < j
  friend bool operator<(const PairIndex& a, const PairIndex& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; }
  friend bool operator==(const PairIndex& a, const PairIndex& b) { return a.i == b.i && a.j == b.j; }
};

/// All pairs (i < j) with |x_i - x_j| < r_i + r_j + skin, sorted by (i, j).
/// Linked cells of edge >= 2 r_max + skin over the box enlarged by r_max + skin; spheres outside
/// it are clamped into the border cells, so the result is exact for any positions.
/// Deterministic; `threads` > 1 splits the work by particle ranges and concatenates in order.
std::vector<PairIndex> build_pair_list(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                       const Box& box, double skin, int threads);

/// Reference: O(N^2) search with the same criterion (tests only).
std::vector<PairIndex> brute_force_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                         double skin);

/// Particles closer than `skin` to wall (axis, side): distance to the plane < r + skin.
std::vector<std::int32_t> wall_candidates(const std::vector<Vec3>& position,
                                          const std::vector<double>& radius, const Box& box, int axis,
                                          int side, double skin);

/// Order that sorts particles by linked cell (z, then y, then x): neighbours end up close in
/// memory, which keeps the force loop's cache misses flat as samples grow.
std::vector<std::size_t> spatial_order(const std::vector<Vec3>& position, const Box& box, double cell);

}  // namespace dem
