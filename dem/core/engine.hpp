// The DEM engine: spheres between six axis-aligned walls, any contact law that follows the
// interface of dem/core/contact_law.hpp. One step is an ordered list of named stages
// (Engine::step, in this order):
//   kick_and_drift(); update_neighbours(); compute_contact_forces(); apply_walls();
//   apply_local_damping(); kick(); update_servos();
// Integration is velocity Verlet with rotation (spheres: isotropic inertia, so the angular
// velocity integrates like the velocity). Local non-viscous damping (PFC) acts on the force of
// step n with the sign of the half-step velocity v(n - 1/2) — the same choice PFC's leapfrog
// makes. Contacts (particle pairs in the Verlet list, and particle-wall candidates) carry the
// law's history; a Verlet rebuild carries the history over, keyed by the particle pair.
// When a contact opens (effective overlap <= 0) the law keeps what it says survives an opening
// (Law::opened; SSCM: the clay film, F_max and the crack) while the surfaces stay closer than
// `history_retention`; beyond it, the history starts afresh. The skin must be at least the
// retention distance, so that a pair within it is never dropped from the Verlet list.
// With `affine_flow` every sphere also moves with the homogeneous strain that the walls impose
// (the background flow of a periodic cell, made to fit the walls): per axis the map
// x -> lo' + (x - lo) (hi' - lo') / (hi - lo) of each step's wall motion. The stored velocities
// are then the fluctuations about that flow (local damping and the kinetic energy see those),
// and the contacts' relative velocities include the flow's difference between the two centres.
// A wall-driven sample then strains as a whole from the first step instead of from a layer next
// to the walls that carries more than the interior while the walls move (cases/lab/README.md).
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/common/binary.hpp"
#include "dem/core/box.hpp"
#include "dem/core/contact_law.hpp"
#include "dem/core/double2.hpp"
#include "dem/core/neighbour.hpp"
#include "dem/core/particles.hpp"
#include "dem/core/worker_governor.hpp"

namespace dem {

struct EngineSettings {
  double time_step = 0.0;          // s, > 0
  double skin = 0.0;               // m, > 0: Verlet skin (rebuild when a sphere moved skin/2)
  double local_damping = 0.0;      // PFC local damping coefficient in [0, 1); 0.7 is PFC's default
  int threads = 1;                 // force slices and OpenMP threads, >= 1; results are
                                   // bitwise-repeatable per count
  bool adapt_threads = true;       // run the slices on fewer threads while a core is held by
                                   // another process (worker_governor.hpp); changes no result.
                                   // Not saved by a checkpoint (a loaded engine adapts)
  bool affine_flow = false;        // spheres move with the walls' homogeneous strain (file comment)
  double density_scaling = 1.0;    // >= 1: masses and inertias multiplied by this factor
                                   // (quasi-static runs: larger stable time step, same statics)
  Vec3 gravity;                    // m/s^2, body acceleration (acts on the scaled mass)
  std::uint64_t seed = 1;          // seeds the per-contact draws of fresh_history
  double history_retention = 0.0;  // m, in [0, skin]: an open contact keeps Law::opened(history)
                                   // while its surfaces are closer than this (0: reset on opening)
};

template <class History>
struct PairContact {
  std::int32_t i = 0, j = 0;       // particle indices, i < j
  double reference_overlap = 0.0;  // m, overlap cancelled at generation (0 if none)
  History history{};
  Vec3 force;                // N, last total force on i (j gets -force)
  double stiffness = 0.0;    // N/m, last normal tangent stiffness (0 when open)
  bool closed = false;       // touching at the last force evaluation
  bool has_history = false;  // touched since its history was last reset (closed, or open
                             //   within the retention distance)
};

template <class History>
struct WallContact {
  std::int32_t i = 0;              // particle index
  double reference_overlap = 0.0;  // m
  History history{};
  Vec3 force;                // N, last total force on the particle
  double stiffness = 0.0;    // N/m, last normal tangent stiffness (0 when open)
  bool closed = false;       // touching at the last force evaluation
  bool has_history = false;  // touched since its history was last reset
};

/// A law may give a contact its initial history when it forms, from a seeded random draw
/// (SSCM: which grain is indented). Laws without `fresh_history` start from History{}.
template <class Law>
typename Law::History fresh_history(std::uint64_t draw) {
  if constexpr (requires { Law::fresh_history(draw); })
    return Law::fresh_history(draw);
  else
    return typename Law::History{};
}

/// What a contact's history keeps when it opens within the retention distance (Law::opened);
/// laws without `opened` keep nothing.
template <class Law>
typename Law::History opened_history(const typename Law::History& h) {
  if constexpr (requires { Law::opened(h); })
    return Law::opened(h);
  else
    return typename Law::History{};
}

/// Whether a law evaluates a block of contacts at once (SscmLaw::evaluate_block): result k is
/// evaluate(p, g[k], *h[k]), bitwise, for blocks of at most Law::block_size contacts.
template <class Law>
concept has_block_evaluation = requires(const typename Law::Params& p, std::span<const ContactGeometry> g,
                                        std::span<const typename Law::History* const> h,
                                        std::span<ContactResult<typename Law::History>> r) {
  Law::block_size;
  Law::evaluate_block(p, g, h, r);
};

/// Whether a law reads ContactGeometry::effective_mass (true unless it says otherwise, as SscmLaw
/// does); when it does not, the engine may leave it 0.
template <class Law>
constexpr bool reads_effective_mass = [] {
  if constexpr (requires { Law::reads_effective_mass; })
    return Law::reads_effective_mass;
  else
    return true;
}();

/// Whether a history carries a compacted clay film (Law::carries_film); false for other laws.
template <class Law>
bool carries_film(const typename Law::History& h) {
  if constexpr (requires { Law::carries_film(h); })
    return Law::carries_film(h);
  else
    return false;
}

/// SplitMix64 finaliser: a well-mixed 64-bit hash (for per-contact random draws that do not
/// depend on thread count or loop order).
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

template <class Law>
class Engine {
 public:
  using Params = typename Law::Params;
  using History = typename Law::History;

  /// Takes ownership of the particles. Particles are reordered by linked cell for locality
  /// (their `id` keeps the input order). Computes the forces of the initial state.
  Engine(Particles particles, Box box, Params particle_params, Params wall_params, EngineSettings settings)
      : p_(std::move(particles)),
        box_(box),
        particle_params_(particle_params),
        wall_params_(wall_params),
        settings_(settings) {
    if (!(settings_.time_step > 0.0)) throw std::invalid_argument("time_step must be > 0 s");
    if (!(settings_.skin > 0.0)) throw std::invalid_argument("skin must be > 0 m");
    if (settings_.local_damping < 0.0 || settings_.local_damping >= 1.0)
      throw std::invalid_argument("local_damping must be in [0, 1)");
    if (settings_.threads < 1) throw std::invalid_argument("threads must be >= 1");
    governor_ = WorkerGovernor(settings_.threads, settings_.adapt_threads);
    if (p_.mass_scale.size() != p_.size())
      throw std::invalid_argument("particles: one mass_scale per sphere (Particles::add sets 1)");
    if (!(settings_.density_scaling >= 1.0)) throw std::invalid_argument("density_scaling must be >= 1");
    if (!(settings_.history_retention >= 0.0))
      throw std::invalid_argument("history_retention must be >= 0 m");
    if (settings_.history_retention > settings_.skin) {
      std::ostringstream message;
      message << "the Verlet skin (" << settings_.skin * 1e6
              << " um) must be at least the history retention distance (" << settings_.history_retention * 1e6
              << " um): a pair within it would drop out of the neighbour list and lose its film";
      throw std::invalid_argument(message.str());
    }
    if (settings_.density_scaling != 1.0)
      for (std::size_t a = 0; a < p_.size(); ++a) {
        p_.mass[a] *= settings_.density_scaling;
        p_.inv_mass[a] /= settings_.density_scaling;
        p_.inv_inertia[a] /= settings_.density_scaling;
      }
    if (p_.size() > 0) {
      const double r_max = *std::max_element(p_.radius.begin(), p_.radius.end());
      p_.permute(spatial_order(p_.position, box_, 2.0 * r_max + settings_.skin));
    }
    rebuild_neighbours();
    compute_forces();
  }

