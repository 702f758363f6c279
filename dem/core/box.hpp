// The six rigid, axis-aligned, frictionless-or-not walls that bound a sample, and how each
// pair of opposite walls is driven: at a prescribed velocity (displacement control) or by a
// servo that drives the wall stress to a target (PFC-style gain from the summed contact
// stiffness on the wall, with a velocity limit).
// Sign convention (geomechanics): compressive stress positive; a wall moving inward has
// positive inward_velocity.
#pragma once
#include <array>

namespace dem {

enum class WallControl { velocity, stress };

/// Control of one axis (its two walls move symmetrically).
struct AxisControl {
  WallControl mode = WallControl::velocity;
  double inward_velocity = 0.0;   // m/s per wall (velocity mode), > 0 compresses
  double target_stress = 0.0;     // Pa, compressive positive (stress mode)
  double servo_relaxation = 0.5;  // alpha in (0, 1]: fraction of the stress error removed per step
  double max_velocity = 0.0;      // m/s, |wall speed| limit in stress mode (> 0)
};

/// Index of a wall: 2*axis + side, side 0 = low wall (normal +axis), 1 = high wall.
constexpr int wall_index(int axis, int side) { return 2 * axis + side; }

struct Box {
  std::array<double, 3> lo{};  // m, low wall positions
  std::array<double, 3> hi{};  // m, high wall positions
  double length(int axis) const { return hi[axis] - lo[axis]; }
  double volume() const { return length(0) * length(1) * length(2); }
  /// Area of the walls normal to `axis`, from the current positions of the other walls.
  double area(int axis) const { return length((axis + 1) % 3) * length((axis + 2) % 3); }
};

}  // namespace dem
