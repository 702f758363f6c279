// Slochteren Sandstone Contact Model (SSCM), eqs. 1-6 of Mehranpour et al. (2021), JGR Solid Earth,
// in SI units (the reading dem/contact/README.md sets out).
//   eq. 1   elastic grain contact: k_el = A_ini E_g / L for d_el <= delta_c,
//           (C_el (d_el - delta_c) + A_ini) E_g / L beyond, A_ini = pi (R_r min(R1, R2))^2, L = R1 + R2;
//           force = its exact integral F_el(d_el) = E_g/L (A_ini d_el + C_el/2 max(0, d_el - delta_c)^2).
//   eqs 2-4 clay film: stress exp(dT/(gamma T_c)) - 1 in units of a reference stress (1 MPa in the
//           paper), F_clay(dT) = A_ini sigma_ref (exp(dT/(gamma T_c)) - 1), k_inel = dF_clay/d(dT).
//   eq. 5   the film and the grain are springs in series, overall overlap delta = d_el + dT; the film
//           compacts only on the virgin curve (compressing beyond the largest force carried); it is
//           solved exactly there (see evaluate), so results do not depend on the time step.
//   eq. 6   crack length in the indented grain C = (kappa F_n^2 / K_IC^2)^(1/3), never shrinking: it
//           is eq. 6 at the largest force carried, which the history keeps (no crack state of its own).
// Cost: a quasi-static step puts nearly every contact on the virgin curve, so the film solve is the
// hot path. It carries (dT, F_clay(dT)) from step to step and takes the increment from there, which
// needs no exp, log or cbrt in the common case. E_g / L is taken once per contact (SscmLaw::ElasticColumn)
// and eq. 1 is products with it, so a solve that stops after one Newton step (linear branch) costs five
// divisions in the normal law: E_g / L, 1 / k_0, the film's 1 / (A_ini sigma_ref + F_lo), the Newton step and
// the series stiffness (B1-SSCM, cases/bench/b1/README.md). The incremental shear spring adds two
// (k_el / k_r, and the rotation with the stiffness ratio) and one square root. Nearly every solve
// takes a second Newton step, which adds two divisions and a log1p series (seven divisions in the
// normal law): at least 88 % of B1-SSCM's virgin-curve solves, and nearly all in the depletion
// stages of the 21.5 % lab case, whose force increments per time step (2e-5 to 2e-4 of F) leave the
// first step 1e-10 to 1e-8 of F short of the 1e-15 tolerance (cases/bench/b1/README.md, "Where the
// time goes"; Halley's method, which would stop after one step in only 5 % of the solves, is in its
// table of alternatives). The engine's pair loop calls evaluate_block, which solves the films of two
// contacts at once in the lanes of a 2-wide vector (solve_clay_pair), bitwise as evaluate does, and
// takes the first stage and the incremental shear springs two at a time too (same README, "How the
// SSCM step is made cheap").
//   Shear:  spring k_s = k_el(d_el) / k_r with a Coulomb slider |F_t| <= mu F_n, in the form the
//           parameters choose (shear_spring.hpp, ShearForm): the total elongation (F_t = -k_s s) or
//           PFC's incremental force (F_t += -k_s v_t dt, the default), optionally scaled down when
//           k_s falls so that no loop creates energy.
// Opening: while the grains are apart but within the engine's retention distance, the contact keeps
// the film (dT, F_clay(dT)), F_max (so the crack) and the indented grain, and loses only its shear
// spring (SscmLaw::opened); beyond it the engine starts afresh.
// No tension: once d_el <= 0 the contact carries no force, normal or shear. There is no dashpot;
// energy is dissipated by the clay film, friction and whatever damping the engine applies.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>

#include "dem/contact/shear_spring.hpp"
#include "dem/contact/sscm_parameters.hpp"  // SscmParams: Table 1 and SI forms, ranges, validation
#include "dem/core/double2.hpp"

namespace dem {

/// Per-contact SSCM state. Default-constructed = a fresh contact (no clay compaction, no crack).
struct SscmHistory {
  Vec3 shear_displacement;             // m, tangential spring elongation, F_t = -k_s s (for the
                                       //   incremental forms the elastic one, -F_t / k_s)
  double shear_stiffness = 0.0;        // N/m, k_s of the last step (0: a fresh spring)
  double clay_thickness_change = 0.0;  // m, compaction dT of the clay film, >= 0, never decreases
  double max_normal_force = 0.0;       // N, largest normal force carried (= F_clay(dT) when clay on)
  // The crack in the indented grain is not stored: eq. 6 is increasing in F_n and the crack never
  // shrinks, so its length is always eq. 6 at max_normal_force (SscmLaw::crack_length).
  /// Which grain the crack grows in: true = particle i, false = the partner. Chosen by the engine
  /// when the contact forms (the law only carries it). The default suits walls: a wall never cracks.
  bool i_is_indented = true;
};

struct SscmLaw {
  using Params = SscmParams;
  using History = SscmHistory;
  static constexpr const char* name = "sscm";