  /// One time step (see the stage list at the top of the file).
  void step() {
    kick_and_drift();
    update_neighbours();
    compute_forces();
    kick();
    update_servos();
    governor_.count_step();
    ++steps_;
    time_ = static_cast<double>(steps_) * settings_.time_step;
  }

  void run(std::int64_t n) {
    for (std::int64_t k = 0; k < n; ++k) step();
  }

  // --- control ------------------------------------------------------------------------------
  void set_axis_control(int axis, const AxisControl& c) {
    control_.at(axis) = c;
    if (c.mode == WallControl::velocity)
      for (int side = 0; side < 2; ++side) wall_velocity_[wall_index(axis, side)] = c.inward_velocity;
  }
  const AxisControl& axis_control(int axis) const { return control_.at(axis); }

  /// Cancels every overlap present now with a per-contact reference gap (pairs and walls), so
  /// the current configuration carries no force; velocities are zeroed.
  void set_reference_overlaps() {
    for (auto& c : contacts_) {
      const double dist = norm(p_.position[c.i] - p_.position[c.j]);
      c.reference_overlap = std::max(0.0, p_.radius[c.i] + p_.radius[c.j] - dist);
      c.history = History{};
      c.force = Vec3{};  // invariant: an open contact carries no force
      c.stiffness = 0.0;
      c.closed = false;
      c.has_history = false;
    }
    for (int w = 0; w < 6; ++w)
      for (auto& c : wall_contacts_[w]) {
        c.reference_overlap = std::max(0.0, p_.radius[c.i] - wall_gap(w, c.i));
        c.history = History{};
        c.force = Vec3{};
        c.stiffness = 0.0;
        c.closed = false;
        c.has_history = false;
      }
    for (std::size_t a = 0; a < p_.size(); ++a) p_.velocity[a] = p_.angular_velocity[a] = Vec3{};
    compute_forces();
  }

  /// Changes the time step (s, > 0); velocity Verlet restarts cleanly from the current forces.
  void set_time_step(double dt) {
    if (!(dt > 0.0)) throw std::invalid_argument("time_step must be > 0 s");
    settings_.time_step = dt;
  }

  /// Removes the flagged particles (flag per current index) with all their contacts; the
  /// contacts of the others keep their history. Forces are recomputed.
  void remove_particles(const std::vector<char>& removed) {
    const std::vector<std::int64_t> map = p_.remove_if(removed);
    std::vector<PairContact<History>> kept;
    kept.reserve(contacts_.size());
    for (const auto& c : contacts_)
      if (map[c.i] >= 0 && map[c.j] >= 0) {
        PairContact<History> k = c;
        k.i = static_cast<std::int32_t>(map[c.i]);
        k.j = static_cast<std::int32_t>(map[c.j]);
        kept.push_back(k);
      }
    contacts_.swap(kept);  // order preserved: still sorted by (i, j)
    for (auto& list : wall_contacts_) {
      std::vector<WallContact<History>> wk;
      for (const auto& c : list)
        if (map[c.i] >= 0) {
          WallContact<History> k = c;
          k.i = static_cast<std::int32_t>(map[c.i]);
          wk.push_back(k);
        }
      list.swap(wk);
    }
    std::vector<Vec3> at_build;
    for (std::size_t a = 0; a < map.size(); ++a)
      if (map[a] >= 0) at_build.push_back(position_at_build_[a]);
    position_at_build_.swap(at_build);
    ++neighbour_builds_;  // the contact list changed: per-thread spans must be recomputed
    compute_forces();
  }

  // --- checkpoint ---------------------------------------------------------------------------
  /// Writes everything the next step depends on: particles (with the forces of the last
  /// evaluation, which the next half kick uses), walls, controls, contacts with their histories,
  /// the Verlet-list reference state, the last evaluation's sums, time and step count. Scratch
  /// buffers are not written (they are re-zeroed before use). load() of these bytes continues
  /// bitwise-identically to the engine that wrote them (same thread count).
  void save(common::ByteWriter& w) const {
    w.tag(checkpoint_tag);
    w.put_string(Law::name);
    w.put_vector(p_.position);
    w.put_vector(p_.velocity);
    w.put_vector(p_.angular_velocity);
    w.put_vector(p_.force);
    w.put_vector(p_.torque);
    w.put_vector(p_.radius);
    w.put_vector(p_.mass);
    w.put_vector(p_.inv_mass);
    w.put_vector(p_.inv_inertia);
    w.put_vector(p_.mass_scale);
    w.put_vector(p_.id);
    w.put(box_);
    put_params(w, particle_params_);
    put_params(w, wall_params_);
    put_settings(w, settings_);
    w.put(control_);
    w.put(wall_velocity_);
    w.put(wall_force_);
    w.put(wall_stiffness_);
    put_contacts(w, contacts_);
    for (const auto& l : wall_contacts_) put_contacts(w, l);
    w.put_vector(position_at_build_);
    w.put(box_at_build_);
    w.put(max_displacement_);
    w.put(neighbour_builds_);
    w.put(touching_pairs_);
    w.put(touching_walls_);
    w.put(contact_force_sum());
    w.put(unbalanced_force_sum_);
    w.put(film_resets_);
    w.put(time_);
    w.put(steps_);
    w.tag(checkpoint_tag);
  }

