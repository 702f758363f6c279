// What a `sscm-rve run` case file describes, as validated SI values: the sample, the SSCM
// parameters (Table 1 units in the file, converted once), the numerics of quasi-static control,
// and the loading protocol. Parsed and checked by parse_run_case (dem/config/run_case.cpp); the
// RVE and the protocols assume valid input.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dem/contact/sscm.hpp"
#include "dem/packing/sample_spec.hpp"
#include "dem/rve/parameters.hpp"

namespace dem::rve {

// Defaults, and the ranges the case reader checks, are those of dem/rve/parameters.hpp.
struct Numerics {
  double time_step_safety =
      parameter::time_step_safety.default_value;  // dt = safety * critical estimate, (0, 1]
  std::optional<double> time_step;  // s, fixed time step instead (checked against the critical one)
  double density_scaling =
      parameter::density_scaling.default_value;  // >= 1, masses multiplied (statics unchanged)
  double mass_scaling_max =
      parameter::mass_scaling_max.default_value;                  // >= 1, per-grain mass factor (1: none)
  double local_damping = parameter::local_damping.default_value;  // PFC local damping, [0, 1)
  double strain_rate =
      parameter::strain_rate_per_s.default_value;  // 1/s, largest wall strain rate while loading
  bool auto_rate = true;                           // lower the rate so that I <= 0.8 max_inertial_number
                                                   // at the current mean stress (floor 0.5 MPa); false:
                                                   // always strain_rate, and I is only checked
  double max_inertial_number = parameter::max_inertial_number.default_value;  // quasi-static threshold (> 0)
  // Pa: the mean stress the auto_rate rule assumes when the sample carries less
  double auto_rate_stress_floor = parameter::auto_rate_stress_floor_MPa.default_value * 1e6;
  // mean |net force| / mean |contact force|, in (0, 1)
  double equilibrium_unbalanced_ratio = parameter::equilibrium_unbalanced_ratio.default_value;
  // |sigma - target| / target on stress-controlled axes, in (0, 1)
  double equilibrium_stress_tolerance = parameter::equilibrium_stress_tolerance.default_value;
  std::int64_t max_steps_per_stage = static_cast<std::int64_t>(parameter::max_steps_per_stage.default_value);
  // removed grains / initial grains that stops the run, (0, 1]
  double breakdown_removed_fraction = parameter::breakdown_removed_fraction.default_value;
  // Quasi-static removal: after a control check at which grains were removed, the
  // strain-controlled walls stop (stress servos go on) until the state is an equilibrium again
  // (unbalanced-force ratio and stress tolerance as above), then loading resumes. false: loading
  // goes on through each removal at the wall speed (the default).
  bool hold_after_removal = false;
  // Affine background flow (EngineSettings::affine_flow): every grain also moves with the
  // homogeneous strain of the walls, so that the sample strains as a whole from the first step.
  // false in a bare Numerics and for targets, hydrostatic cycles and triaxial tests (their lab
  // cases are measured without it); true for uniaxial depletion (default_affine_flow).
  bool affine_flow = false;
  // Strain-controlled walls start from rest and stop on their target on a trapezoidal velocity
  // profile: they accelerate to their speed over this many time steps and brake over as many
  // (Rve::drive). 0: full speed at once, stopped on the target (an impulse at both ends).
  std::int64_t wall_ramp_steps = static_cast<std::int64_t>(parameter::wall_ramp_steps.default_value);
  double skin_fraction = parameter::skin_fraction.default_value;  // Verlet skin / r_min
  int threads = static_cast<int>(parameter::threads.default_value);
  // steps between curve samples, and between crack checks
  std::int64_t output_every = static_cast<std::int64_t>(parameter::output_every_steps.default_value);
  std::int64_t failure_check_every =
      static_cast<std::int64_t>(parameter::failure_check_every_steps.default_value);
};

/// The [numerics] table (dem/common/parameter.hpp, Field): the case reader (run_case.cpp), the
/// RVE point's settings (coupling/rve_fmu/point_fields.hpp) and cases/KEYS.md read it. Table
/// order is the order the reader checks ranges in.
inline constexpr Field<Numerics> kNumericsFields[] = {
    {&parameter::time_step_safety, &Numerics::time_step_safety},
    {&parameter::time_step_s, &Numerics::time_step},
    {&parameter::density_scaling, &Numerics::density_scaling},
    {&parameter::mass_scaling_max, &Numerics::mass_scaling_max},
    {&parameter::local_damping, &Numerics::local_damping},
    {&parameter::strain_rate_per_s, &Numerics::strain_rate},
    {&parameter::max_inertial_number, &Numerics::max_inertial_number},
    {&parameter::auto_rate_stress_floor_MPa, &Numerics::auto_rate_stress_floor, 1e6},
    {&parameter::equilibrium_unbalanced_ratio, &Numerics::equilibrium_unbalanced_ratio},
    {&parameter::equilibrium_stress_tolerance, &Numerics::equilibrium_stress_tolerance},
    {&parameter::max_steps_per_stage, &Numerics::max_steps_per_stage},
    {&parameter::breakdown_removed_fraction, &Numerics::breakdown_removed_fraction},
    {&parameter::hold_after_removal, &Numerics::hold_after_removal},
    {&parameter::affine_flow, &Numerics::affine_flow},
    {&parameter::wall_ramp_steps, &Numerics::wall_ramp_steps},
    {&parameter::skin_fraction, &Numerics::skin_fraction},
    {&parameter::threads, &Numerics::threads},
    {&parameter::output_every_steps, &Numerics::output_every},
    {&parameter::failure_check_every_steps, &Numerics::failure_check_every},
};

enum class ProtocolType { hydrostatic_cycles, triaxial, uniaxial_depletion, targets };

/// The max_inertial_number a case gets when its [numerics] does not set one. The loading rate is
/// the one numerical setting whose cheapest safe value depends on what the protocol measures
/// (cases/study/rve, three seeds, 21.5 % sample):
///  - compaction (uniaxial depletion; hydrostatic and general paths alike): 3e-4 is 1.65 % from
///    I_max = 1e-4 (Numerics::max_inertial_number);
///  - peak strength (triaxial): under the 10 /s cap, 3e-4 loads as fast as 1e-3 does at
///    P_c = 20 MPa. Its peak is 3.0 % above the run with unscaled masses (density scaling 1,
///    which is 10x slower in inertial number). With I_max = 1e-4 it is 1.1 % above.
inline double default_max_inertial_number(ProtocolType type) {
  return type == ProtocolType::triaxial ? 1e-4 : Numerics{}.max_inertial_number;
}

/// One axis of a `targets` stage: stress-servoed, strain-controlled, or fixed walls.
struct AxisTarget {
  enum class Kind { stress, strain, fixed } kind = Kind::fixed;
  double value = 0.0;  // Pa (stress) or engineering strain, compressive positive (strain)
};

struct TargetStage {
  AxisTarget axis[3];
};

struct Protocol {
  ProtocolType type = ProtocolType::uniaxial_depletion;
  // hydrostatic_cycles: load to each peak from `start`, unload to `unload_to` (Pa)
  double start = 5e6;
  std::vector<double> peaks;  // Pa, increasing
  double unload_to = 5e6;
  // triaxial (axis z is the axial direction)
  double confining = 20e6;  // Pa
  enum class Stop { past_peak, strain, stress } stop = Stop::past_peak;
  double max_axial_strain = 0.05;    // stop (strain) or safety limit
  double stop_differential = 0.0;    // Pa, for Stop::stress
  double peak_drop_fraction = 0.05;  // past_peak: stop once q fell this fraction below its maximum
  bool cyclic = false;
  double cycle_increment = 10e6;  // Pa of differential stress between unloadings
  double cycle_unload_to = 1e6;   // Pa of differential stress at each unloading
  // uniaxial_depletion (z axial): consolidate to (initial_axial, initial_lateral), then zero
  // lateral strain while sigma_z rises to final_axial in steps of `increment`
  double initial_axial = parameter::initial_axial_MPa.default_value * 1e6;      // Pa
  double initial_lateral = parameter::initial_lateral_MPa.default_value * 1e6;  // Pa
  double final_axial = 67e6, increment = 1e6;                                   // Pa
  // targets
  std::vector<TargetStage> stages;
};

/// The affine flow a case gets when its [numerics] does not set affine_flow (cases/lab/README.md,
/// "The control of a run, and why"): on for uniaxial depletion, where it is measured (the three
/// lab samples, three seeds: with it the compaction rate does not depend on how fast the sample
/// is consolidated, and lies within 0.33 % of the study's slow reference on all nine), off
/// elsewhere.
inline bool default_affine_flow(ProtocolType type) { return type == ProtocolType::uniaxial_depletion; }

/// The auto_rate stress floor a case gets when its [numerics] does not set one. Below
/// the floor the sample counts as unloaded and the walls close its gaps at the rate the floor's
/// stress allows; that only shortens the way to the protocol's first measured state, so the floor
/// is half that state's mean stress (the start of hydrostatic cycles, P_c of a triaxial test, the
/// in-situ state of a depletion), and at most kAutoRateStressFloorCap. targets (no measured state
/// known) keep parameter::auto_rate_stress_floor_MPa's 0.5 MPa. Measured (cases/lab/README.md,
/// "What the cheaper consolidation costs"): on the three lab samples, three seeds each, the 10 MPa
/// floor takes the uniaxial-depletion consolidation from 27,000-50,000 steps to 44-47 % of them and
/// moves the compaction rate by -0.14 % to -1.23 % (sample means -0.26, -0.49, -0.56 %).
inline constexpr double kAutoRateStressFloorCap = 10e6;  // Pa
/// With the affine flow on (a uniaxial depletion by default) the wall speed does not set the
/// state the consolidation reaches, and the floor is that state's whole mean stress, not capped:
/// the walls run at the strain-rate cap until the first measured state.
inline double default_auto_rate_stress_floor(const Protocol& p, bool affine_flow = false) {
  double first_measured_mean = 0.0;  // Pa
  switch (p.type) {
    case ProtocolType::hydrostatic_cycles:
      first_measured_mean = p.start;
      break;
    case ProtocolType::triaxial:
      first_measured_mean = p.confining;
      break;
    case ProtocolType::uniaxial_depletion:
      first_measured_mean = (p.initial_axial + 2.0 * p.initial_lateral) / 3.0;
      break;
    case ProtocolType::targets:
      return parameter::auto_rate_stress_floor_MPa.default_value * 1e6;
  }
  if (affine_flow) return first_measured_mean;
  return std::min(kAutoRateStressFloorCap, 0.5 * first_measured_mean);
}

// What bounds a run: every stage of a protocol ends in an equilibrium or after
// Numerics::max_steps_per_stage time steps (a failed stage), so a run takes at most
// planned_stages x max_steps_per_stage steps. The case reader (dem/config/run_case.cpp) refuses a
// protocol that plans more than kMaxPlannedStages stages, and a case whose worst case is more than
// kMaxPlannedSteps steps, with the estimate.
inline constexpr double kMaxPlannedStages = 10000;
inline constexpr double kMaxPlannedSteps = 1e11;
/// Pa: the differential stress a cyclic triaxial test that stops past its peak or at a strain
/// counts its cycles up to (a peak above 1 GPa is beyond any sandstone).
inline constexpr double kTriaxialPeakCeiling = 1e9;

/// The differential stress (Pa) a cyclic triaxial test counts its cycles up to.
inline double triaxial_cycle_limit(const Protocol& p) {
  return p.stop == Protocol::Stop::stress ? p.stop_differential : kTriaxialPeakCeiling;
}

/// The stages `p` plans, its consolidation included (at most: a cyclic triaxial test may end
/// before its last cycle). A double, so that an absurd step size gives an absurd count rather
/// than an overflow.
inline double planned_stages(const Protocol& p) {
  switch (p.type) {
    case ProtocolType::uniaxial_depletion:
      return 1.0 + std::ceil((p.final_axial - p.initial_axial) / p.increment - 1e-9);
    case ProtocolType::hydrostatic_cycles:
      return 1.0 + 2.0 * static_cast<double>(p.peaks.size());
    case ProtocolType::triaxial:
      return p.cyclic ? 1.0 + 2.0 * std::ceil(triaxial_cycle_limit(p) / p.cycle_increment) : 2.0;
    case ProtocolType::targets:
      return static_cast<double>(p.stages.size());
  }
  return 0.0;
}

struct RunCase {
  std::filesystem::path file;  // the case file
  std::string name;            // case name (file stem)
  std::string text;            // the case file's text, copied into outputs
  packing::SampleSpec sample;
  SscmParams particle_law;  // particle-particle
  SscmParams wall_law;      // sphere-wall: elastic part of the particle law, mu = wall friction, no failure;
                            //   no clay unless [walls] clay_film = true (then the particle law's film)
  double history_retention = 0.0;    // m, an open contact keeps film and F_max while its surfaces are
                                     //   closer than this ([material] history_retention_um, default T_c;
                                     //   0: reset on opening; <= the skin)
  bool correlated_material = false;  // parameters came from the porosity correlations
  Numerics numerics;
  Protocol protocol;
};

}  // namespace dem::rve