  /// The parameters' and the history's fields one by one, in a fixed order: f(field) for each
  /// (the engine's checkpoint writes and reads them so, and compares parameters with them).
  template <class P, class F>
  static void for_each_param(P& p, F&& f) {
    f(p.E_g);
    f(p.R_r);
    f(p.C_el);
    f(p.delta_c);
    f(p.k_r);
    f(p.gamma);
    f(p.T_c);
    f(p.K_IC);
    f(p.kappa);
    f(p.mu);
    f(p.clay_reference_stress);
    f(p.shear_form);
  }
  template <class H, class F>
  static void for_each_history(H& h, F&& f) {
    f(h.shear_displacement);
    f(h.shear_stiffness);
    f(h.clay_thickness_change);
    f(h.max_normal_force);
    f(h.i_is_indented);
  }
  /// ContactGeometry::effective_mass is not read (no dashpot): the engine need not compute it.
  static constexpr bool reads_effective_mass = false;

  /// Initial contact area A_ini = pi (R_r min(R1, R2))^2, m^2. Radii in m; radius_j = 0 is a wall,
  /// for which the particle's own radius is used: A_ini = pi (R_r R1)^2.
  /// Written once for double and for the two lanes of a Double2 (evaluate_block).
  template <class Real>
  static Real contact_area(const Params& p, Real radius_i, Real radius_j) {
    const Real smaller = radius_j < radius_i ? radius_j : radius_i;  // std::min(radius_i, radius_j)
    const Real r = radius_j > 0.0 ? smaller : radius_i;
    const Real a = p.R_r * r;
    return std::numbers::pi * a * a;
  }

  /// Length L of the elastic column, m: R1 + R2 for a pair. A wall (radius_j = 0) acts as the
  /// mirror plane of a grain of the same size, so its contact is half of that mirrored pair:
  /// L = R1. On the linear branch this is exact (the mirrored pair sees twice the wall overlap over
  /// twice the length); beyond delta_c and in the clay film the wall applies the pair law per unit
  /// of wall overlap, a convention rather than an identity.
  template <class Real>  // double, or Double2 as contact_area
  static Real contact_length(Real radius_i, Real radius_j) {
    return radius_j > 0.0 ? radius_i + radius_j : radius_i;
  }

  /// The two constants of eq. 1 for one contact: A_ini (m^2) and E_g / L (Pa/m). evaluate computes
  /// them once, so that every k_el and F_el it takes is a product, with no division by L.
  struct ElasticColumn {
    double area;                 // m^2, A_ini
    double modulus_over_length;  // Pa/m, E_g / L
  };
  static ElasticColumn elastic_column(const Params& p, double radius_i, double radius_j) {
    return {contact_area(p, radius_i, radius_j), p.E_g / contact_length(radius_i, radius_j)};
  }

  /// Eq. 1 stiffness k_el(d_el), N/m; elastic_overlap m.
  static double elastic_stiffness(const Params& p, const ElasticColumn& c, double elastic_overlap) {
    const double beyond = std::max(0.0, elastic_overlap - p.delta_c);
    return (p.C_el * beyond + c.area) * c.modulus_over_length;
  }
  /// The same with A_ini (m^2) and L (m) given.
  static double elastic_stiffness(const Params& p, double area, double length, double elastic_overlap) {
    return elastic_stiffness(p, ElasticColumn{area, p.E_g / length}, elastic_overlap);
  }

  /// Exact integral of eq. 1 from 0 to d_el, N; 0 for d_el <= 0 (no tension).
  static double elastic_force(const Params& p, const ElasticColumn& c, double elastic_overlap) {
    if (!(elastic_overlap > 0.0)) return 0.0;
    return compressed_elastic_force(p, c.area, c.modulus_over_length, elastic_overlap);
  }
  /// Its value for d_el > 0 (m), from A_ini (m^2) and E_g / L (Pa/m), written once for double and
  /// for the two lanes of a Double2 (evaluate_block).
  template <class Real>
  [[gnu::always_inline]] static Real compressed_elastic_force(const Params& p, Real area,
                                                              Real modulus_over_length,
                                                              Real elastic_overlap) {
    const Real excess = elastic_overlap - p.delta_c;
    const Real beyond = excess > 0.0 ? excess : Real{};  // std::max(0.0, excess)
    return modulus_over_length * (area * elastic_overlap + 0.5 * p.C_el * beyond * beyond);
  }
  /// The same with A_ini (m^2) and L (m) given.
  static double elastic_force(const Params& p, double area, double length, double elastic_overlap) {
    return elastic_force(p, ElasticColumn{area, p.E_g / length}, elastic_overlap);
  }

  /// Clay film force at compaction dT (m), N: A_ini sigma_ref (exp(dT/(gamma T_c)) - 1), eq. 3
  /// times the area. Precondition: T_c > 0. Only gamma T_c enters (the invariance the tests check).
  static double clay_force(const Params& p, double area, double thickness_change) {
    return area * p.clay_reference_stress * std::expm1(thickness_change / (p.gamma * p.T_c));
  }

  /// Eq. 4, N/m: k_inel = sigma_ref A_ini / (gamma T_c) exp(dT/(gamma T_c)) (sigma_ref = 1e6 Pa in
  /// the paper), the derivative of clay_force. Precondition: T_c > 0.
  static double clay_stiffness(const Params& p, double area, double thickness_change) {
    const double compaction_scale = p.gamma * p.T_c;
    return p.clay_reference_stress * area / compaction_scale * std::exp(thickness_change / compaction_scale);
  }

