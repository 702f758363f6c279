// The digital sample as a strain-driven material point, in SI units: what the column steps in
// process (through the MaterialPoint interface, coupling/material_point.hpp) and what the sscm_rve
// FMU steps, with no FMI in it (the value-reference mapping and the MPa of the FMU's variables are
// rve_fmu.cpp). Built from a default case
// (default_case.toml) whose values the settings override; consolidated once to the in-situ
// effective stresses (sigma_v0 axial on z, sigma_h0 on x and y), optionally conditioned by a
// uniaxial shortening (parameter::condition_strain: after a consolidation without the affine flow,
// the contacts the stress servo left a little below their largest force back on their loading
// curve, so that the first step does not read a stiff reload), then driven by total strain
// targets measured from that in-situ state.
//
// Consolidation is the expensive part (minutes), so the consolidated state is cached (one file
// per key, dem/rve/consolidation_cache.hpp: a sealed blob holding the key text, the complete case
// text with the code version and the probe settings, and the state; the file name is the key's
// hash) and reused when the same sample is asked for again. It holds the in-situ state (after the
// conditioning, if any). The cache folder
// is $SSCM_RVE_CACHE_DIR, else $XDG_CACHE_HOME/sscm/rve_fmu, else ~/.cache/sscm/rve_fmu.
//
// Trials and commits (the column): the point keeps two samples, the committed one and the live
// one. A trial runs on the live sample; when the live sample is not the committed one (another
// trial ran since the commit) it is first assigned the committed sample, a copy in memory that
// continues bitwise as the committed sample would (dem::rve::Rve's copy). A commit copies the live
// sample into the committed one, so the next step's first trial continues from the live sample
// without any copy. The samples keep no curve records (Rve::clear_records after every drive), so
// a state has the same size at every step.
//
// The stresses a point reports carry the resolution of the FMU's MPa variables (the FMU publishes
// sigma x 1e-6, its master reads that x 1e6), and the secant is taken from stresses at that
// resolution: the in-process point and the FMU path give the same bits (tests/coupling/points),
// and a column whose trials all start from the committed state ([solver] continue_trials =
// false) gives the FMU path's results. A continued trial (can_continue, coupling/material_point.hpp)
// drives the live sample on from the trial before; its secant is taken from the committed state.
//
// Tangent: after consolidation a probe step (axial strain +1e-4 under the chosen lateral
// condition, then rolled back exactly) gives an initial secant d sigma_zz / d eps_zz; after every
// step the secant of that step replaces it (when the step changed eps_zz by more than 1e-9).
//
// Control: the consolidation and the probe use the case's numerics (affine_flow,
// max_inertial_number, strain_rate_per_s, equilibrium_unbalanced_ratio, and
// equilibrium_stress_tolerance for the in-situ stresses; the point's defaults of the first three
// are its own, parameter namespace); the conditioning and the strain steps use their own, tighter
// (step_max_inertial_number, step_strain_rate_per_s, step_equilibrium_unbalanced_ratio,
// wall_ramp_steps, step_affine_flow), which the cache key does not include.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coupling/material_point.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/packing/parameters.hpp"
#include "dem/rve/parameters.hpp"
#include "dem/rve/rve.hpp"