  /// The engine that save() wrote (throws std::runtime_error on a truncated or foreign stream).
  static Engine load(common::ByteReader& r) {
    Engine e{FromCheckpoint{}};
    r.expect_tag(checkpoint_tag, "an engine checkpoint");
    if (const std::string law = r.get_string(); law != Law::name)
      throw std::runtime_error("engine checkpoint: written for the contact law '" + law +
                               "', this engine's is '" + Law::name + "'");
    Particles& p = e.p_;
    p.position = r.get_vector<Vec3>();
    p.velocity = r.get_vector<Vec3>();
    p.angular_velocity = r.get_vector<Vec3>();
    p.force = r.get_vector<Vec3>();
    p.torque = r.get_vector<Vec3>();
    p.radius = r.get_vector<double>();
    p.mass = r.get_vector<double>();
    p.inv_mass = r.get_vector<double>();
    p.inv_inertia = r.get_vector<double>();
    p.mass_scale = r.get_vector<double>();
    p.id = r.get_vector<std::int64_t>();
    const std::size_t n = p.radius.size();
    for (std::size_t len :
         {p.position.size(), p.velocity.size(), p.angular_velocity.size(), p.force.size(), p.torque.size(),
          p.mass.size(), p.inv_mass.size(), p.inv_inertia.size(), p.mass_scale.size(), p.id.size()})
      if (len != n) throw std::runtime_error("engine checkpoint: particle arrays of different lengths");
    e.box_ = r.get<Box>();
    e.particle_params_ = get_params(r);
    e.wall_params_ = get_params(r);
    e.settings_ = get_settings(r);
    e.control_ = r.get<std::array<AxisControl, 3>>();
    e.wall_velocity_ = r.get<std::array<double, 6>>();
    e.wall_force_ = r.get<std::array<double, 6>>();
    e.wall_stiffness_ = r.get<std::array<double, 6>>();
    e.contacts_ = get_contacts<PairContact<History>>(r);
    for (auto& l : e.wall_contacts_) l = get_contacts<WallContact<History>>(r);
    e.position_at_build_ = r.get_vector<Vec3>();
    e.box_at_build_ = r.get<Box>();
    e.max_displacement_ = r.get<double>();
    e.neighbour_builds_ = r.get<std::int64_t>();
    e.touching_pairs_ = r.get<std::int64_t>();
    e.touching_walls_ = r.get<std::int64_t>();
    r.get<double>();  // the contact force sum: recomputed from the contacts when asked for
    e.unbalanced_force_sum_ = r.get<double>();
    e.film_resets_ = r.get<std::int64_t>();
    e.time_ = r.get<double>();
    e.steps_ = r.get<std::int64_t>();
    r.expect_tag(checkpoint_tag, "the end of an engine checkpoint");
    if (e.position_at_build_.size() != n)
      throw std::runtime_error("engine checkpoint: Verlet reference of another size");
    for (const auto& c : e.contacts_)
      if (c.i < 0 || c.j < 0 || static_cast<std::size_t>(c.j) >= n || c.i >= c.j)
        throw std::runtime_error("engine checkpoint: contact with a particle index out of range");
    for (const auto& l : e.wall_contacts_)
      for (const auto& c : l)
        if (c.i < 0 || static_cast<std::size_t>(c.i) >= n)
          throw std::runtime_error("engine checkpoint: wall contact with a particle index out of range");
    if (e.settings_.threads < 1) throw std::runtime_error("engine checkpoint: thread count < 1");
    e.governor_ = WorkerGovernor(e.settings_.threads);
    return e;
  }

  // --- state --------------------------------------------------------------------------------
  const Particles& particles() const { return p_; }
  const Box& box() const { return box_; }
  const std::vector<PairContact<History>>& contacts() const { return contacts_; }
  const std::vector<WallContact<History>>& wall_contacts(int wall) const { return wall_contacts_.at(wall); }
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double time_step() const { return settings_.time_step; }
  const EngineSettings& settings() const { return settings_; }
  /// Sphere a's velocity in the lab frame (m/s): the stored velocity, plus the affine flow at its
  /// centre when that is on (the stored one is then the fluctuation about the flow).
  Vec3 total_velocity(std::size_t a) const {
    return settings_.affine_flow ? p_.velocity.at(a) + affine_velocity(p_.position.at(a)) : p_.velocity.at(a);
  }
  /// Turns the affine background flow on or off (EngineSettings::affine_flow), e.g. for a state
  /// restored into a run with the other choice; the next step's drift takes the walls' rates.
  void set_affine_flow(bool on) { settings_.affine_flow = on; }
  const Params& particle_params() const { return particle_params_; }
  const Params& wall_params() const { return wall_params_; }
  std::int64_t neighbour_builds() const { return neighbour_builds_; }
  /// The threads that run the force slices (worker_governor.hpp): how many run them now, and
  /// how many steps ran on fewer threads than slices.
  const WorkerGovernor& governor() const { return governor_; }
  /// Runs the slices on `workers` threads from now on (clamped to [1, threads]), without adapting.
  void pin_threads(int workers) { governor_.pin(workers); }
  /// Contacts whose compacted clay film (Law::carries_film) has been erased since the start:
  /// opened beyond the retention distance, or dropped from the neighbour list (removed grains
  /// and set_reference_overlaps are not counted).
  std::int64_t film_resets() const { return film_resets_; }

  /// Sum of contact normal forces on a wall, N (compressive positive).
  double wall_force(int wall) const { return wall_force_.at(wall); }
  /// Wall stress: normal force over the wall's current area, Pa (compressive positive).
  double wall_stress(int wall) const { return wall_force_.at(wall) / box_.area(wall / 2); }
  /// Mean of the six wall stresses, Pa.
  double mean_wall_stress() const {
    double s = 0.0;
    for (int w = 0; w < 6; ++w) s += wall_stress(w);
    return s / 6.0;
  }
  /// Inward velocity of a wall, m/s.
  double wall_velocity(int wall) const { return wall_velocity_.at(wall); }
  /// Summed normal stiffness of the contacts on a wall, N/m.
  double wall_stiffness(int wall) const { return wall_stiffness_.at(wall); }

  /// Particle pairs with positive effective overlap at the last force evaluation.
  std::int64_t touching_pairs() const { return touching_pairs_; }
  /// Particle-wall contacts with positive effective overlap.
  std::int64_t touching_wall_contacts() const { return touching_walls_; }
  /// Mean magnitude of contact forces (pairs and walls) at the last evaluation, N.
  double mean_contact_force() const {
    const auto n = touching_pairs_ + touching_walls_;
    return n > 0 ? contact_force_sum() / static_cast<double>(n) : 0.0;
  }
  /// Sum of the contact force magnitudes (pairs and walls) at the last evaluation, N. Taken from
  /// the contacts when first asked for after an evaluation (the RVE asks every control check,
  /// not every step), in the order a slice meets its contacts: pairs, then walls.
  double contact_force_sum() const {
    if (force_sum_evaluation_ != force_evaluations_) {
      force_sum_ = sum_contact_forces();
      force_sum_evaluation_ = force_evaluations_;
    }
    return force_sum_;
  }
  /// Mean magnitude of the net (undamped) force on a particle, N.
  double mean_unbalanced_force() const {
    return p_.size() > 0 ? unbalanced_force_sum_ / static_cast<double>(p_.size()) : 0.0;
  }
  /// PFC's unbalanced-force ratio: mean net force / mean contact force (0 at equilibrium).
  /// A sample with no loaded contact carries nothing and is not in equilibrium: 1.
  double unbalanced_force_ratio() const {
    const double c = mean_contact_force();
    return c > 0.0 ? mean_unbalanced_force() / c : 1.0;
  }

  /// Love-Weber average stress of the sample, Pa, compressive positive, symmetrised:
  /// sigma = (1/V) [ sum_pairs (x_i - x_j) (x) F_i + sum_walls (x_i - x_contact) (x) F_i ].
  Eigen::Matrix3d love_weber_stress() const {
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    auto add = [&s](const Vec3& l, const Vec3& f) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s(a, b) += l[a] * f[b];
    };
    for (const auto& c : contacts_) add(p_.position[c.i] - p_.position[c.j], c.force);
    for (int w = 0; w < 6; ++w)
      for (const auto& c : wall_contacts_[w]) {
        const Vec3 n = wall_normal(w);
        add(wall_gap(w, c.i) * n, c.force);
      }
    s /= box_.volume();
    return 0.5 * (s + s.transpose());
  }

  /// Kinetic energy (translational + rotational) of the moving spheres (with mass_scale), J.
  double kinetic_energy() const {
    double e = 0.0;
    for (std::size_t a = 0; a < p_.size(); ++a)
      e += 0.5 * (p_.mass[a] * p_.mass_scale[a]) * norm2(p_.velocity[a]) +
           0.5 / p_.inv_inertia[a] * norm2(p_.angular_velocity[a]);
    return e;
  }

  /// Largest stable time step estimate, s: for each sphere, 2/omega with omega^2 bounded
  /// (Gershgorin) by 2 K_i / m_i, K_i the summed normal stiffness of its contacts and m_i the
  /// mass it moves with (times mass_scale), i.e. dt_crit = min_i sqrt(2 m_i / K_i). Spheres without
  /// contacts do not limit it.
  double critical_time_step() const {
    return critical_time_step([](const PairContact<History>& c) { return c.stiffness; },
                              [](int, const WallContact<History>& c) { return c.stiffness; });
  }