  /// Eq. 6: crack length (m) in the indented grain under normal force F_n (N); 0 when K_IC = +inf.
  static double crack_length_at_force(const Params& p, double normal_force) {
    const double x = normal_force / p.K_IC;
    return std::cbrt(p.kappa * x * x);
  }

  /// The crack length (m) in the contact's indented grain: eq. 6 at the largest force carried.
  static double crack_length(const Params& p, const History& h) {
    return crack_length_at_force(p, h.max_normal_force);
  }

  /// Whether the contact's crack is at least as long as the indented grain's radius (m), i.e.
  /// crack_length(p, h) >= radius, written as kappa F_max^2 >= K_IC^2 r^3 (no root; false when
  /// K_IC = +inf or kappa = 0).
  static bool crack_is_critical(const Params& p, const History& h, double radius) {
    const double f = h.max_normal_force;
    return p.kappa * f * f >= p.K_IC * p.K_IC * (radius * radius * radius);
  }

  /// Normal force (N) at which eq. 6 gives a crack as long as the grain radius (m):
  /// F_c = K_IC sqrt(r^3 / kappa); +inf when kappa = 0 or K_IC = +inf.
  static double failure_force(const Params& p, double radius) {
    return p.K_IC * std::sqrt(radius * radius * radius / p.kappa);
  }

  /// A contact that forms: the indented grain drawn at random (one bit of a seeded draw).
  static History fresh_history(std::uint64_t draw) {
    History h;
    h.i_is_indented = (draw >> 63) != 0;
    return h;
  }

  /// The history of a contact whose grains have just moved apart (effective overlap <= 0) but
  /// stay within the engine's retention distance: the film, F_max and the indented grain are
  /// kept (a compacted film does not un-compact because its grains parted by a micron); the
  /// shear spring, which has nothing left to hold on to, restarts.
  static History opened(const History& h) {
    History kept = h;
    kept.shear_displacement = Vec3{};
    kept.shear_stiffness = 0.0;
    return kept;
  }

  /// Whether resetting this history erases a compacted clay film (the engine counts those).
  static bool carries_film(const History& h) { return h.clay_thickness_change > 0.0; }

  /// One contact evaluation (precondition: p validated, g.overlap > 0). Pure: returns the force on
  /// particle i and the new history; crack_is_critical(p, result.history, r) tells the engine whether
  /// the crack in the indented grain (history.i_is_indented) has reached that grain's radius r.
  ///
  /// The clay film is solved exactly, not incrementally, so the result depends only on the overlap
  /// and the history, never on the step size. With the clay locked at dT the trial force is
  /// F_el(delta - dT). If it exceeds F_n_max, the contact is on the virgin curve: the film compacts
  /// to the dT' >= dT at which the series springs carry the same force, F_el(delta - dT') =
  /// F_clay(dT'), and F_n_max becomes that force. Otherwise the film stays locked and the contact
  /// unloads or reloads elastically. Since F_n_max = F_clay(dT) on the virgin curve, "trial force
  /// > F_n_max" is exactly the paper's "compressing further and F_n >= F_n_max" rule of eq. 5 (the
  /// paper's sign words for loading are inconsistent; this is the physical reading).
  ///
  /// Always inlined, with the clay solve and the shear spring: the engine calls it once per contact
  /// per step, and as calls the geometry and the result went through memory and the unused
  /// g.effective_mass took a division; inlined, the compiler keeps them in registers and drops
  /// what the law does not read (cases/bench/b1/README.md, B1-SSCM).
  [[gnu::always_inline]] static ContactResult<History> evaluate(const Params& p, const ContactGeometry& g,
                                                                const History& h) {
    ContactResult<History> out;
    ElasticColumn column;
    double trial_force;
    switch (begin_evaluation(p, g, h, out, column, trial_force)) {
      case Stage::done:
        return out;
      case Stage::elastic:
        finish_elastic(p, g, h, column, trial_force, out);
        break;
      case Stage::virgin:
        finish_virgin(p, g, h, column,
                      solve_clay_thickness_change(p, column, g.overlap, h.clay_thickness_change,
                                                  h.max_normal_force, trial_force),
                      out);
        break;
    }
    return out;
  }