namespace sscm::rve_fmu {

/// The point's own parameters (the rest are the case's: dem/packing/parameters.hpp,
/// dem/rve/parameters.hpp, dem/contact/sscm_parameters.hpp). Ranges: those of the case numerics
/// they stand in for. The settings table (point_fields.hpp) lists them with the rest.
namespace parameter {
// The time step over the critical estimate, sqrt(2 m / K) per grain with K its summed contact
// stiffness (shear and rotation included): that estimate is already the Gershgorin bound of the
// grains' coupled vibrations, so the point takes 0.7 of it, where the lab cases keep 0.35. On
// 0.6-size samples at 13.5, 21.5 and 26.4 % porosity the tangent over a 3e-3 depletion path moves
// by at most 0.16 % (the sample draw's scatter is 0.2-0.7 %) for 1.6x fewer time steps per strain step
// and 2x fewer per consolidation (cases/study/point/time_step.csv).
inline constexpr dem::Parameter time_step_safety{dem::rve::parameter::time_step_safety.name, "1", 0.7,
                                                 dem::rve::parameter::time_step_safety.range,
                                                 dem::rve::parameter::time_step_safety.description};
// The consolidation (and the probe after it) runs with the affine background flow: every grain
// follows the walls' homogeneous strain, so the whole sample compacts at once, and the stress
// servos approach their targets from below (with the flow a wall's response is nearer the
// sample's than the wall contacts' stiffness the servo assumes). Without the flow the walls alone
// compact the sample from its faces, the servos overshoot and back off, and the sample leaves
// with its contacts a little below the largest force they carried (the median 0.08-0.15 % below,
// against 0.014-0.036 % with the flow; cases/study/point/first_step_contacts.csv), so that its
// first 1e-5 of strain reloads them elastically and reads stiff: on 0.6-size samples (13.5, 21.5
// and 26.4 %, seeds 1-3, 35 / 22 MPa) the secant of a 2.5e-5 step from the in-situ state is
// 1.08-1.20x that of a 1e-4 step walls-only and 0.98-1.00x with the flow
// (cases/study/point/consolidation_summary.csv). With the flow the consolidation's speed hardly
// matters: at max_inertial_number 1e-3 (strain rate up to 30 /s) it takes 2.8x fewer time steps
// than at 3e-4 (10 /s), and the tangent over a later 1e-3..2e-3 of uniaxial strain moves by
// 0.02-0.03 %; walls-only consolidations lie 0.26-0.36 % stiffer (0.47 % at full size), and move
// toward the flow's as they are slowed.
inline constexpr dem::Parameter affine_flow{
    dem::rve::parameter::affine_flow.name, "", 1.0, dem::rve::parameter::affine_flow.range,
    "true: the consolidation and the probe move every grain with the walls' homogeneous strain (the strain "
    "steps follow step_affine_flow)"};
inline constexpr dem::Parameter max_inertial_number{dem::rve::parameter::max_inertial_number.name, "1", 1e-3,
                                                    dem::rve::parameter::max_inertial_number.range,
                                                    "quasi-static threshold of the consolidation and the "
                                                    "probe (the strain steps use step_max_inertial_number)"};
inline constexpr dem::Parameter strain_rate_per_s{
    dem::rve::parameter::strain_rate_per_s.name, dem::rve::parameter::strain_rate_per_s.unit, 30.0,
    dem::rve::parameter::strain_rate_per_s.range,
    "largest wall strain rate of the consolidation and the probe (the strain steps use "
    "step_strain_rate_per_s)"};
// The strain steps' largest wall strain rate: at the in-situ mean stress of the Zeerijp column
// (26 MPa) their inertial-number limit allows 12 /s, so this cap sets their speed.
inline constexpr dem::Parameter step_strain_rate_per_s{
    "step_strain_rate_per_s", dem::rve::parameter::strain_rate_per_s.unit,
    dem::rve::parameter::strain_rate_per_s.default_value, dem::rve::parameter::strain_rate_per_s.range,
    "largest wall strain rate of the strain steps (the consolidation uses strain_rate_per_s)"};
// The in-situ state: each stress within this fraction of its target (35 kPa at 35 MPa, a
// quarter of the 0.14 MPa DSS window; the lab cases' default is 1 %).
inline constexpr dem::Parameter equilibrium_stress_tolerance{
    "equilibrium_stress_tolerance", "1", 1e-3, dem::rve::parameter::equilibrium_stress_tolerance.range,
    "relative stress error that counts as on target (the in-situ state)"};
// Strain steps (step()) run with the affine background flow (step_affine_flow), at the lab's
// consolidation speed (3e-4, up to step_strain_rate_per_s). On the full-size 21.5 % sample, a step of 2e-4
// from the in-situ state (1.5676 MPa at max_inertial_number 3e-6 without the flow, in 10 steps) comes out
// within 0.06 % with the flow at 3e-4, in 1 or 10 steps, in 1,359 time steps for one step
// (cases/study/point/README.md). Without the flow the walls alone strain the sample and a step
// must be slow: 29 % low at 3e-4 unramped, within 0.4 % at 1e-5 (7,858 time steps). Not part of
// the consolidation, so not of its cache key.
inline constexpr dem::Parameter step_max_inertial_number{
    "step_max_inertial_number", "1", 3e-4, dem::rve::parameter::max_inertial_number.range,
    "quasi-static threshold of the strain steps (the consolidation uses max_inertial_number)"};
// A step ends at an unbalanced-force ratio of 3e-5. Without the affine flow at 1e-4 the stress
// of a 0.4 sample, as a function of the step's strain, scatters by +-3 to 5 kPa about a straight
// line over +-6e-7 (a floor for Newton at the column's 1 kPa tolerance), at 1e-5 by +-0.04 kPa;
// with the flow the 0.6 sample scatters by 0.08 kPa at 3e-5 and 0.01 kPa at 1e-5. From the
// in-situ state to a strain of 1e-3 the stress comes out within 0.15-0.53 kPa (0.008 % of its
// change) of steps ending at 3e-6 and ramped over 1000 time steps, for 0.7-0.9x the time steps of
// 1e-5 (cases/study/point/step_cost.csv).
inline constexpr dem::Parameter step_equilibrium_unbalanced_ratio{
    "step_equilibrium_unbalanced_ratio", "1", 3e-5, dem::rve::parameter::equilibrium_unbalanced_ratio.range,
    "unbalanced-force ratio that ends a strain step"};
// The strain steps' walls start from rest and brake to rest over this many time steps (the
// trapezoidal profile of dem::rve::Numerics::wall_ramp_steps). A wall that starts and stops at
// full speed leaves a memory in the sample that the next step reads (the step effect): on the
// Zeerijp column's 0.6 samples (13.5 and 21.5 %), a step of 5e-6 after one of 1.1e-5 differs by
// 4.5-8.3 % from the same step after equal ones without a ramp, and by at most 0.7 % ramped over
// 1000 time steps, for 1.1-1.3x the time steps (cases/study/point/README.md, "The step effect").
// Over 500 time steps the effect stays within 0.7 % for 5-9 % fewer time steps; over 300 it grows
// to 1.7 %. Those are time steps of the lab's time_step_safety 0.35; at the point's 0.7 a time
// step is twice as long, and 500 of them give the walls the same ramp in time as 1000 did. The
// ramp is a count of time steps, so a larger sample, slower to follow its walls, needs a longer one.
// The conditioning step after the consolidation (PointSettings::condition_strain), for a
// consolidation without the affine flow (affine_flow false). Its stress servo leaves its
// equilibrium with more than half of the contacts 0.01-1 % below the largest normal force they carried (its
// approach overshoots the target and backs off: the sample is a little overconsolidated);
// below it a contact reloads elastically, without compacting its film, so the first 1e-5 of
// strain from the consolidated state reads stiff: on the 21.5 % sample, 35 / 22 MPa, a 2.5e-5
// step's tangent is 1.19x (size 0.5) and 1.20x (size 1.0) a 1e-4 step's. After a uniaxial
// shortening of 1e-5 the two agree within 0.1 % (0.5) and 1.3 % (1.0), as they do after a
// depletion path (1.000 and 1.003 after 1e-3); 5e-6 leaves 0.5 and 3.0 %, 2.5e-5 0.0 and 1.1 %.
// The shortening raises the in-situ stresses by 0.2-0.3 % (0.1 MPa at full size), above the
// in-situ tolerance of 0.1 % (cases/study/point/README.md, "The consolidation and the first
// step"). The default
// consolidation, with the flow, needs none.
inline constexpr dem::Parameter condition_strain{
    "condition_strain", "1", 0.0, dem::Interval{0.0, 1e-3, false, false},
    "uniaxial shortening after the consolidation, with the strain steps' control, whose end is the in-situ "
    "state (0: none)"};
inline constexpr dem::Parameter step_wall_ramp_steps{
    "wall_ramp_steps", "", 500.0, dem::rve::parameter::wall_ramp_steps.range,
    "time steps over which a strain step's walls accelerate from rest and brake to rest (0: none)"};
}  // namespace parameter

enum class Lateral { fixed_strain = 0, stress_servo = 1 };

struct PointSettings {
  double porosity = dem::packing::parameter::porosity.default_value;
  double d_min_um = dem::packing::parameter::d_min_um.default_value;
  double d_max_um = dem::packing::parameter::d_max_um.default_value;
  double size_factor = dem::packing::parameter::size_factor.default_value;
  std::int64_t seed = static_cast<std::int64_t>(dem::packing::parameter::seed.default_value);
  double sigma_v0_MPa = dem::rve::parameter::initial_axial_MPa.default_value;
  double sigma_h0_MPa = dem::rve::parameter::initial_lateral_MPa.default_value;
  bool correlated_material = false;    // true: every SSCM parameter from the porosity correlations
  dem::contact::PaperParams material;  // Table 1 units, as a case file's [material] gives them
  // dem::ShearForm as its number (also with correlated_material)
  std::int64_t shear_form = static_cast<std::int64_t>(dem::contact::sscm_parameter::shear_form.default_value);
  Lateral lateral = Lateral::fixed_strain;
  // Quasi-static numerics (dem::rve::Numerics defaults)
  double time_step_safety = parameter::time_step_safety.default_value,
         density_scaling = dem::rve::Numerics{}.density_scaling,
         strain_rate_per_s = parameter::strain_rate_per_s.default_value,
         max_inertial_number = parameter::max_inertial_number.default_value,
         equilibrium_unbalanced_ratio = dem::rve::Numerics{}.equilibrium_unbalanced_ratio,
         breakdown_removed_fraction = dem::rve::Numerics{}.breakdown_removed_fraction,
         mass_scaling_max = dem::rve::Numerics{}.mass_scaling_max;
  double equilibrium_stress_tolerance = parameter::equilibrium_stress_tolerance.default_value;
  double step_max_inertial_number = parameter::step_max_inertial_number.default_value;
  double step_strain_rate_per_s = parameter::step_strain_rate_per_s.default_value;
  double step_equilibrium_unbalanced_ratio = parameter::step_equilibrium_unbalanced_ratio.default_value;
  std::int64_t wall_ramp_steps = static_cast<std::int64_t>(parameter::step_wall_ramp_steps.default_value);
  // The strain steps with the affine background flow ([numerics] affine_flow, dem/core/engine.hpp):
  // every grain follows the walls' homogeneous strain, so the whole sample strains from the first
  // time step (see step_max_inertial_number). Not part of the cache key (the consolidation has
  // its own, affine_flow). With it off, give step_max_inertial_number 1e-5 or less (full size).
  bool step_affine_flow = true;
  std::int64_t threads = dem::rve::Numerics{}.threads;
  bool use_cache = true;
  // The strain of the conditioning step that ends the consolidation (RvePoint::initialize): a
  // uniaxial shortening with the strain steps' control that puts the contacts the stress servo's
  // last cycles left a little below their largest force back on their loading curve. 0: none
  // (for studies of the consolidated state itself). Part of the cache key; not a case key.
  double condition_strain = parameter::condition_strain.default_value;
  // One info line with the contact microstate after each strain step (step()); changes no result.
  bool log_microstate = false;
  // The rest of the case's [numerics] and [sample] (the defaults of dem::rve::Numerics and
  // dem/packing/parameters.hpp), save the consolidation's affine flow (parameter::affine_flow).
  double local_damping = dem::rve::Numerics{}.local_damping,
         skin_fraction = dem::rve::Numerics{}.skin_fraction;
  std::int64_t max_steps_per_stage = dem::rve::Numerics{}.max_steps_per_stage,
               output_every_steps = dem::rve::Numerics{}.output_every,
               failure_check_every_steps = dem::rve::Numerics{}.failure_check_every;
  bool hold_after_removal = dem::rve::Numerics{}.hold_after_removal;
  bool affine_flow = parameter::affine_flow.default_value != 0.0;
  double density_kg_m3 = dem::packing::parameter::density_kg_m3.default_value;
  // The lab keys with derived defaults, at their sentinels by default (point_fields.hpp): 0 s, no
  // fixed time step; 0 MPa, the protocol's stress floor; -1 um, the retention T_c_um.
  double time_step_s = 0.0, auto_rate_stress_floor_MPa = 0.0, history_retention_um = -1.0;
};

struct PointTargets {
  // Total strain from the in-situ state, (L_in_situ - L) / L_in_situ, shortening positive (x, y
  // used with fixed_strain).
  std::array<double, 3> eps{};
  std::array<double, 2> lateral_Pa{};  // sigma_xx', sigma_yy' targets (stress_servo), Pa
};

struct PointOutputs {
  std::array<double, 3> sigma_Pa{};  // effective stresses of the wall pairs, Pa
  std::array<double, 3> eps{};       // strains from the in-situ state
  double eps_vol = 0.0;              // volumetric strain from the in-situ state
  double porosity = 0.0;             // current
  std::int64_t broken_grains = 0, contacts = 0, grains = 0;
  double unbalanced_ratio = 0.0, inertial_number = 0.0;
  // d sigma_zz / d eps_zz: the secant of the last step (or of the probe), from the stresses at the
  // resolution of the FMU's MPa variables (file comment), kept as the FMU publishes it: in MPa,
  // the one value in that unit, so that both paths read the same bits. tangent_zz_Pa() in SI.
  double secant_zz_MPa = 0.0;
  double particle_steps = 0.0;  // cumulative
  std::int64_t status = 0;      // dem::rve::Status of the last drive (0 ok)
  double tangent_zz_Pa() const { return secant_zz_MPa * 1e6; }
};

/// A stress in Pa as the FMU's MPa variables carry it (x 1e-6: the FMI boundary's conversion).
inline double to_MPa(double Pa) { return Pa * 1e-6; }
/// A stress at the resolution of the FMU's MPa variables, back in Pa (what a master reads).
inline double at_fmu_resolution(double Pa) { return to_MPa(Pa) * 1e6; }

/// Logging hooks (the FMU passes its importer's logger).
struct PointLog {
  std::function<void(const std::string&)> info = [](const std::string&) {};
  std::function<void(const std::string&)> warning = [](const std::string&) {};
};

class RvePoint final : public coupling::MaterialPoint {
 public:
  /// Builds and validates the case (consolidation_case; throws dem::config::CaseError naming the
  /// setting and value). Generates nothing yet.
  RvePoint(const PointSettings& s, PointLog log = {});