  /// The same bound with the stiffness of each contact given by the caller (N/m; e.g. a law's
  /// unloading stiffness plus its shear spring): pair_k(PairContact), wall_k(wall, WallContact).
  template <class PairStiffness, class WallStiffness>
  double critical_time_step(PairStiffness pair_k, WallStiffness wall_k) const {
    return critical_time_step(contact_stiffness_sums(pair_k, wall_k));
  }

  /// The bound from each sphere's summed contact stiffness k (N/m, as contact_stiffness_sums).
  double critical_time_step(const std::vector<double>& k) const {
    if (k.size() != p_.size()) throw std::invalid_argument("critical_time_step: one stiffness per sphere");
    double dt = INFINITY;
    for (std::size_t a = 0; a < p_.size(); ++a)
      if (k[a] > 0.0) dt = std::min(dt, std::sqrt(2.0 * (p_.mass[a] * p_.mass_scale[a]) / k[a]));
    return dt;
  }

  /// Each sphere's summed stiffness of its closed contacts (N/m; pair_k, wall_k as above).
  template <class PairStiffness, class WallStiffness>
  std::vector<double> contact_stiffness_sums(PairStiffness pair_k, WallStiffness wall_k) const {
    std::vector<double> k(p_.size(), 0.0);
    for (const auto& c : contacts_) {
      if (!c.closed) continue;
      const double kc = pair_k(c);
      k[c.i] += kc;
      k[c.j] += kc;
    }
    for (int w = 0; w < 6; ++w)
      for (const auto& c : wall_contacts_[w])
        if (c.closed) k[c.i] += wall_k(w, c);
    return k;
  }

  /// Per-sphere mass scaling (quasi-static runs): sphere a moves with its mass and moment of
  /// inertia times scale[a] >= 1 from now on (indexed like particles()). Forces, the laws'
  /// effective masses and the body forces keep the sphere's own mass. A sphere whose scale is
  /// unchanged keeps its inverse mass and inertia bitwise (one set back to 1 gets 1 / m, which
  /// may differ from its first inverse by an ulp); velocities are kept.
  void set_mass_scale(std::span<const double> scale) {
    if (scale.size() != p_.size()) throw std::invalid_argument("set_mass_scale: one scale per sphere");
    for (double s : scale)
      if (!(s >= 1.0) || !std::isfinite(s))
        throw std::invalid_argument("set_mass_scale: a scale must be finite and >= 1");
    for (std::size_t a = 0; a < p_.size(); ++a) {
      if (scale[a] == p_.mass_scale[a]) continue;
      const double m = p_.mass[a] * scale[a];
      p_.inv_mass[a] = 1.0 / m;
      p_.inv_inertia[a] = Particles::inverse_inertia(m, p_.radius[a]);
      p_.mass_scale[a] = scale[a];
    }
  }