  /// evaluate for a block of at most block_size contacts: out[k] = evaluate(p, g[k], *h[k]),
  /// bitwise (the engine's pair loop calls it). The film solves, the long dependent chain of
  /// divisions and log1p series in a contact's evaluation, run after the first stage of the whole
  /// block, two at a time (solve_clay_pair), so that the chains of two contacts go in step and
  /// those of the next pairs overlap them in the processor. The first stage's elastic columns and trial
  /// forces (E_g / L) and the shear springs of the incremental forms (finish_shear_pair: k_el / k_r, the
  /// rotation's root and the Coulomb cap) go two at a time as well, the springs last, after every normal
  /// force is known. In the two lanes the cap is a select, not a branch: 23 % of B1-SSCM's springs slide, in
  /// no pattern a predictor learns, and a mispredicted cap at the end of a contact's chain of divisions
  /// throws away the work begun on the next ones. Measured on B1-SSCM against the one-contact loop
  /// (cases/bench/b1/README.md, "How the SSCM step is made cheap"): the block path 1.21x, the two-lane
  /// springs and first stage a further 1.05-1.07x.
  static constexpr std::size_t block_size = 64;
  static void evaluate_block(const Params& p, std::span<const ContactGeometry> g,
                             std::span<const History* const> h, std::span<ContactResult<History>> out) {
    std::array<ElasticColumn, block_size> column;
    std::array<double, block_size> trial_force;
    std::array<std::uint8_t, block_size> virgin;       // indices of the contacts on the virgin curve
    std::array<std::uint8_t, block_size> touching;     // indices of the contacts that carry a force
    std::array<double, block_size> elastic_stiffness;  // N/m, k_el of those (for the shear springs)
    std::size_t n_virgin = 0, n_touching = 0;
    // The elastic columns and trial forces two at a time (an odd last contact fills both lanes).
    // Contacts that turn out not to touch discard theirs.
    for (std::size_t k = 0; k < g.size(); k += 2) {
      const std::size_t b = std::min(k + 1, g.size() - 1);
      const Double2 radius_i{g[k].radius_i, g[b].radius_i}, radius_j{g[k].radius_j, g[b].radius_j};
      const Double2 area = contact_area(p, radius_i, radius_j);
      const Double2 modulus_over_length = p.E_g / contact_length(radius_i, radius_j);
      const Double2 elastic_overlap = Double2{g[k].overlap, g[b].overlap} -
                                      Double2{h[k]->clay_thickness_change, h[b]->clay_thickness_change};
      const Double2 trial = compressed_elastic_force(p, area, modulus_over_length, elastic_overlap);
      // k + 1 < block_size even when b = k: an odd count is below block_size (even).
      column[k] = {area[0], modulus_over_length[0]};
      column[k + 1] = {area[1], modulus_over_length[1]};
      trial_force[k] = trial[0];
      trial_force[k + 1] = trial[1];
    }
    for (std::size_t k = 0; k < g.size(); ++k) {
      switch (classify(p, g[k], *h[k], trial_force[k], out[k])) {
        case Stage::done:
          continue;
        case Stage::elastic:
          elastic_stiffness[k] = finish_elastic_normal(p, g[k], *h[k], column[k], trial_force[k], out[k]);
          break;
        case Stage::virgin:
          virgin[n_virgin++] = static_cast<std::uint8_t>(k);
          break;
      }
      touching[n_touching++] = static_cast<std::uint8_t>(k);
    }
    std::array<ClaySolution, block_size> clay;
    const auto solve_one = [&](std::size_t v) {
      const std::size_t k = virgin[v];
      clay[v] = solve_clay_thickness_change(p, column[k], g[k].overlap, h[k]->clay_thickness_change,
                                            h[k]->max_normal_force, trial_force[k]);
    };
    std::size_t pair_start = 0;
    for (; pair_start + 1 < n_virgin; pair_start += 2) {
      const std::size_t v = pair_start, a = virgin[v], b = virgin[v + 1];
      const ClayPairSolution pair = solve_clay_pair(
          p, Double2{column[a].area, column[b].area},
          Double2{column[a].modulus_over_length, column[b].modulus_over_length},
          Double2{g[a].overlap, g[b].overlap},
          Double2{h[a]->clay_thickness_change, h[b]->clay_thickness_change},
          Double2{h[a]->max_normal_force, h[b]->max_normal_force}, Double2{trial_force[a], trial_force[b]});
      for (int lane = 0; lane < 2; ++lane) {
        if (pair.solved[lane])
          clay[v + lane] = {pair.thickness_change[lane], pair.force[lane]};
        else
          solve_one(v + lane);
      }
    }
    if (pair_start < n_virgin) solve_one(pair_start);  // an odd one out
    for (std::size_t v = 0; v < n_virgin; ++v) {
      const std::size_t k = virgin[v];
      elastic_stiffness[k] = finish_virgin_normal(p, g[k], column[k], clay[v], out[k]);
    }
    // The shear springs last, those of the incremental forms two at a time (finish_shear_pair).
    std::size_t shear_start = 0;
    if (p.mu > 0.0 && p.shear_form != ShearForm::total) {
      for (; shear_start + 1 < n_touching; shear_start += 2) {
        const std::size_t a = touching[shear_start], b = touching[shear_start + 1];
        finish_shear_pair(p, g[a], g[b], *h[a], *h[b], Double2{elastic_stiffness[a], elastic_stiffness[b]},
                          Double2{out[a].normal_force, out[b].normal_force}, out[a], out[b]);
      }
    }
    for (; shear_start < n_touching; ++shear_start) {
      const std::size_t k = touching[shear_start];
      finish_shear(p, g[k], *h[k], elastic_stiffness[k], out[k].normal_force, out[k]);
    }
  }

 private:
  // evaluate in stages, so that evaluate_block can run the film solves and the shear springs of
  // many contacts side by side: begin_result and classify (stage_at), then finish_elastic_normal,
  // or the film solve and finish_virgin_normal, then finish_shear (finish_shear_pair, two
  // contacts at once). evaluate and evaluate_block run the same operations in the same order, so
  // a contact's result does not depend on which one took it.
  enum class Stage { done, elastic, virgin };
  /// The film solve's result (solve_clay_thickness_change).
  struct ClaySolution {
    double thickness_change;  // m, dT'
    double force;             // N, F_clay(dT') to the solve tolerance
  };