  /// The column's point: lateral walls held at zero lateral strain (uniaxial strain) whatever
  /// s.lateral says, consolidated (initialize()) and committed at the in-situ state. Throws
  /// std::runtime_error with the reason when consolidation fails.
  static std::unique_ptr<RvePoint> uniaxial(PointSettings s, PointLog log = {});
  /// A uniaxial point at the committed state of checkpoint() bytes (same settings; nothing is
  /// consolidated). Throws std::runtime_error naming what is wrong with the bytes.
  static std::unique_ptr<RvePoint> from_checkpoint(PointSettings s, std::span<const std::byte> bytes,
                                                   PointLog log = {});
  std::string_view kind() const override { return "rve"; }

  /// Consolidates to the in-situ state (or loads it from the cache), measures the probe tangent
  /// and commits the in-situ state. Returns false (with reason()) when consolidation fails.
  bool initialize();
  /// Drives the live sample to the targets and equilibrates (the FMU's doStep), outside trial and
  /// commit: the committed state stays; a later trial starts from it. False with reason() when
  /// it cannot.
  bool step(const PointTargets& t);
  /// The live sample's outputs (after the last step or trial).
  const PointOutputs& outputs() const { return out_; }
  const std::string& reason() const { return reason_; }
  const dem::rve::RunCase& run_case() const { return rc_; }
  const dem::rve::Rve& rve() const { return *rve_; }
  /// The live sample, to drive directly (study tools; outputs() is not updated by such drives;
  /// the committed state stays, and a later trial starts from it).
  dem::rve::Rve& rve_for_study() {
    live_is_committed_ = false;
    live_is_trial_ = false;
    return *rve_;
  }
  /// Where the consolidated state was (or would be) cached, and the key it is stored under.
  std::filesystem::path cache_file() const;
  std::string cache_key() const;
  bool loaded_from_cache() const { return from_cache_; }