 private:
  // "SCSMENG6": version 6, every record field by field (the law's name follows the tag; its
  // parameters and the contacts' histories in the order of Law::for_each_param and
  // Law::for_each_history).
  static constexpr std::uint64_t checkpoint_tag = common::blob_tag("SCSMENG6");
  // One field of a law's record or a contact: a flag as 0 or 1, an enumeration as its underlying
  // integer, numbers and vectors as they are.
  template <class T>
  static void put_field(common::ByteWriter& w, const T& v) {
    if constexpr (std::is_same_v<T, bool>)
      w.put<std::uint8_t>(v ? 1 : 0);
    else if constexpr (std::is_enum_v<T>)
      w.put(static_cast<std::underlying_type_t<T>>(v));
    else {
      static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, Vec3>);
      w.put(v);
    }
  }
  template <class T>
  static void get_field(common::ByteReader& r, T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      const auto flag = r.get<std::uint8_t>();
      if (flag > 1) throw std::runtime_error("engine checkpoint: a flag neither 0 nor 1");
      v = flag == 1;
    } else if constexpr (std::is_enum_v<T>)
      v = static_cast<T>(r.get<std::underlying_type_t<T>>());
    else {
      static_assert(std::is_arithmetic_v<T> || std::is_same_v<T, Vec3>);
      v = r.get<T>();
    }
  }
  static void put_params(common::ByteWriter& w, const Params& p) {
    Law::for_each_param(p, [&](const auto& f) { put_field(w, f); });
  }
  static Params get_params(common::ByteReader& r) {
    Params p{};
    Law::for_each_param(p, [&](auto& f) { get_field(r, f); });
    return p;
  }
  // A pair or wall contact list: its length, then each contact's fields in declaration order.
  template <class Contact>
  static void put_contacts(common::ByteWriter& w, const std::vector<Contact>& list) {
    w.put<std::uint64_t>(list.size());
    for (const Contact& c : list) {
      w.put(c.i);
      if constexpr (requires { c.j; }) w.put(c.j);
      w.put(c.reference_overlap);
      Law::for_each_history(c.history, [&](const auto& f) { put_field(w, f); });
      w.put(c.force);
      w.put(c.stiffness);
      put_field(w, c.closed);
      put_field(w, c.has_history);
    }
  }
  template <class Contact>
  static std::vector<Contact> get_contacts(common::ByteReader& r) {
    const auto n = r.get<std::uint64_t>();
    std::vector<Contact> list;
    for (std::uint64_t k = 0; k < n; ++k) {  // a length beyond the stream ends in "truncated"
      Contact& c = list.emplace_back();
      c.i = r.get<std::int32_t>();
      if constexpr (requires { c.j; }) c.j = r.get<std::int32_t>();
      c.reference_overlap = r.get<double>();
      Law::for_each_history(c.history, [&](auto& f) { get_field(r, f); });
      c.force = r.get<Vec3>();
      c.stiffness = r.get<double>();
      get_field(r, c.closed);
      get_field(r, c.has_history);
    }
    return list;
  }
  static void put_settings(common::ByteWriter& w, const EngineSettings& s) {
    w.put(s.time_step);
    w.put(s.skin);
    w.put(s.local_damping);
    w.put<std::int32_t>(s.threads);
    w.put<std::uint8_t>(s.affine_flow ? 1 : 0);
    w.put(s.density_scaling);
    w.put(s.gravity);
    w.put(s.seed);
    w.put(s.history_retention);
  }
  static EngineSettings get_settings(common::ByteReader& r) {
    EngineSettings s;
    s.time_step = r.get<double>();
    s.skin = r.get<double>();
    s.local_damping = r.get<double>();
    s.threads = r.get<std::int32_t>();
    const auto affine = r.get<std::uint8_t>();
    if (affine > 1) throw std::runtime_error("engine checkpoint: affine_flow flag neither 0 nor 1");
    s.affine_flow = affine == 1;
    s.density_scaling = r.get<double>();
    s.gravity = r.get<Vec3>();
    s.seed = r.get<std::uint64_t>();
    s.history_retention = r.get<double>();
    return s;
  }
  struct FromCheckpoint {};
  explicit Engine(FromCheckpoint) {}

  // --- stages -------------------------------------------------------------------------------
  void kick_and_drift() {
    const double dt = settings_.time_step;
    if (settings_.affine_flow) set_affine_flow_rates();
    max_displacement_ = std::sqrt(settings_.affine_flow ? kick_and_drift_spheres<true>(dt)
                                                        : kick_and_drift_spheres<false>(dt));
    for (int axis = 0; axis < 3; ++axis) {
      box_.lo[axis] += dt * wall_velocity_[wall_index(axis, 0)];
      box_.hi[axis] -= dt * wall_velocity_[wall_index(axis, 1)];
    }
  }

  // The spheres' half kick and drift (with the affine flow: the flow's displacement added, one
  // loop for both so that the plain one stays as it was); returns the largest squared displacement
  // since the last Verlet build.
  template <bool kWithFlow>
  double kick_and_drift_spheres(double dt) {
    const double half = 0.5 * dt;
    const std::size_t n = p_.size();
    double max_disp2 = 0.0;
#pragma omp parallel for num_threads(governor_.workers()) schedule(static) reduction(max : max_disp2)
    for (std::size_t a = 0; a < n; ++a) {
      p_.velocity[a] += (half * p_.inv_mass[a]) * p_.force[a];
      p_.angular_velocity[a] += (half * p_.inv_inertia[a]) * p_.torque[a];
      if constexpr (kWithFlow)
        p_.position[a] += dt * (p_.velocity[a] + affine_velocity(p_.position[a]));
      else
        p_.position[a] += dt * p_.velocity[a];
      max_disp2 = std::max(max_disp2, norm2(p_.position[a] - position_at_build_[a]));
    }
    return max_disp2;
  }

  // The affine flow of this step's wall motion, from the box before the walls move: per axis the
  // strain rate -(v_lo + v_hi) / (hi - lo) (inward wall speeds) and the speed v_lo at x = lo.
  void set_affine_flow_rates() {
    for (int axis = 0; axis < 3; ++axis) {
      const double v_lo = wall_velocity_[wall_index(axis, 0)], v_hi = wall_velocity_[wall_index(axis, 1)];
      affine_.rate[axis] = -(v_lo + v_hi) / (box_.hi[axis] - box_.lo[axis]);
      affine_.lo_speed[axis] = v_lo;
      affine_.lo[axis] = box_.lo[axis];
    }
  }
  // The flow's velocity at x (m/s), and its difference between two points d apart (from the rates
  // of the last set_affine_flow_rates; used only with affine_flow).
  Vec3 affine_velocity(const Vec3& x) const {
    return {affine_.lo_speed[0] + (x.x - affine_.lo[0]) * affine_.rate[0],
            affine_.lo_speed[1] + (x.y - affine_.lo[1]) * affine_.rate[1],
            affine_.lo_speed[2] + (x.z - affine_.lo[2]) * affine_.rate[2]};
  }
  Vec3 affine_difference(const Vec3& d) const {
    return {affine_.rate[0] * d.x, affine_.rate[1] * d.y, affine_.rate[2] * d.z};
  }

  void update_neighbours() {
    double wall_disp = 0.0;
    for (int axis = 0; axis < 3; ++axis)
      wall_disp = std::max({wall_disp, std::abs(box_.lo[axis] - box_at_build_.lo[axis]),
                            std::abs(box_.hi[axis] - box_at_build_.hi[axis])});
    // Pairs stay valid while no sphere moved skin/2; sphere-wall candidates while the sphere's
    // and the wall's displacements together stay below the skin.
    if (2.0 * max_displacement_ > settings_.skin || max_displacement_ + wall_disp > settings_.skin)
      rebuild_neighbours();
  }

  void rebuild_neighbours() {
    const std::vector<PairIndex> pairs =
        build_pair_list(p_.position, p_.radius, box_, settings_.skin, governor_.workers());
    // Merge: both lists are sorted by (i, j); surviving pairs keep reference gap and history.
    // A pair that drops out with a film is a reset (only possible beyond the skin, so beyond the
    // retention distance): counted as the films before minus the films carried over.
    std::vector<PairContact<History>> next(pairs.size());
    const std::int64_t films = count_films(contacts_);
    std::size_t old = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      next[k].i = pairs[k].i;
      next[k].j = pairs[k].j;
      while (old < contacts_.size() && PairIndex{contacts_[old].i, contacts_[old].j} < pairs[k]) ++old;
      if (old < contacts_.size() && contacts_[old].i == pairs[k].i && contacts_[old].j == pairs[k].j)
        next[k] = contacts_[old];
    }
    film_resets_ += films - count_films(next);
    contacts_.swap(next);
    for (int w = 0; w < 6; ++w) {
      const auto cand = wall_candidates(p_.position, p_.radius, box_, w / 2, w % 2, settings_.skin);
      std::vector<WallContact<History>> nw(cand.size());
      std::size_t o = 0;
      const auto& prev = wall_contacts_[w];
      for (std::size_t k = 0; k < cand.size(); ++k) {
        nw[k].i = cand[k];
        while (o < prev.size() && prev[o].i < cand[k]) ++o;
        if (o < prev.size() && prev[o].i == cand[k]) nw[k] = prev[o];
      }
      film_resets_ += count_films(prev) - count_films(nw);
      wall_contacts_[w].swap(nw);
    }
    position_at_build_ = p_.position;
    box_at_build_ = box_;
    max_displacement_ = 0.0;
    ++neighbour_builds_;
  }

  template <class Contact>
  static std::int64_t count_films(const std::vector<Contact>& list) {
    if constexpr (!requires(const History& h) { Law::carries_film(h); }) return 0;
    std::int64_t n = 0;
    for (const auto& c : list) n += c.has_history && carries_film<Law>(c.history);
    return n;
  }

  // Forces of the current configuration, in one parallel region. The work is cut into
  // settings_.threads slices; slice t owns the particles [a0, a1) and the pair contacts [c0, c1):
  //   zero_buffers; (barrier) compute_contact_forces; (barrier) reduce_buffers; apply_walls;
  //   apply_body_forces; apply_local_damping.
  // Pair forces accumulate into a per-slice buffer (slice 0: the particle arrays), zeroed and
  // summed only over the index span that slice's contacts touch; wall contacts are taken by the
  // slice that owns the particle. Sums run in slice order: results depend only on the slice count.
  // The governor (worker_governor.hpp) picks how many threads run the slices, each thread taking
  // every team-th slice, so a held core costs a thread and not the results. Each slice zeroes
  // and reduces its own particles, so cache lines stay on one core.
  void compute_forces() {
    const int ns = settings_.threads;
    if (static_cast<int>(force_buffer_.size()) != ns - 1) {
      force_buffer_.assign(ns - 1, {});
      torque_buffer_.assign(ns - 1, {});
    }
    for (auto& b : force_buffer_) b.resize(p_.size());
    for (auto& b : torque_buffer_) b.resize(p_.size());
    thread_stats_.assign(ns, ThreadStats{});
    update_touched_spans();
    const bool sample = governor_.sample_due();
#pragma omp parallel num_threads(governor_.workers())
    {
#ifdef _OPENMP
      const int w = omp_get_thread_num(), team = omp_get_num_threads();
#else
      const int w = 0, team = 1;
#endif
      if (sample) governor_.record(w, team);
      for (int t = w; t < ns; t += team) zero_buffers(t, slice(p_.size(), t));
#pragma omp barrier
      for (int t = w; t < ns; t += team) compute_contact_forces(t, force_sink(t), thread_stats_[t]);
#pragma omp barrier
      for (int t = w; t < ns; t += team) {
        const auto [a0, a1] = slice(p_.size(), t);
        reduce_buffers(a0, a1);
        apply_walls(a0, a1, thread_stats_[t]);
        apply_body_forces(a0, a1);
        apply_local_damping(a0, a1, thread_stats_[t]);
      }
    }
    if (sample) governor_.observe();
    touching_pairs_ = touching_walls_ = 0;
    unbalanced_force_sum_ = 0.0;
    ++force_evaluations_;
    wall_force_.fill(0.0);
    wall_stiffness_.fill(0.0);
    for (const ThreadStats& s : thread_stats_) {  // fixed order: deterministic sums
      film_resets_ += s.film_resets;
      touching_pairs_ += s.touching_pairs;
      touching_walls_ += s.touching_walls;
      unbalanced_force_sum_ += s.unbalanced_force_sum;
      for (int w = 0; w < 6; ++w) {
        wall_force_[w] += s.wall_force[w];
        wall_stiffness_[w] += s.wall_stiffness[w];
      }
    }
  }

  struct ForceSink {
    Vec3* force;
    Vec3* torque;
  };
  struct alignas(64) ThreadStats {  // one per slice, whole cache lines: no false sharing
    std::int64_t touching_pairs = 0, touching_walls = 0, film_resets = 0;
    double unbalanced_force_sum = 0.0;
    std::array<double, 6> wall_force{}, wall_stiffness{};
  };
  struct Span {
    std::size_t begin = 0, end = 0;  // indices [begin, end)
  };
  // Slice t's share of `count` particles or pair contacts: the cut that fixes the order of the
  // force sums (compute_forces) and of the contact force sum taken after it (sum_contact_forces).
  Span slice(std::size_t count, int t) const {
    const auto ns = static_cast<std::size_t>(settings_.threads), ts = static_cast<std::size_t>(t);
    return {count * ts / ns, count * (ts + 1) / ns};
  }
  // The first contact of a wall's list (sorted by particle) whose particle index is at least a.
  template <class List>
  static auto first_wall_contact(List& list, std::size_t a) {
    return std::lower_bound(list.begin(), list.end(), a,
                            [](const auto& c, std::size_t x) { return static_cast<std::size_t>(c.i) < x; });
  }

  // The particle-index span each slice's pair contacts write to (recomputed when the
  // contact list changes).
  void update_touched_spans() {
    const int nt = settings_.threads;
    if (spans_build_ == neighbour_builds_ && static_cast<int>(touched_span_.size()) == nt) return;
    touched_span_.assign(nt, Span{});
    for (int t = 0; t < nt; ++t) {
      const auto [c0, c1] = slice(contacts_.size(), t);
      if (c0 == c1) continue;
      Span s{static_cast<std::size_t>(contacts_[c0].i), 0};
      for (std::size_t k = c0; k < c1; ++k) s.end = std::max<std::size_t>(s.end, contacts_[k].j + 1);
      touched_span_[t] = s;
    }
    spans_build_ = neighbour_builds_;
  }

  void zero_buffers(int t, Span particles) {
    std::fill(p_.force.begin() + particles.begin, p_.force.begin() + particles.end, Vec3{});
    std::fill(p_.torque.begin() + particles.begin, p_.torque.begin() + particles.end, Vec3{});
    if (t == 0) return;
    const Span s = touched_span_[t];
    std::fill(force_buffer_[t - 1].begin() + s.begin, force_buffer_[t - 1].begin() + s.end, Vec3{});
    std::fill(torque_buffer_[t - 1].begin() + s.begin, torque_buffer_[t - 1].begin() + s.end, Vec3{});
  }
  ForceSink force_sink(int t) {
    if (t == 0) return {p_.force.data(), p_.torque.data()};
    return {force_buffer_[t - 1].data(), torque_buffer_[t - 1].data()};
  }

  void reduce_buffers(std::size_t a0, std::size_t a1) {
    for (std::size_t b = 0; b < force_buffer_.size(); ++b) {
      const Span s = touched_span_[b + 1];
      const std::size_t lo = std::max(a0, s.begin), hi = std::min(a1, s.end);
      for (std::size_t a = lo; a < hi; ++a) {
        p_.force[a] += force_buffer_[b][a];
        p_.torque[a] += torque_buffer_[b][a];
      }
    }
  }

  void compute_contact_forces(int t, ForceSink sink, ThreadStats& stats) {
    if constexpr (has_block_evaluation<Law>) {
      compute_contact_forces_in_blocks(t, sink, stats);
      return;
    }
    // The one-contact loop is written out here rather than through the block loop's helpers
    // (pair_touches, pair_geometry, apply_pair_result): through them, the linear law's B1 runs
    // 0.68x as fast (cases/bench/b1/README.md, "How the SSCM step is made cheap").
    const auto [c0, c1] = slice(contacts_.size(), t);
    const double dt = settings_.time_step;
    Vec3* f = sink.force;
    Vec3* tq = sink.torque;
    // Local tallies: the stores through f and tq could alias a ThreadStats member, which would
    // force a memory round trip per contact.
    std::int64_t touching = 0, film_resets = 0;
    const double retention = settings_.history_retention;
    for (std::size_t k = c0; k < c1; ++k) {
      PairContact<History>& c = contacts_[k];
      const std::int32_t i = c.i, j = c.j;
      const Vec3 d = p_.position[i] - p_.position[j];
      const double ri = p_.radius[i], rj = p_.radius[j];
      const double reach = ri + rj - c.reference_overlap;
      const double dist2 = norm2(d);
      if (dist2 >= reach * reach) {
        // Open contact: no force. Within the retention distance the law keeps what survives an
        // opening; beyond it the history starts afresh at the next touch. (Open contacts without
        // a history cost no memory writes.)
        if (c.has_history) {
          const double retained = reach + retention;
          release_open_contact(c, dist2 >= retained * retained, film_resets);
        }
        continue;
      }
      if (!c.has_history) {
        // A new contact: its draw depends on the pair's ids and the seed only.
        const auto id_i = static_cast<std::uint64_t>(p_.id[i]), id_j = static_cast<std::uint64_t>(p_.id[j]);
        c.history = fresh_history<Law>(mix64(settings_.seed ^ mix64((id_i << 32) ^ id_j)));
        c.has_history = true;
      }
      c.closed = true;
      const double dist = std::sqrt(dist2);
      // normal, r and force are not const: GCC 12 keeps a const aggregate that an inlined call
      // initialises in memory ("store to a read-only decl" stops its scalar replacement), and the
      // copies into the contact then stall on store forwarding.
      Vec3 normal = (1.0 / dist) * d;
      const double geometric_overlap = ri + rj - dist;
      // Lever arms from each centre to the contact point (middle of the overlap lens).
      const double cri = ri - 0.5 * geometric_overlap, crj = rj - 0.5 * geometric_overlap;
      ContactGeometry g;
      g.normal = normal;
      g.overlap = reach - dist;
      g.relative_velocity = p_.velocity[i] - p_.velocity[j] -
                            cross(cri * p_.angular_velocity[i] + crj * p_.angular_velocity[j], normal);
      if (settings_.affine_flow) g.relative_velocity += affine_difference(d);
      g.radius_i = ri;
      g.radius_j = rj;
      g.effective_mass = p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
      g.dt = dt;
      ContactResult<History> r = Law::evaluate(particle_params_, g, c.history);
      c.history = r.history;
      Vec3 force = r.normal_force * normal + r.tangential_force;
      c.force = force;
      c.stiffness = r.normal_stiffness;
      f[i] += force;
      f[j] -= force;
      const Vec3 arm_torque = cross(normal, r.tangential_force);
      tq[i] -= cri * arm_torque;
      tq[j] -= crj * arm_torque;
      ++touching;
    }
    stats.touching_pairs = touching;
    stats.film_resets += film_resets;
  }

  // The pair loop for a law with evaluate_block (has_block_evaluation): the work of
  // compute_contact_forces, in blocks of contacts.
  void compute_contact_forces_in_blocks(int t, ForceSink sink, ThreadStats& stats) {
    const auto [c0, c1] = slice(contacts_.size(), t);
    Vec3* f = sink.force;
    Vec3* tq = sink.torque;
    PairTally tally;  // local, as in compute_contact_forces
    // Blocks of contacts: the geometry of a block, the law on the whole block (so that the law
    // can overlap the long dependent chains of many contacts, SscmLaw::evaluate_block), then the
    // forces, in contact order. Each contact gets the operations of compute_contact_forces, in
    // the same order: the results are bitwise the same (B1-SSCM, cases/bench/b1/README.md).
    constexpr std::size_t block = Law::block_size;
    std::array<ContactGeometry, block> geometry;
    std::array<const History*, block> history;
    std::array<ContactResult<History>, block> result;
    std::array<PairContact<History>*, block> contact;
    std::array<LeverArms, block> arms;
    for (std::size_t k0 = c0; k0 < c1; k0 += block) {
      const std::size_t k1 = std::min(c1, k0 + block);
      // The touching contacts first, then their geometry: the open/closed test's branch then
      // stays out of the loop with the square root and the division, whose chains overlap.
      std::size_t n = 0;
      std::array<Vec3, block> centre_offset;
      std::array<double, block> centre_distance2;
      for (std::size_t k = k0; k < k1; ++k) {
        PairContact<History>& c = contacts_[k];
        if (!pair_touches(c, centre_offset[n], centre_distance2[n], tally)) continue;
        contact[n++] = &c;
      }
      // Two contacts' square roots and divisions at once (double2.hpp: the same IEEE operations
      // as the scalar path). An odd last one is paired with a dummy.
      if (n % 2 == 1) centre_distance2[n] = 1.0;
      for (std::size_t m = 0; m < n; m += 2) {
        const Double2 dist = sqrt2(Double2{centre_distance2[m], centre_distance2[m + 1]});
        const Double2 inverse_dist = 1.0 / dist;
        pair_geometry(*contact[m], centre_offset[m], dist[0], inverse_dist[0], geometry[m], arms[m]);
        if (m + 1 < n)
          pair_geometry(*contact[m + 1], centre_offset[m + 1], dist[1], inverse_dist[1], geometry[m + 1],
                        arms[m + 1]);
      }
      for (std::size_t m = 0; m < n; ++m) history[m] = &contact[m]->history;
      Law::evaluate_block(particle_params_, std::span(geometry.data(), n), std::span(history.data(), n),
                          std::span(result.data(), n));
      for (std::size_t m = 0; m < n; ++m)
        apply_pair_result(*contact[m], geometry[m].normal, arms[m], result[m], f, tq, tally);
    }
    stats.touching_pairs = tally.touching;
    stats.film_resets += tally.film_resets;
  }

  // An open contact (pair or wall) that has a history carries no force. Within the retention
  // distance the law keeps what survives an opening; beyond it (beyond_retention) the history
  // starts afresh at the next touch, and a film lost so is counted.
  template <class Contact>
  [[gnu::always_inline]] static void release_open_contact(Contact& c, bool beyond_retention,
                                                          std::int64_t& film_resets) {
    if (beyond_retention) {
      film_resets += carries_film<Law>(c.history);
      c.history = History{};
      c.has_history = false;
    } else if (c.closed) {
      c.history = opened_history<Law>(c.history);
    }
    c.force = Vec3{};
    c.stiffness = 0.0;
    c.closed = false;
  }

  struct PairTally {
    std::int64_t touching = 0, film_resets = 0;
  };
  struct LeverArms {
    double i = 0.0, j = 0.0;  // m, from each centre to the contact point (middle of the overlap lens)
  };

  // Whether a pair contact touches, with the centre-to-centre vector d (m) and its square (m^2).
  // When it is open, the history is kept, opened or reset as the retention distance says, and the
  // contact carries no force.
  [[gnu::always_inline]] bool pair_touches(PairContact<History>& c, Vec3& d, double& dist2,
                                           PairTally& tally) {
    d = p_.position[c.i] - p_.position[c.j];
    const double reach = p_.radius[c.i] + p_.radius[c.j] - c.reference_overlap;
    dist2 = norm2(d);
    if (dist2 < reach * reach) return true;
    // Open contact (release_open_contact; open contacts without a history cost no memory writes).
    if (c.has_history) {
      const double retained = reach + settings_.history_retention;
      release_open_contact(c, dist2 >= retained * retained, tally.film_resets);
    }
    return false;
  }

  // A touching pair contact's geometry, from pair_touches' d, its length dist = sqrt(dist2) (m) and
  // 1 / dist.
  [[gnu::always_inline]] void pair_geometry(PairContact<History>& c, const Vec3& d, double dist,
                                            double inverse_dist, ContactGeometry& g, LeverArms& arms) {
    const std::int32_t i = c.i, j = c.j;
    const double ri = p_.radius[i], rj = p_.radius[j];
    if (!c.has_history) {
      // A new contact: its draw depends on the pair's ids and the seed only.
      const auto id_i = static_cast<std::uint64_t>(p_.id[i]), id_j = static_cast<std::uint64_t>(p_.id[j]);
      c.history = fresh_history<Law>(mix64(settings_.seed ^ mix64((id_i << 32) ^ id_j)));
      c.has_history = true;
    }
    c.closed = true;
    // normal is not const: GCC 12 keeps a const aggregate that an inlined call initialises in
    // memory ("store to a read-only decl" stops its scalar replacement), and the copies into the
    // contact then stall on store forwarding.
    Vec3 normal = inverse_dist * d;
    const double geometric_overlap = ri + rj - dist;
    arms.i = ri - 0.5 * geometric_overlap;
    arms.j = rj - 0.5 * geometric_overlap;
    g.normal = normal;
    g.overlap = ri + rj - c.reference_overlap - dist;
    g.relative_velocity = p_.velocity[i] - p_.velocity[j] -
                          cross(arms.i * p_.angular_velocity[i] + arms.j * p_.angular_velocity[j], normal);
    if (settings_.affine_flow) g.relative_velocity += affine_difference(d);  // d: pair_touches' x_i - x_j
    g.radius_i = ri;
    g.radius_j = rj;
    // A division the SSCM law does not need: in the one-contact loop the inlined law lets the
    // compiler drop it, in the block loop it would be stored (B1-SSCM: 1.06x without it).
    if constexpr (reads_effective_mass<Law>)
      g.effective_mass = p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]);
    g.dt = settings_.time_step;
  }

  // The law's result into the contact, the forces and torques on both particles, and the tallies.
  [[gnu::always_inline]] static void apply_pair_result(PairContact<History>& c, const Vec3& normal,
                                                       const LeverArms& arms, const ContactResult<History>& r,
                                                       Vec3* f, Vec3* tq, PairTally& tally) {
    const std::int32_t i = c.i, j = c.j;
    c.history = r.history;
    Vec3 force = r.normal_force * normal + r.tangential_force;  // not const: see pair_geometry
    c.force = force;
    c.stiffness = r.normal_stiffness;
    f[i] += force;
    f[j] -= force;
    const Vec3 arm_torque = cross(normal, r.tangential_force);
    tq[i] -= arms.i * arm_torque;
    tq[j] -= arms.j * arm_torque;
    ++tally.touching;
  }

  // Sum of |F| over the contacts that touched at the last evaluation, bitwise the sum the force
  // pass would take (it is left out of the pass: the square root per contact costs a step about
  // 5 % of B1): per slice, its pair contacts in order, then its particles' wall contacts wall by
  // wall; the slices' sums in slice order.
  double sum_contact_forces() const {
    double total = 0.0;
    for (int t = 0; t < settings_.threads; ++t) {
      const auto [c0, c1] = slice(contacts_.size(), t);
      const auto [a0, a1] = slice(p_.size(), t);
      double sum = 0.0;
      for (std::size_t k = c0; k < c1; ++k)
        if (contacts_[k].closed) sum += norm(contacts_[k].force);
      for (const auto& list : wall_contacts_)
        for (auto it = first_wall_contact(list, a0); it != list.end() && static_cast<std::size_t>(it->i) < a1;
             ++it)
          if (it->closed) sum += norm(it->force);
      total += sum;
    }
    return total;
  }

  Vec3 wall_normal(int w) const {
    Vec3 n{};
    n[w / 2] = (w % 2 == 0) ? 1.0 : -1.0;
    return n;
  }
  // Distance from the centre of particle a to wall w (positive inside the box), m.
  double wall_gap(int w, std::int32_t a) const {
    const int axis = w / 2;
    return w % 2 == 0 ? p_.position[a][axis] - box_.lo[axis] : box_.hi[axis] - p_.position[a][axis];
  }

  // Sphere-wall contacts: the wall is the partner (normal along the inward wall normal, the wall
  // velocity enters the relative velocity). Each thread takes the contacts of its own particles
  // [a0, a1) (lists are sorted by particle) and adds to the particle arrays directly.
  void apply_walls(std::size_t a0, std::size_t a1, ThreadStats& stats) {
    const double dt = settings_.time_step;
    for (int w = 0; w < 6; ++w) {
      const Vec3 n = wall_normal(w);
      const Vec3 wall_v = wall_velocity_[w] * n;  // inward speed along the inward normal
      double wall_force = 0.0, wall_k = 0.0;
      auto& list = wall_contacts_[w];
      for (auto it = first_wall_contact(list, a0); it != list.end() && static_cast<std::size_t>(it->i) < a1;
           ++it) {
        WallContact<History>& c = *it;
        const std::int32_t a = c.i;
        const double gap = wall_gap(w, a);
        const double overlap = p_.radius[a] - gap - c.reference_overlap;
        if (overlap <= 0.0) {
          if (c.has_history)  // as for pairs (compute_contact_forces)
            release_open_contact(c, -overlap >= settings_.history_retention, stats.film_resets);
          continue;
        }
        c.closed = true;
        c.has_history = true;
        const double cr = p_.radius[a] - 0.5 * (p_.radius[a] - gap);
        ContactGeometry g;
        g.normal = n;
        g.overlap = overlap;
        g.relative_velocity = p_.velocity[a] - wall_v - cross(cr * p_.angular_velocity[a], n);
        if (settings_.affine_flow) g.relative_velocity += affine_velocity(p_.position[a]);
        g.radius_i = p_.radius[a];
        g.radius_j = 0.0;
        g.effective_mass = p_.mass[a];
        g.dt = dt;
        ContactResult<History> r = Law::evaluate(wall_params_, g, c.history);  // not const: see the pair loop
        c.history = r.history;
        Vec3 force = r.normal_force * n + r.tangential_force;
        c.force = force;
        c.stiffness = r.normal_stiffness;
        p_.force[a] += force;
        p_.torque[a] -= cr * cross(n, r.tangential_force);
        wall_force += r.normal_force;
        wall_k += r.normal_stiffness;
        ++stats.touching_walls;
      }
      stats.wall_force[w] = wall_force;
      stats.wall_stiffness[w] = wall_k;
    }
  }

  void apply_body_forces(std::size_t a0, std::size_t a1) {
    const Vec3 g = settings_.gravity;
    if (g.x == 0.0 && g.y == 0.0 && g.z == 0.0) return;
    for (std::size_t a = a0; a < a1; ++a) p_.force[a] += p_.mass[a] * g;
  }

  // PFC local damping: each force (torque) component reduced by alpha |F_k| against the
  // velocity's sign. The unbalanced force is recorded before damping.
  void apply_local_damping(std::size_t a0, std::size_t a1, ThreadStats& stats) {
    const double alpha = settings_.local_damping;
    double unbalanced = 0.0;
    for (std::size_t a = a0; a < a1; ++a) {
      Vec3& f = p_.force[a];
      unbalanced += norm(f);
      if (alpha > 0.0) {
        Vec3& tq = p_.torque[a];
        const Vec3& v = p_.velocity[a];
        const Vec3& w = p_.angular_velocity[a];
        for (int k = 0; k < 3; ++k) {
          f[k] -= alpha * std::abs(f[k]) * sign(v[k]);
          tq[k] -= alpha * std::abs(tq[k]) * sign(w[k]);
        }
      }
    }
    stats.unbalanced_force_sum = unbalanced;
  }

  void kick() {
    const double half = 0.5 * settings_.time_step;
    const std::size_t n = p_.size();
#pragma omp parallel for num_threads(governor_.workers()) schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      p_.velocity[a] += (half * p_.inv_mass[a]) * p_.force[a];
      p_.angular_velocity[a] += (half * p_.inv_inertia[a]) * p_.torque[a];
    }
  }

  // Stress servo (PFC): moving a wall by dx changes its force by about K dx, K the summed
  // contact stiffness on it, so v = alpha A (sigma_target - sigma) / (K dt) removes the fraction
  // alpha of the stress error per step; |v| is capped at max_velocity (also when K = 0).
  void update_servos() {
    for (int axis = 0; axis < 3; ++axis) {
      const AxisControl& c = control_[axis];
      if (c.mode != WallControl::stress) continue;
      for (int side = 0; side < 2; ++side) {
        const int w = wall_index(axis, side);
        const double error = c.target_stress - wall_stress(w);
        const double k = wall_stiffness_[w];
        double v = k > 0.0 ? c.servo_relaxation * box_.area(axis) * error / (k * settings_.time_step)
                           : (error > 0.0 ? c.max_velocity : -c.max_velocity);
        v = std::clamp(v, -c.max_velocity, c.max_velocity);
        wall_velocity_[w] = v;
      }
    }
  }

  static double sign(double x) { return (x > 0.0) - (x < 0.0); }

  Particles p_;
  Box box_;
  Params particle_params_;
  Params wall_params_;
  EngineSettings settings_;
  std::array<AxisControl, 3> control_{};
  std::array<double, 6> wall_velocity_{};
  struct AffineFlow {
    std::array<double, 3> rate{}, lo_speed{}, lo{};  // 1/s, m/s, m: set_affine_flow_rates
  } affine_;
  std::array<double, 6> wall_force_{};
  std::array<double, 6> wall_stiffness_{};

  std::vector<PairContact<History>> contacts_;
  std::array<std::vector<WallContact<History>>, 6> wall_contacts_;
  std::vector<Vec3> position_at_build_;
  Box box_at_build_{};
  double max_displacement_ = 0.0;
  std::int64_t neighbour_builds_ = 0;
  std::int64_t film_resets_ = 0;

  WorkerGovernor governor_;
  std::vector<std::vector<Vec3>> force_buffer_, torque_buffer_;
  std::vector<ThreadStats> thread_stats_;
  std::vector<Span> touched_span_;
  std::int64_t spans_build_ = -1;
  std::int64_t touching_pairs_ = 0, touching_walls_ = 0;
  double unbalanced_force_sum_ = 0.0;
  std::int64_t force_evaluations_ = 0;              // compute_forces calls, for the lazy sum
  mutable std::int64_t force_sum_evaluation_ = -1;  // the evaluation force_sum_ belongs to
  mutable double force_sum_ = 0.0;

  double time_ = 0.0;
  std::int64_t steps_ = 0;
};

}  // namespace dem