  /// The result's history and, when the grains touch the film, the elastic column and the trial
  /// force F_el(delta - dT) (N). done: out is the whole result (the grains have backed off).
  [[gnu::always_inline]] static Stage begin_evaluation(const Params& p, const ContactGeometry& g,
                                                       const History& h, ContactResult<History>& out,
                                                       ElasticColumn& column, double& trial_force) {
    if (!begin_result(g, h, out)) return Stage::done;
    column = elastic_column(p, g.radius_i, g.radius_j);
    trial_force = elastic_force(p, column, g.overlap - h.clay_thickness_change);
    return stage_at(p, h, trial_force);
  }
  /// begin_evaluation with the trial force (N) taken beforehand, as compressed_elastic_force of the
  /// elastic overlap: not read when the grains have backed off (done).
  [[gnu::always_inline]] static Stage classify(const Params& p, const ContactGeometry& g, const History& h,
                                               double trial_force, ContactResult<History>& out) {
    if (!begin_result(g, h, out)) return Stage::done;
    return stage_at(p, h, trial_force);
  }
  /// On the virgin curve when the film is on and the trial force exceeds the largest carried.
  [[gnu::always_inline]] static Stage stage_at(const Params& p, const History& h, double trial_force) {
    return p.T_c > 0.0 && trial_force > h.max_normal_force ? Stage::virgin : Stage::elastic;
  }
  /// The result's history; whether the grains touch the film (elastic overlap > 0). When they do
  /// not, out is the whole result.
  [[gnu::always_inline]] static bool begin_result(const ContactGeometry& g, const History& h,
                                                  ContactResult<History>& out) {
    out.history = h;
    // Every field of the result written as a scalar, the carried-over flag too: GCC 12 then keeps
    // the whole result in registers. With one byte only block-copied it keeps the result in memory,
    // and the engine's copy into the contact reads it back in 16-byte loads that straddle the 8-byte
    // stores just made, a store-forwarding stall per contact (cases/bench/b1/README.md, B1-SSCM).
    out.history.i_is_indented = h.i_is_indented;
    const double elastic_overlap = g.overlap - h.clay_thickness_change;
    if (!(elastic_overlap > 0.0)) {
      // The grains have backed off the compacted film: no force at all. The film stays compacted
      // (history kept), the shear spring has nothing to hold on to and restarts. (The forces are
      // written too: evaluate_block reuses its results.)
      out.normal_force = 0.0;
      out.normal_stiffness = 0.0;
      out.tangential_force = Vec3{};
      out.history.shear_displacement = Vec3{};
      out.history.shear_stiffness = 0.0;
      return false;
    }
    return true;
  }

  /// The film stays locked: the contact unloads or reloads elastically at the trial force.
  [[gnu::always_inline]] static void finish_elastic(const Params& p, const ContactGeometry& g,
                                                    const History& h, const ElasticColumn& column,
                                                    double normal_force, ContactResult<History>& out) {
    const double k_el = finish_elastic_normal(p, g, h, column, normal_force, out);
    finish_shear(p, g, h, k_el, normal_force, out);
  }
  /// Its normal part; returns k_el (N/m) for the shear spring.
  [[gnu::always_inline]] static double finish_elastic_normal(const Params& p, const ContactGeometry& g,
                                                             const History& h, const ElasticColumn& column,
                                                             double normal_force,
                                                             ContactResult<History>& out) {
    const double elastic_overlap = g.overlap - h.clay_thickness_change;
    const double k_el = elastic_stiffness(p, column, elastic_overlap);
    out.history.max_normal_force = std::max(h.max_normal_force, normal_force);  // and so the crack
    out.normal_force = normal_force;
    out.normal_stiffness = k_el;
    return k_el;
  }

  /// The virgin curve with the film solved: the force, the series stiffness and the new film.
  [[gnu::always_inline]] static void finish_virgin(const Params& p, const ContactGeometry& g,
                                                   const History& h, const ElasticColumn& column,
                                                   const ClaySolution& clay, ContactResult<History>& out) {
    const double k_el = finish_virgin_normal(p, g, column, clay, out);  // before out.normal_force is read
    finish_shear(p, g, h, k_el, out.normal_force, out);
  }
  /// Its normal part; returns k_el (N/m) for the shear spring.
  [[gnu::always_inline]] static double finish_virgin_normal(const Params& p, const ContactGeometry& g,
                                                            const ElasticColumn& column,
                                                            const ClaySolution& clay,
                                                            ContactResult<History>& out) {
    const double elastic_overlap = g.overlap - clay.thickness_change;
    const double normal_force = elastic_force(p, column, elastic_overlap);
    const double k_el = elastic_stiffness(p, column, elastic_overlap);
    // Eq. 4 at dT': k_inel = sigma_ref A_ini / (gamma T_c) exp(dT'/(gamma T_c)), which is
    // (A_ini sigma_ref + F_clay(dT')) / (gamma T_c): no exponential needed. In series with k_el:
    // k_el k_inel / (k_el + k_inel) = k_el S / (S + k_el gamma T_c), S = A_ini sigma_ref +
    // F_clay(dT') (N), with one division.
    const double film_force_scale = column.area * p.clay_reference_stress + clay.force;  // N
    out.history.clay_thickness_change = clay.thickness_change;
    // The film's force, not F_el(delta - dT') (they agree to the solve tolerance): the pair
    // (dT', F_clay(dT')) anchors the next solve without an exponential.
    out.history.max_normal_force = clay.force;
    out.normal_force = normal_force;
    out.normal_stiffness = k_el * film_force_scale / (film_force_scale + k_el * (p.gamma * p.T_c));
    return k_el;
  }