  /// The live sample's state (RVE state without curve records, in-situ reference, outputs) as a
  /// sealed blob (dem/common/binary.hpp, tag "SCSMPTN2"): the FMU's state. The same size at
  /// every step while the contact and crack lists keep theirs.
  std::vector<std::byte> save() const;
  /// Makes save() bytes the live state (the committed one stays). Throws std::runtime_error
  /// naming what is wrong: damaged bytes, an older format, another kind of blob.
  void restore(std::span<const std::byte> bytes);

 private:
  coupling::Trial run_trial(double eps, double t_end_s, double dt_s) override;
  // Quasi-static: a trial may go on from the one before (coupling/material_point.hpp).
  bool can_continue() const override { return true; }
  coupling::Trial continue_trial(double eps, double t_end_s, double dt_s) override;
  coupling::Trial trial_step(double eps);
  void accept(double eps, double t_end_s) override;
  std::vector<std::byte> save_committed() const override;
  coupling::Trial trial_of(const PointOutputs& o) const;
  std::vector<std::byte> state_bytes(const dem::rve::Rve* rve, const PointOutputs& out) const;
  void measure(double secant_MPa);
  dem::rve::TargetStage stage_for(const PointTargets& t) const;
  double rve_strain(int k, double eps_from_in_situ) const;

