// What the engine hands a contact law each step, and what the law hands back.
// A contact law (STYLE.md item 1) is a struct of pure static functions on explicit value types:
//   using Params  = ...;   constant for a run (one set for particle-particle, one for walls)
//   using History = ...;   persistent per-contact state, value type, default = fresh contact
//   static ContactResult<History> evaluate(const Params&, const ContactGeometry&, const History&);
// The law never touches particles, global arrays or the contact list; the engine applies the
// returned force and torque and stores the returned history.
#pragma once
#include "dem/core/vec3.hpp"

namespace dem {

/// Geometry and kinematics of one contact, recomputed every step by the engine.
struct ContactGeometry {
  Vec3 normal;             // unit vector from the partner towards particle i
  double overlap = 0.0;    // m, effective overlap (geometric overlap minus reference gap), > 0
  Vec3 relative_velocity;  // m/s, velocity of i's contact point minus the partner's
  double radius_i = 0.0;   // m
  double radius_j = 0.0;   // m; 0 for a wall (a plane has no curvature radius to offer)
  double effective_mass = 0.0;  // kg, m_i m_j / (m_i + m_j), or m_i against a wall
  double dt = 0.0;         // s, time step (for incremental springs)
};

/// Forces on particle i (the partner gets the opposite), and the contact's new history.
template <class History>
struct ContactResult {
  double normal_force = 0.0;   // N, along ContactGeometry::normal, >= 0 (no tension)
  Vec3 tangential_force;       // N, orthogonal to the normal
  double normal_stiffness = 0.0;  // N/m, current tangent stiffness (servo gains, time step)
  History history;
};

/// The incremental tangential spring with a Coulomb slider, shared by the laws. One step:
/// s += v_t dt (v_t: tangential part of the relative velocity), s loses the component that the
/// rotation of the contact plane turned out of it, F_t = -k_s s; when |F_t| > F_max the force
/// sits on the Coulomb cone (|F_t| = F_max = mu F_n) and the spring is reset to hold exactly it.
struct ShearSpringStep {
  Vec3 force;               // N, on particle i
  Vec3 shear_displacement;  // m, new spring elongation
};

inline ShearSpringStep shear_spring_step(const ContactGeometry& g, const Vec3& shear_displacement,
                                         double stiffness, double max_force) {
  const Vec3& n = g.normal;
  const Vec3 vt = g.relative_velocity - dot(g.relative_velocity, n) * n;
  Vec3 s = shear_displacement + g.dt * vt;
  s -= dot(s, n) * n;
  Vec3 ft = -stiffness * s;
  const double ft_mag = norm(ft);
  if (ft_mag > max_force) {
    const double scale = ft_mag > 0.0 ? max_force / ft_mag : 0.0;
    ft *= scale;
    s *= scale;
  }
  return {ft, s};
}

}  // namespace dem