  /// The shear spring with the Coulomb cap (shear_spring.hpp), stiffness k_el / k_r (N/m).
  [[gnu::always_inline]] static void finish_shear(const Params& p, const ContactGeometry& g, const History& h,
                                                  double k_el, double normal_force,
                                                  ContactResult<History>& out) {
    if (!(p.mu > 0.0)) {
      out.tangential_force = Vec3{};
      out.history.shear_displacement = Vec3{};
      out.history.shear_stiffness = 0.0;
      return;
    }
    const double shear_stiffness = k_el / p.k_r;
    const ShearSpringStep shear =
        p.shear_form == ShearForm::total
            ? shear_spring_step(g, h.shear_displacement, shear_stiffness, p.mu * normal_force)
            : incremental_shear_spring_step(g, h.shear_displacement, h.shear_stiffness, shear_stiffness,
                                            p.mu * normal_force, p.shear_form);
    out.tangential_force = shear.force;
    out.history.shear_displacement = shear.shear_displacement;
    out.history.shear_stiffness = shear_stiffness;
  }
  /// finish_shear for two contacts a and b, bitwise lane by lane (incremental_shear_spring_pair):
  /// k_el (N/m) and the normal force (N) per lane. Precondition: mu > 0 and an incremental form.
  [[gnu::always_inline]] static void finish_shear_pair(const Params& p, const ContactGeometry& ga,
                                                       const ContactGeometry& gb, const History& ha,
                                                       const History& hb, Double2 k_el, Double2 normal_force,
                                                       ContactResult<History>& out_a,
                                                       ContactResult<History>& out_b) {
    const Double2 shear_stiffness = k_el / p.k_r;
    ShearSpringStep shear_a, shear_b;
    incremental_shear_spring_pair(ga, gb, ha.shear_displacement, hb.shear_displacement,
                                  Double2{ha.shear_stiffness, hb.shear_stiffness}, shear_stiffness,
                                  p.mu * normal_force, p.shear_form, shear_a, shear_b);
    out_a.tangential_force = shear_a.force;
    out_a.history.shear_displacement = shear_a.shear_displacement;
    out_a.history.shear_stiffness = shear_stiffness[0];
    out_b.tangential_force = shear_b.force;
    out_b.history.shear_displacement = shear_b.shear_displacement;
    out_b.history.shear_stiffness = shear_stiffness[1];
  }

  /// Inverse of elastic_force: the elastic overlap (m) carrying normal force F >= 0 (N), and the
  /// compliance 1 / k_el there (m/N). Eq. 1 in stiffness form: k_0 = E_g A_ini / L on the linear
  /// branch (linear_stiffness, N/m, with linear_compliance = 1 / k_0 passed in, so that the
  /// solver's loop does not divide by it), and S = C_el E_g / L beyond (stiffening, N/m^2). Linear
  /// branch d = F / k_0; beyond delta_c, with the excess force X = F - k_0 delta_c, the root
  /// u = d - delta_c of S/2 u^2 + k_0 u - X = 0, written without cancellation as
  /// u = 2 X / (k_0 + k_el), where k_el = k_0 + S u = sqrt(k_0^2 + 2 S X) (square the quadratic).
  template <class Real>  // double, or Double2 for solve_clay_pair
  struct ElasticInverse {
    Real overlap;     // m
    Real compliance;  // m/N, 1 / k_el
  };
  static ElasticInverse<double> elastic_overlap_at_force(const Params& p, double linear_stiffness,
                                                         double linear_compliance, double stiffening,
                                                         double force) {
    const double excess = force - linear_stiffness * p.delta_c;  // N, beyond the linear branch's force
    if (excess <= 0.0) return {force * linear_compliance, linear_compliance};
    return elastic_overlap_beyond_delta_c(p, linear_stiffness, stiffening, excess);
  }
  /// Its stiffening branch, from the excess force X > 0 (N), written once for the scalar solver
  /// and the two lanes of solve_clay_pair, so that both take the same operations.
  template <class Real>
  [[gnu::always_inline]] static ElasticInverse<Real> elastic_overlap_beyond_delta_c(const Params& p,
                                                                                    Real linear_stiffness,
                                                                                    Real stiffening,
                                                                                    Real excess) {
    const Real grown = sqrt2(linear_stiffness * linear_stiffness + 2.0 * stiffening * excess);  // N/m
    return {p.delta_c + 2.0 * excess / (linear_stiffness + grown), 1.0 / grown};
  }

  /// log1p(u) for the small relative force increments of a quasi-static step: the series through
  /// u^6 when |u| < 2^-10 (truncation u^6 / 7 < 2e-19 relative, below an ulp), std::log1p beyond.
  static constexpr double log1p_series_limit = 0x1p-10;
  template <class Real>  // double, or Double2 for solve_clay_pair
  [[gnu::always_inline]] static Real log1p_series(Real u) {
    return u * (1.0 - u * (1.0 / 2 - u * (1.0 / 3 - u * (1.0 / 4 - u * (1.0 / 5 - u * (1.0 / 6))))));
  }
  static double log1p_near_zero(double u) {
    if (std::abs(u) < log1p_series_limit) return log1p_series(u);
    return std::log1p(u);
  }