  PointSettings settings_;
  PointLog log_;
  dem::rve::RunCase rc_;                          // the consolidation's case
  dem::rve::RunCase step_rc_;                     // the same with the strain steps' control (step_* settings)
  std::unique_ptr<dem::rve::Rve> rve_;            // the live sample
  std::unique_ptr<dem::rve::Rve> committed_rve_;  // the committed one (trial/commit)
  std::array<double, 3> eps_in_situ_{};           // RVE strains at the in-situ state
  double volume_strain_in_situ_ = 0.0;
  double probe_tangent_MPa_ = 0.0;  // the probe's secant (PointOutputs::secant_zz_MPa)
  PointOutputs out_;                // of the live sample
  PointOutputs committed_out_;
  bool live_is_committed_ = false;  // the live sample is the committed one (bitwise)
  bool live_is_trial_ = false;      // the live sample is the end state of the last accepted trial
  std::string reason_;
  bool from_cache_ = false;
};

/// The consolidation's case: default_case.toml's box and generation numerics with the settings'
/// sample, material, numerics and in-situ state (the table of point_fields.hpp), built from the
/// values without going through case text. Throws dem::config::CaseError naming the setting.
dem::rve::RunCase consolidation_case(const PointSettings& s);

/// The default case text (default_case.toml), compiled in.
const std::string& default_case_text();

}  // namespace sscm::rve_fmu
