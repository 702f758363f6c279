// The representative volume: a digital sample of Slochteren sandstone with SSCM contacts between
// six walls, under servo control, with grain failure and removal (Mehranpour et al. 2021,
// sections 2-3). The RVE knows nothing of FMI or PETSc: coupling/ and reservoir/ drive it.
//
// Quasi-static control. drive() moves each wall pair toward its target (a stress, by PFC's servo;
// a strain, at the case's strain rate; or held fixed) and stops when the state is an
// equilibrium: every stress-controlled axis within `equilibrium_stress_tolerance` of its target,
// every strain-controlled axis at its target, and the unbalanced-force ratio (mean |net force| /
// mean |contact force|) below `equilibrium_unbalanced_ratio`. While it runs it checks:
// - the inertial number I = eps_rate d_mean sqrt(rho / p) (rho including density scaling but not
//   the per-grain mass scaling, p the mean stress, checked once p > 1 MPa) stays below
//   `max_inertial_number`, else not_quasi_static;
// - the time step stays below the critical one (elastic contact stiffness, Gershgorin bound),
//   else unstable_time_step (fixed dt) — or dt follows safety * critical (default), where the
//   grains with the shortest critical steps move with their mass scaled by up to
//   `mass_scaling_max` (the critical step then sqrt of that longer; Rve::scale_masses);
// - removed grains stay below `breakdown_removed_fraction`, else breakdown;
// - an equilibrium is reached within `max_steps_per_stage`, else no_equilibrium.
// With `affine_flow` (the default of a uniaxial depletion) the grains also move with the walls'
// homogeneous strain (dem/core/engine.hpp), so the whole sample strains as the walls move instead
// of a layer next to them first; the wall-speed rule and the checks above are the same.
// With `hold_after_removal`, a removal stops the strain-controlled walls until the state is an
// equilibrium again (a removal hold, at most `max_steps_per_stage` steps, else no_equilibrium);
// the stress servos go on meanwhile. Hold steps do not count against the stage's step limit.
// Every equilibrium (end of a stage or of a hold) is recorded in the curves (flag 1) and its
// largest |sigma - target| over the stress-controlled axes is kept (largest_stress_error()).
// Grain failure (eq. 6): a contact whose crack in the indented grain reaches that grain's radius
// is a critical crack; a grain with two critical cracks fails and is removed with its contacts.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dem/contact/sscm.hpp"
#include "dem/core/engine.hpp"
#include "dem/io/series.hpp"
#include "dem/packing/generator.hpp"
#include "dem/rve/run_spec.hpp"

namespace dem::rve {

enum class Status { ok, not_quasi_static, breakdown, unstable_time_step, no_equilibrium };
const char* to_string(Status s);

struct FailedGrain {
  std::int64_t id = 0;
  double radius = 0.0;        // m
  Vec3 position;              // m, at failure
  Vec3 crack_a, crack_b;      // unit vectors from the grain centre to the two critical contacts
  double time = 0.0;          // s
  double axial_strain = 0.0;  // eps_z at failure
};

/// The measured state of the sample. Stresses in Pa, compressive positive; strains engineering,
/// shortening positive, relative to the generated (force-free) sample.
struct RveState {
  double time = 0.0;
  std::int64_t steps = 0;
  std::array<double, 3> stress{};  // mean of each wall pair, Pa
  std::array<double, 3> strain{};
  double volumetric_strain = 0.0;    // (V0 - V) / V0
  double mean_stress = 0.0;          // Pa
  double differential_stress = 0.0;  // sigma_z - (sigma_x + sigma_y)/2, Pa
  double porosity = 0.0;             // 1 - sum V_grain / V_box
  double coordination = 0.0;         // (2 pair contacts + wall contacts) / grains
  double unbalanced_force_ratio = 0.0;
  double inertial_number = 0.0;
  std::int64_t broken_grains = 0;
  std::int64_t grains = 0;
  std::int64_t pair_contacts = 0;
  double time_step = 0.0;        // s
  std::int64_t film_resets = 0;  // contacts whose compacted clay film was erased (Engine::film_resets)
};

class Rve {
 public:
  using SscmEngine = Engine<SscmLaw>;
  /// Returns true to end a drive early (checked at every control check).
  using StopFn = std::function<bool(const RveState&)>;
  using ProgressFn = std::function<void(const RveState&)>;

  /// Strain within which a strain-controlled axis is at its target (relative to max(1, |target|)
  /// on arrival): the round-off of the landing step, far below any strain a case asks for.
  static constexpr double kLandingTolerance = 1e-12;
  /// Whether a strain is on its target within kLandingTolerance.
  static bool strain_on_target(double strain, double target) {
    return std::abs(strain - target) <= kLandingTolerance * std::max(1.0, std::abs(target));
  }
  /// Whether every strain-controlled axis of `t` is on its target in `s` (strain_on_target).
  static bool strain_axes_on_target(const TargetStage& t, const RveState& s);

  /// Generates the sample of `rc` (seeded), sets the reference gaps (force-free start).
  explicit Rve(const RunCase& rc);

  /// Drives the walls toward `targets` until equilibrium, a stop request or a failure status.
  /// `stage` names the stage in the curves. Returns the status (ok for equilibrium or stop).
  Status drive(const TargetStage& targets, const std::string& stage, const StopFn& stop = {});

