// The contact-law interface of the engine: what it hands a law each step, and what the law hands
// back. It lives in core because the engine is written against it; every law (dem/contact/)
// includes it, core includes no law.
// A contact law is a struct of pure static functions on explicit value types:
//   using Params  = ...;   constant for a run (one set for particle-particle, one for walls)
//   using History = ...;   persistent per-contact state, value type, default = fresh contact
//   static ContactResult<History> evaluate(const Params&, const ContactGeometry&, const History&);
//   template <class P, class F> static void for_each_param(P&, F&&);    f(field) for each field
//   template <class H, class F> static void for_each_history(H&, F&&);  of Params / History, in a
//                          fixed order (the engine's checkpoint writes and reads them so)
// The law never touches particles, global arrays or the contact list; the engine applies the
// returned force and torque and stores the returned history.
#pragma once
#include "dem/core/vec3.hpp"

namespace dem {

/// Geometry and kinematics of one contact, recomputed every step by the engine.
struct ContactGeometry {
  Vec3 normal;                  // unit vector from the partner towards particle i
  double overlap = 0.0;         // m, effective overlap (geometric overlap minus reference gap), > 0
  Vec3 relative_velocity;       // m/s, velocity of i's contact point minus the partner's
  double radius_i = 0.0;        // m
  double radius_j = 0.0;        // m; 0 for a wall (a plane has no curvature radius to offer)
  double effective_mass = 0.0;  // kg, m_i m_j / (m_i + m_j), or m_i against a wall (pairs: left 0
                                //   for a law with reads_effective_mass = false, engine.hpp)
  double dt = 0.0;              // s, time step (for incremental springs)
};

/// Forces on particle i (the partner gets the opposite), and the contact's new history.
template <class History>
struct ContactResult {
  double normal_force = 0.0;      // N, along ContactGeometry::normal, >= 0 (no tension)
  Vec3 tangential_force;          // N, orthogonal to the normal
  double normal_stiffness = 0.0;  // N/m, current tangent stiffness (servo gains, time step)
  History history;
};

}  // namespace dem