  /// solve_clay_thickness_change for two contacts at once, one per lane of a Double2 (double2.hpp), for
  /// the path nearly every quasi-static solve takes: Newton on either branch of eq. 1, log1p by
  /// its series, a stop within lockstep_iterations. Each lane runs the scalar solver's operations
  /// in its order (a lane that has stopped is left as it is while the other goes on), so where it
  /// is solved the result is the scalar one, bitwise. A lane that leaves that path (bisection,
  /// std::log1p, no stop in time, a root at F_lo) is marked unsolved, and the
  /// caller solves it with the scalar solver. The two lanes' chains of divisions overlap, and each
  /// operation is one instruction for both contacts.
  struct ClayPairSolution {
    Double2 thickness_change;  // m, dT' per lane
    Double2 force;             // N
    Mask2 solved;              // lanes with the scalar solver's result
  };
  [[gnu::always_inline]] static ClayPairSolution solve_clay_pair(const Params& p, Double2 area,
                                                                 Double2 modulus_over_length, Double2 overlap,
                                                                 Double2 lower, Double2 lower_force,
                                                                 Double2 trial_force) {
    constexpr double tolerance = 1e-15;  // as in solve_clay_thickness_change
    // B1-SSCM: 2 or 3 Newton steps nearly always (10,000 steps: 2 % of the lanes go to the scalar
    // solver). A fixed 3 steps with no exit test measure the same, a fixed 4 slower (rate ratios 1.00
    // and 0.96, cases/bench/b1/README.md, the table of alternatives).
    constexpr int lockstep_iterations = 4;
    const double compaction_scale = p.gamma * p.T_c;
    const Double2 film_scale = area * p.clay_reference_stress;
    const Double2 inverse_anchored_scale = 1.0 / (film_scale + lower_force);
    const Double2 linear_stiffness = area * modulus_over_length;
    const Double2 linear_compliance = 1.0 / linear_stiffness;
    const Double2 stiffening = p.C_el * modulus_over_length;
    const Double2 mismatch_tolerance = 1e-12 * overlap;
    const auto film_compaction = [&](Double2 force, Mask2& series_ok) {  // m, dT(F) - lower
      const Double2 u = (force - lower_force) * inverse_anchored_scale;
      series_ok = abs2(u) < log1p_series_limit;
      return compaction_scale * log1p_series(u);
    };
    Double2 lo = lower_force, hi = trial_force;
    Double2 force = lo;
    Double2 inverse_film_force = inverse_anchored_scale;
    Mask2 solved = ~Mask2{};
    Mask2 running = ~Mask2{};  // lanes that have not stopped
    for (int it = 0; it < lockstep_iterations; ++it) {
      // elastic_overlap_at_force, lane by lane: the linear branch, and beyond delta_c (where most
      // contacts of a sample at its in-situ stresses are) the stiffening one, taken only when a
      // running lane needs it. A lane on the linear branch discards what the other branch gave it.
      const Double2 excess = force - linear_stiffness * p.delta_c;
      const Mask2 beyond = excess > 0.0;
      Double2 elastic_overlap = force * linear_compliance;
      Double2 elastic_compliance = linear_compliance;
      if (any2(running & beyond)) {
        const ElasticInverse<Double2> stiff =
            elastic_overlap_beyond_delta_c(p, linear_stiffness, stiffening, excess);
        elastic_overlap = beyond ? stiff.overlap : elastic_overlap;
        elastic_compliance = beyond ? stiff.compliance : elastic_compliance;
      }
      Double2 compaction = Double2{};
      if (it > 0) {
        Mask2 series_ok;
        compaction = film_compaction(force, series_ok);
        solved &= ~running | series_ok;
      }
      const Double2 mismatch = elastic_overlap + lower + compaction - overlap;
      running &= ~(abs2(mismatch) <= mismatch_tolerance);
      const Mask2 below = mismatch < 0.0;
      lo = running & below ? force : lo;
      hi = running & ~below ? force : hi;
      const Double2 film_compliance = compaction_scale * inverse_film_force;
      const Double2 compliance = elastic_compliance + film_compliance;
      const Double2 stiffening_term =
          stiffening * elastic_compliance * elastic_compliance * elastic_compliance;
      const Double2 curvature =
          (elastic_overlap > p.delta_c ? stiffening_term : Double2{}) + film_compliance * inverse_film_force;
      const Double2 next = force - mismatch / compliance;
      const Double2 step = next - force;
      const Mask2 converged =
          (curvature * step * step <= tolerance * next * compliance) | (abs2(step) <= tolerance * next);
      solved &= ~running | ((next > lo) & (next < hi));  // else bisection
      force = running ? next : force;
      running &= ~converged;
      if (!any2(running & solved)) break;
      inverse_film_force = 1.0 / (film_scale + force);
    }
    solved &= ~running;
    // The film never decompacts: a root at or below F_lo goes to the scalar solver, which keeps it.
    solved &= force > lower_force;
    Mask2 series_ok;
    const Double2 thickness_change = lower + film_compaction(force, series_ok);
    return {thickness_change, force, solved & series_ok};
  }

