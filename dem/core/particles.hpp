// Spheres as structure-of-arrays: one array per field, indexed by particle. Translational and
// rotational degrees of freedom; mass and moment of inertia (solid sphere, I = 2/5 m r^2) are
// derived from radius and density when particles are added. SI units throughout.
#pragma once
#include <cstdint>
#include <vector>

#include "dem/core/vec3.hpp"

namespace dem {

struct Particles {
  std::vector<Vec3> position;          // m
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<Vec3> force;             // N, accumulated each step
  std::vector<Vec3> torque;            // N m, accumulated each step
  std::vector<double> radius;          // m
  std::vector<double> mass;            // kg (includes any density scaling)
  std::vector<double> inv_mass;        // 1/kg, of the moving sphere (mass * mass_scale)
  std::vector<double> inv_inertia;     // 1/(kg m^2), of the moving sphere (times mass_scale)
  std::vector<double> mass_scale;      // >= 1: the sphere moves with mass * mass_scale and
                                       // moment of inertia times the same (per-sphere mass
                                       // scaling); 1 unscaled. inv_mass and inv_inertia include it.
  std::vector<std::int64_t> id;        // stable identifier (input order), survives sorting

  std::size_t size() const { return radius.size(); }

  /// 1 / I of a solid sphere of mass m (kg) and radius r (m): I = 2/5 m r^2.
  static double inverse_inertia(double m, double r) { return 1.0 / (0.4 * m * r * r); }

  /// Appends a sphere at rest. radius > 0 m, density > 0 kg/m^3.
  void add(const Vec3& x, double r, double density) {
    constexpr double pi = 3.14159265358979323846;
    const double m = density * 4.0 / 3.0 * pi * r * r * r;
    position.push_back(x);
    velocity.push_back({});
    angular_velocity.push_back({});
    force.push_back({});
    torque.push_back({});
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(inverse_inertia(m, r));
    mass_scale.push_back(1.0);
    id.push_back(static_cast<std::int64_t>(id.size()));
  }

  /// Reorders every field by `order` (new index k takes old index order[k]).
  void permute(const std::vector<std::size_t>& order);

  /// Removes the particles whose flag is true, keeping the order of the rest.
  /// Returns the map old index -> new index (-1 for removed).
  std::vector<std::int64_t> remove_if(const std::vector<char>& removed);

  double total_volume() const;
};

}  // namespace dem
