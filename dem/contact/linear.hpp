// Linear spring-dashpot contact with an incremental tangential spring and a Coulomb slider.
//   F_n = k_n * overlap - gamma_n * v_n      (v_n = relative normal velocity, > 0 separating),
//         clipped at 0: the total normal force is never attractive;
//   shear displacement s += v_t dt, kept in the tangent plane; F_t = -k_t s;
//   |F_t| <= mu F_n, the spring being reset to the slider's force when it slips.
// This is the "hooke/stiffness, tangential history, absolute damping, limitForce" model of
// LIGGGHTS 3.8 (and LAMMPS gran/hooke/history with an absolute damping coefficient); the B1
// benchmark (cases/bench/b1/README.md) compares the two implementations on one packing.
#pragma once
#include <cmath>

#include "dem/contact/shear_spring.hpp"

namespace dem {

struct LinearParams {
  double normal_stiffness = 0.0;      // k_n, N/m, > 0
  double tangential_stiffness = 0.0;  // k_t, N/m, >= 0
  double normal_damping = 0.0;        // gamma_n, N s/m (absolute), >= 0
  double friction = 0.0;              // mu, >= 0 (0: frictionless, no tangential force)
};

struct TangentialHistory {
  Vec3 shear_displacement;  // m, accumulated tangential spring elongation
};

struct LinearSpringDashpot {
  using Params = LinearParams;
  using History = TangentialHistory;
  static constexpr const char* name = "linear";

  /// The parameters' and the history's fields one by one, in a fixed order: f(field) for each
  /// (the engine's checkpoint writes and reads them so, and compares parameters with them).
  template <class P, class F>
  static void for_each_param(P& p, F&& f) {
    f(p.normal_stiffness);
    f(p.tangential_stiffness);
    f(p.normal_damping);
    f(p.friction);
  }
  template <class H, class F>
  static void for_each_history(H& h, F&& f) {
    f(h.shear_displacement);
  }

  static ContactResult<History> evaluate(const Params& p, const ContactGeometry& g, const History& h) {
    ContactResult<History> out;
    const Vec3& n = g.normal;
    const double vn = dot(g.relative_velocity, n);
    double fn = p.normal_stiffness * g.overlap - p.normal_damping * vn;
    if (fn < 0.0) fn = 0.0;
    out.normal_force = fn;
    out.normal_stiffness = p.normal_stiffness;
    if (p.friction <= 0.0 || p.tangential_stiffness <= 0.0) return out;  // no shear spring

    shear_spring_step_into(g, h.shear_displacement, p.tangential_stiffness, p.friction * fn,
                           out.tangential_force, out.history.shear_displacement);
    return out;
  }
};
}  // namespace dem