  RveState state() const;
  const io::Series& curves() const { return curves_; }
  const std::vector<std::string>& stage_names() const { return stage_names_; }
  const std::vector<FailedGrain>& failed_grains() const { return failed_; }
  std::int64_t particle_steps() const { return particle_steps_; }
  std::int64_t initial_grains() const { return initial_grains_; }
  /// Grains holding exactly one critical crack now (one more fails them; eq. 6).
  std::int64_t grains_with_one_critical_crack() const;
  /// Grains that move with a scaled mass now (Numerics::mass_scaling_max).
  std::int64_t mass_scaled_grains() const;
  /// Largest |sigma_k - target_k| over the stress-controlled axes of every equilibrium reached so
  /// far (ends of stages and of removal holds), Pa; and the same relative to |target_k|.
  double largest_stress_error() const { return largest_stress_error_; }
  double largest_relative_stress_error() const { return largest_relative_stress_error_; }
  /// Removal holds (hold_after_removal) so far, and the steps spent in them.
  std::int64_t removal_holds() const { return removal_holds_; }
  std::int64_t removal_hold_steps() const { return removal_hold_steps_; }
  const RunCase& run_case() const { return rc_; }
  const SscmEngine& engine() const { return *engine_; }
  void set_progress(ProgressFn f) { progress_ = std::move(f); }
  /// Appends the current state to the curves (equilibrium flag 1 when called after drive()):
  /// one value per column of the curve table (rve.cpp, kCurveColumns: step, time_s, stage,
  /// sigma_x/y/z_MPa, mean_stress_MPa, differential_stress_MPa, eps_x/y/z, eps_vol, porosity,
  /// coordination, unbalanced_force_ratio, inertial_number, broken_grains, pair_contacts,
  /// time_step_s, equilibrium), each with its unit in the series.
  void record(bool equilibrium);

  /// A copy continues bitwise-identically to the RVE it copies (the material point's rollback to
  /// its committed state); assignment reuses the engine's buffers.
  Rve(const Rve& other);
  Rve& operator=(const Rve& other);

  /// Empties the curves and the stage names (the records of what was driven so far): a material
  /// point's sample keeps no history of its trials. Nothing drive() or state() reads.
  void clear_records();

  /// Whether a checkpoint carries the records (curves, stage names): a lab run's outputs do, a
  /// material point's state does not (it then has the same size at every step).
  enum class Records { kept, dropped };
  /// Checkpoint: everything drive() and state() depend on (the engine with its contact
  /// histories, removed grains and crack records, strain references, counters), and with
  /// Records::kept the curves and stage names. Fields in order, no pointers, sealed with a
  /// checksum (dem/common/binary.hpp, tag "SCSMRVE4"): restorable in another process.
  std::vector<std::byte> save_state(Records records = Records::kept) const;
  /// The RVE of save_state() bytes for the case `rc` (no sample is generated). Throws
  /// std::runtime_error with a one-line reason for damaged bytes (checksum), an older format, a
  /// truncated or foreign stream, or one written with other SSCM parameters. Continues
  /// bitwise-identically to the RVE that wrote it.
  static std::unique_ptr<Rve> restore(const RunCase& rc, std::span<const std::byte> bytes);

 private:
  struct FromCheckpoint {};
  Rve(const RunCase& rc, FromCheckpoint) : rc_(rc) {}
  double critical_time_step() const;
  std::vector<double> contact_stiffness_sums() const;
  void scale_masses(const std::vector<double>& k);  // Numerics::mass_scaling_max
  void unscale_masses();                            // every grain with its own mass
  void adapt_time_step(Status& status);
  void check_failures();
  double strain_rate_now() const;

  // The stages of drive() (rve.cpp), on the state of one drive (its targets, per-axis progress,
  // step counters and outcome).
  struct Drive;
  enum class Next { go_on, end };  // what a control check decides
  void set_axis_controls(Drive& d);
  bool fixed_time_step_too_large() const;
  void apply_rate(Drive& d, double mean_stress);
  std::int64_t land_strain_axes(Drive& d);
  void run_block(Drive& d, std::int64_t steps);
  void stop_arrived_axes(Drive& d);
  Next control_check(Drive& d, const StopFn& stop);
  void start_removal_hold(Drive& d);
  Next removal_hold_check(Drive& d, const RveState& s);
  Next equilibrium_test(Drive& d, const RveState& s);
  bool balanced(const Drive& d, const RveState& s) const;
  /// Engineering strain of axis k from the wall positions, shortening positive.
  double strain(int k) const { return (length0_[k] - engine_->box().length(k)) / length0_[k]; }

  RunCase rc_;
  std::unique_ptr<SscmEngine> engine_;
  std::array<double, 3> length0_{};
  double volume0_ = 0.0;
  double mean_diameter_ = 0.0;
  double density_ = 0.0;
  std::int64_t initial_grains_ = 0;
  std::int64_t particle_steps_ = 0;
  io::Series curves_;
  std::vector<std::string> stage_names_;
  int stage_index_ = -1;
  std::vector<FailedGrain> failed_;
  // Critical cracks per grain id: (partner id, direction from the grain centre to the contact).
  std::map<std::int64_t, std::vector<std::pair<std::int64_t, Vec3>>> critical_cracks_;
  ProgressFn progress_;
  std::int64_t steps_since_progress_ = 0;  // against kProgressEvery (rve.cpp); not in checkpoints
  // The last state with finite values: what state() reports once the integration has blown up
  // (a fixed time step above the critical one), so no output ever carries NaN or garbage.
  RveState last_good_{};
  bool blown_up_ = false;
  double initial_critical_estimate_ = 0.0;      // s, linear-branch bound for 12 contacts
  double largest_stress_error_ = 0.0;           // Pa, see largest_stress_error()
  double largest_relative_stress_error_ = 0.0;  // fraction of the target
  std::int64_t removal_holds_ = 0;
  std::int64_t removal_hold_steps_ = 0;
  /// Keeps the largest |sigma - target| of the equilibrium state `s` under `targets`.
  void note_equilibrium(const TargetStage& targets, const RveState& s);
  RveState measure() const;
};

}  // namespace dem::rve