  /// Virgin-curve compaction: the dT' >= lower (m) at which the grain and the film carry the same
  /// force, F_el(overlap - dT') = F_clay(dT'). Precondition: T_c > 0 and
  /// trial_force = F_el(overlap - lower) > F_clay(lower) (the engine-independent loading test).
  /// The same equation is solved with the common force F as unknown: the overlap the two springs
  /// take up, h(F) = d_el(F) + dT(F) - overlap with dT(F) = gamma T_c ln(1 + F / (A_ini sigma_ref)),
  /// is increasing and concave in F (both springs stiffen), bracketed by [F_clay(lower),
  /// trial_force], and has no exponential to overflow (solving for dT' directly overshoots into
  /// exp(dT'/(gamma T_c)) ~ 1e300 when the film is thin). dT(F) is taken relative to the locked
  /// film, dT(F) = lower + gamma T_c ln(1 + (F - F_lo) / (A_ini sigma_ref + F_lo)) with
  /// F_lo = F_clay(lower) (the same function: the logarithms of the two factors add), so the first
  /// mismatch needs no logarithm, the increments of a quasi-static step take a short series, and
  /// dT' keeps the precision of the stored dT. F_lo is the history's max_normal_force, which the
  /// last virgin solve set to the film force at its dT (0 at dT = 0); the pair is carried, not
  /// recomputed, and keeps F_lo = F_clay(dT) to round-off (a test takes 10^5 steps and checks).
  /// Newton from the left end converges monotonically; bisection guards the bracket against
  /// round-off. Stops when the error left by the last Newton step, predicted from h'', is below
  /// 1e-15 of F (at most 100 iterations; in practice two Newton steps, so three overlap evaluations,
  /// the first of them free), or when the overlap mismatch is below 1e-12 of the overlap (1e-18 m here).
  /// Returns dT' and the force F the film carries there.
  [[gnu::always_inline]] static ClaySolution solve_clay_thickness_change(const Params& p,
                                                                         const ElasticColumn& column,
                                                                         double overlap, double lower,
                                                                         double lower_force,
                                                                         double trial_force) {
    constexpr double tolerance = 1e-15;
    constexpr int max_iterations = 100;
    const double compaction_scale = p.gamma * p.T_c;                         // m
    const double film_scale = column.area * p.clay_reference_stress;         // N, A_ini sigma_ref
    const double inverse_anchored_scale = 1.0 / (film_scale + lower_force);  // 1/N
    const auto film_compaction = [&](double force) {                         // m, dT(F) - lower
      return compaction_scale * log1p_near_zero((force - lower_force) * inverse_anchored_scale);
    };
    const double linear_stiffness = column.area * column.modulus_over_length;  // N/m, k_el up to delta_c
    const double linear_compliance = 1.0 / linear_stiffness;                   // m/N
    const double stiffening = p.C_el * column.modulus_over_length;  // N/m^2, dk_el/dd_el beyond delta_c
    double lo = lower_force, hi = trial_force;
    double force = lo;
    // 1 / (A_ini sigma_ref + F) at the current F (1/N); at the start F = F_lo, whose value is at hand.
    double inverse_film_force = inverse_anchored_scale;
    for (int it = 0; it < max_iterations; ++it) {
      const ElasticInverse<double> el =
          elastic_overlap_at_force(p, linear_stiffness, linear_compliance, stiffening, force);
      const double compaction = it == 0 ? 0.0 : film_compaction(force);
      const double mismatch = el.overlap + lower + compaction - overlap;
      if (std::abs(mismatch) <= 1e-12 * overlap) break;
      if (mismatch < 0.0) {
        lo = force;
      } else {
        hi = force;
      }
      // h'(F): the series compliance 1/k_el + 1/k_inel, with k_inel = (A_ini sigma_ref + F)/(gamma T_c);
      // -h''(F) = (dk_el/dd_el) / k_el^3 + gamma T_c / (A_ini sigma_ref + F)^2, dk_el/dd_el = C_el E_g / L
      // beyond delta_c and 0 on the linear branch.
      const double elastic_compliance = el.compliance;  // 1/k_el
      const double film_compliance = compaction_scale * inverse_film_force;
      const double compliance = elastic_compliance + film_compliance;
      const double curvature =
          (el.overlap > p.delta_c ? stiffening * elastic_compliance * elastic_compliance * elastic_compliance
                                  : 0.0) +
          film_compliance * inverse_film_force;
      double next = force - mismatch / compliance;
      // A Newton step s from a point this close leaves an error of about (|h''| / 2h') s^2: once
      // that is below the tolerance (with a factor 2 to spare), next is the root and needs no check.
      const double step = next - force;
      bool converged =
          curvature * step * step <= tolerance * next * compliance || std::abs(step) <= tolerance * next;
      if (!(next > lo && next < hi)) {
        next = 0.5 * (lo + hi);
        converged = false;
      }
      force = next;
      if (converged) break;
      inverse_film_force = 1.0 / (film_scale + force);
    }
    // The film never decompacts (round-off may put the root an ulp below the locked film).
    if (!(force > lower_force)) return {lower, lower_force};
    return {lower + film_compaction(force), force};
  }
};

}  // namespace dem
