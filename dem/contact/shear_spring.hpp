// The tangential spring with a Coulomb slider that the contact laws share: the total form and
// the incremental forms, on the interface types of dem/core/contact_law.hpp.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dem/core/contact_law.hpp"
#include "dem/core/double2.hpp"
#include "dem/core/vec3.hpp"

namespace dem {

/// The incremental tangential spring with a Coulomb slider, shared by the laws. One step:
/// s += v_t dt (v_t: tangential part of the relative velocity), s loses the component that the
/// rotation of the contact plane turned out of it, F_t = -k_s s; when |F_t| > F_max the force
/// sits on the Coulomb cone (|F_t| = F_max = mu F_n) and the spring is reset to hold exactly it.
struct ShearSpringStep {
  Vec3 force;               // N, on particle i
  Vec3 shear_displacement;  // m, new spring elongation
};

/// The factor that puts a spring force of squared magnitude ft_sq (N^2) on the Coulomb cone of
/// radius max_force (N): max_force / |F_t| (0 for a zero force). Written once for double and for
/// the two lanes of a Double2 (double2.hpp), so that incremental_shear_spring_pair takes the
/// scalar operations.
template <class Real>
[[gnu::always_inline]] inline Real coulomb_scale(Real ft_sq, Real max_force) {
  const Real ft_mag = sqrt2(ft_sq);
  return ft_mag > 0.0 ? max_force / ft_mag : Real{};
}

/// F_t = -k_s s, put on the Coulomb cone when |F_t| > max_force, with the elongation scaled to
/// hold exactly the capped force (both spring forms end a step this way), written into `force`
/// and `elongation` one component at a time. Both vectors are scaled on both paths, by 1 exactly
/// when the spring sticks: a struct returned after the cap's branch and copied into a contact
/// result makes GCC 12 join the two paths' vectors through the stack, and the 16-byte reload of
/// two 8-byte stores stalls on store forwarding (a sixth of B1's pair loop;
/// cases/bench/b1/README.md).
[[gnu::always_inline]] inline void coulomb_capped_into(const Vec3& s, double stiffness, double max_force,
                                                       Vec3& force, Vec3& elongation) {
  const Vec3 ft = -stiffness * s;
  // The magnitude's square against the cap's first: a sticking contact (most of them in a
  // quasi-static run) needs no square root. The same decision as norm(ft) > max_force except
  // within a rounding of the tie, where the cap's scale is 1 to an ulp either way.
  const double ft_sq = dot(ft, ft);
  double scale = 1.0;
  if (ft_sq > max_force * max_force) scale = coulomb_scale(ft_sq, max_force);
  force.x = ft.x * scale;
  force.y = ft.y * scale;
  force.z = ft.z * scale;
  elongation.x = s.x * scale;
  elongation.y = s.y * scale;
  elongation.z = s.z * scale;
}
inline ShearSpringStep coulomb_capped(const Vec3& s, double stiffness, double max_force) {
  ShearSpringStep out;
  coulomb_capped_into(s, stiffness, max_force, out.force, out.shear_displacement);
  return out;
}

/// The total-form spring step (ShearSpringStep above): s += v_t dt projected into the contact
/// plane, then the Coulomb cap, into `force` and `elongation` (coulomb_capped_into).
[[gnu::always_inline]] inline void shear_spring_step_into(const ContactGeometry& g,
                                                          const Vec3& shear_displacement, double stiffness,
                                                          double max_force, Vec3& force, Vec3& elongation) {
  const Vec3& n = g.normal;
  const Vec3 vt = g.relative_velocity - dot(g.relative_velocity, n) * n;
  Vec3 s = shear_displacement + g.dt * vt;
  s -= dot(s, n) * n;
  coulomb_capped_into(s, stiffness, max_force, force, elongation);
}

inline ShearSpringStep shear_spring_step(const ContactGeometry& g, const Vec3& shear_displacement,
                                         double stiffness, double max_force) {
  ShearSpringStep out;
  shear_spring_step_into(g, shear_displacement, stiffness, max_force, out.force, out.shear_displacement);
  return out;
}

/// How the shear spring carries its force from step to step (the case key [material] shear; the
/// choice of default: dem/contact/README.md, "Choices the paper leaves open").
///   total:       F_t = -k_s(now) s, s the tangential elongation accumulated since the contact
///                formed (shear_spring_step); a change of k_s changes F_t at once, with no slip.
///   incremental: PFC's form. The stored force is rotated into the new contact plane (its
///                magnitude kept), F_t += -k_s(now) v_t dt, then the Coulomb cap. A change of
///                k_s alone leaves F_t as it is. When k_s falls at fixed F_t the spring's energy
///                F_t^2 / (2 k_s) rises with no work done: a closed loop (shear out under a high
///                normal force, back under a low one) hands out (k_hi - k_lo) a^2 / 2 per cycle
///                (tests/dem/contact/test_sscm.cpp, SscmShear.*).
///   incremental_scaled: the incremental form, but when k_s falls the stored force falls with it,
///                F_t *= k_new / k_old (the unloading rule Thornton and co-workers use for
///                Hertz-Mindlin contacts), so that the spring's energy never rises without work: no loop
///                creates energy.
/// 8 bytes wide: the RVE compares parameter sets bytewise (no padding in SscmParams).
enum class ShearForm : std::int64_t { total = 0, incremental = 1, incremental_scaled = 2 };

/// The case-file keyword of a shear form ([material] shear).
inline const char* to_string(ShearForm form) {
  switch (form) {
    case ShearForm::total:
      return "total";
    case ShearForm::incremental:
      return "incremental";
    case ShearForm::incremental_scaled:
      return "incremental_scaled";
  }
  return "?";
}

/// The tangential part of g's relative velocity, m/s.
[[gnu::always_inline]] inline Vec3 tangential_velocity(const ContactGeometry& g) {
  return g.relative_velocity - dot(g.relative_velocity, g.normal) * g.normal;
}

/// The first part of incremental_shear_spring_step: the stored elongation projected into the
/// new contact plane, P(s_old) (m), with the squared forces whose ratio restores its length,
/// |kept s_old|^2 and |k_new P(s_old)|^2 (N^2).
struct ShearRotation {
  Vec3 elongation;           // m, P(s_old)
  double in_plane_force_sq;  // N^2, |k_new P(s_old)|^2
  double kept_force_sq;      // N^2, |kept s_old|^2
};
[[gnu::always_inline]] inline ShearRotation shear_rotation(const ContactGeometry& g,
                                                           const Vec3& shear_displacement,
                                                           double old_stiffness, double stiffness,
                                                           ShearForm form) {
  const Vec3& n = g.normal;
  // The stiffness that carries the stored force over, k_old (k_new for a fresh spring, whose
  // elongation is 0; at most k_new for incremental_scaled): s_old is scaled by kept / k_new.
  double kept_stiffness = old_stiffness > 0.0 ? old_stiffness : stiffness;
  if (form == ShearForm::incremental_scaled) kept_stiffness = std::min(kept_stiffness, stiffness);
  // Rotate the stored elongation with the contact plane: project it and restore its length, so
  // s = P(s_old) (|s_old| / |P(s_old)|) (kept / k_new). The two ratios are taken as one: the square
  // root of |kept s_old|^2 / |k_new P(s_old)|^2, squared forces (N^2, no overflow), which costs one
  // square root and one division instead of two roots and two divisions.
  const Vec3 s = shear_displacement - dot(shear_displacement, n) * n;
  return {s, stiffness * stiffness * norm2(s), kept_stiffness * kept_stiffness * norm2(shear_displacement)};
}

/// One step of the incremental shear spring (ShearForm::incremental or incremental_scaled).
/// The state is kept as the elastic elongation s = -F_t / k_s of the last step (m), so the three
/// forms share one history field: with s_old, k_old (N/m; 0 for a fresh spring) from the last
/// step and k_new from this one, the stored force F_old = -k_old s_old is rotated into the plane
/// normal to g.normal (magnitude kept), then F = F_old - k_new v_t dt, i.e.
///   s = R(s_old) (k_old / k_new) + v_t dt,
/// with the factor k_old / k_new capped at 1 for incremental_scaled (F_old scaled by k_new/k_old
/// when the spring softens). Then |k_new s| <= max_force (the Coulomb cap).
[[gnu::always_inline]] inline ShearSpringStep incremental_shear_spring_step(
    const ContactGeometry& g, const Vec3& shear_displacement, double old_stiffness, double stiffness,
    double max_force, ShearForm form) {
  ShearRotation r = shear_rotation(g, shear_displacement, old_stiffness, stiffness, form);
  if (r.in_plane_force_sq > 0.0) r.elongation *= std::sqrt(r.kept_force_sq / r.in_plane_force_sq);
  return coulomb_capped(r.elongation + g.dt * tangential_velocity(g), stiffness, max_force);
}

/// incremental_shear_spring_step for two contacts a and b at once, bitwise lane by lane: the
/// vector arithmetic is the scalar code's, the divisions and square roots of the rotation and of
/// the Coulomb cap go two at a time in the lanes of a Double2, and both branches are taken as
/// selects (a lane scaled by 1 is unchanged, exactly). Without branches, a contact that starts or
/// stops sliding (a quarter of them in B1-SSCM, in no pattern a predictor can learn) costs no
/// misprediction at the end of its chain of divisions, which would discard the work begun on the
/// next contacts.
[[gnu::always_inline]] inline void incremental_shear_spring_pair(
    const ContactGeometry& ga, const ContactGeometry& gb, const Vec3& shear_displacement_a,
    const Vec3& shear_displacement_b, Double2 old_stiffness, Double2 stiffness, Double2 max_force,
    ShearForm form, ShearSpringStep& out_a, ShearSpringStep& out_b) {
  const ShearRotation ra = shear_rotation(ga, shear_displacement_a, old_stiffness[0], stiffness[0], form);
  const ShearRotation rb = shear_rotation(gb, shear_displacement_b, old_stiffness[1], stiffness[1], form);
  const Double2 in_plane_force_sq{ra.in_plane_force_sq, rb.in_plane_force_sq};
  const Double2 ratio = sqrt2(Double2{ra.kept_force_sq, rb.kept_force_sq} / in_plane_force_sq);
  const Double2 rotation_scale =
      in_plane_force_sq > 0.0 ? ratio : Double2{1.0, 1.0};  // a zero lane: 0 / 0, unused
  Vec3 sa = ra.elongation * rotation_scale[0] + ga.dt * tangential_velocity(ga);
  Vec3 sb = rb.elongation * rotation_scale[1] + gb.dt * tangential_velocity(gb);
  // coulomb_capped, lane by lane.
  Vec3 fa = -stiffness[0] * sa, fb = -stiffness[1] * sb;
  const Double2 ft_sq{dot(fa, fa), dot(fb, fb)};
  const Double2 cap_scale =
      ft_sq > max_force * max_force ? coulomb_scale(ft_sq, max_force) : Double2{1.0, 1.0};
  fa *= cap_scale[0];
  sa *= cap_scale[0];
  fb *= cap_scale[1];
  sb *= cap_scale[1];
  out_a = {fa, sa};
  out_b = {fb, sb};
}

}  // namespace dem
