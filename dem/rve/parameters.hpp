// The RVE's numerical parameters (quasi-static control, dem::rve::Numerics) and the in-situ
// stresses a sample is consolidated to, defined once: each one's case-file key (and FMU variable
// name), default and the interval it must lie in. Numerics takes its defaults from here; the
// case reader ([numerics], [protocol] of dem/config/run_case.cpp), the sscm_rve FMU's variable
// table and the column's RVE points (reservoir/column_case.cpp) take keys, defaults and ranges.
//
// Defaults chosen by cases/study/rve (three seeds, 21.5 % uniaxial-depletion compaction rate):
// the cheapest values within 2 % of the most expensive setting of their family.
#pragma once
#include <limits>

#include "dem/common/parameter.hpp"

namespace dem::rve::parameter {

inline constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // no default
// [1, +inf): counts of steps, multipliers.
inline constexpr Interval kAtLeastOne{1.0, std::numeric_limits<double>::infinity(), false, true};
// A ratio that decides when a state counts as converged: 1 or more would accept any state (a
// net force on the grains as large as the forces between them, a stress error as large as the
// stress).
inline constexpr Interval kTolerance{0.0, 1.0, true, true};  // (0, 1)

/// dt = safety x min_i sqrt(2 m_i / K_i) (a Gershgorin bound, itself conservative), re-evaluated as
/// contacts stiffen; above 1 the explicit integration is no longer stable. 0.35: 0.19 % from 0.2
/// (0.5: 2.45 %).
inline constexpr Parameter time_step_safety{
    "time_step_safety", "1", 0.35, {0.0, 1.0, true, false}, "time step over the critical estimate"};
inline constexpr Parameter time_step_s{
    "time_step_s", "s", kNone, kPositive,
    "fixed time step instead of the estimate (checked against the critical one)"};
/// Masses multiplied; statics unchanged (quasi-static). Below 1 the grains would be lighter and
/// the stable time step shorter, for nothing.
inline constexpr Parameter density_scaling{"density_scaling", "1", 100.0, kAtLeastOne,
                                           "grain mass multiplier (quasi-static)"};
/// Per-grain mass scaling: the time step follows the lightest grain for its contact stiffness
/// (time_step_safety), so the grains whose own critical step is the shortest (small grains, and
/// grains on the walls, whose contacts are twice as stiff) move with their mass and moment of
/// inertia multiplied by up to this factor, until their critical step reaches sqrt(factor) times
/// the shortest; the time step is then sqrt(factor) longer (rve.cpp, Rve::scale_masses). 1: none.
/// 1.3 (cases/lab/README.md, "The control of a run, and why"): a 1.14x longer step, the largest
/// cap at which the depletion stages settle at once; from 1.5 up the grains' inertial forces hold
/// the unbalanced-force ratio above 1e-3 while the walls move, and every stage waits (2.4x steps).
/// At most 4: a grain that touches nothing at a re-evaluation moves unscaled until the next one,
/// and a contact it makes meanwhile sees a step sqrt(c) times nearer its own limit. For the same
/// reason the factor used is at most 1 / time_step_safety^2, so that the step stays within the
/// lightest grain's own bound (no scaling at time_step_safety = 1; at the default 0.35 the bound is
/// 8.2). Ignored with a fixed time step (time_step_s).
inline constexpr Parameter mass_scaling_max{"mass_scaling_max",
                                            "1",
                                            1.3,
                                            {1.0, 4.0, false, false},
                                            "largest per-grain mass multiplier for a longer time step"};
/// PFC local damping; 1 would cancel every unbalanced force along the motion, and nothing could move.
inline constexpr Parameter local_damping{
    "local_damping", "1", 0.7, {0.0, 1.0, false, true}, "PFC local damping"};
inline constexpr Parameter strain_rate_per_s{"strain_rate_per_s", "1/s", 10.0, kPositive,
                                             "largest wall strain rate"};
/// 3e-4: 1.65 % from 1e-4 (1e-3: 2.59 %); see default_max_inertial_number (run_spec.hpp).
inline constexpr Parameter max_inertial_number{"max_inertial_number", "1", 3e-4, kPositive,
                                               "quasi-static threshold"};
/// The mean stress (MPa) below which auto_rate computes the wall speed as if the sample carried
/// this much: I = rate d sqrt(rho / p) goes to infinity as p goes to zero, so an unloaded sample
/// must move at some finite rate; how fast it closes its gaps while it carries almost nothing is
/// the choice this sets. Below it (and below 1 MPa) the sample counts as unloaded and
/// its inertial number is not checked (rve.cpp, quasi_static_check_from). 0.5 MPa is the default of
/// `targets` cases and of a bare Numerics; the other protocols default to half the mean stress of
/// their first measured state, at most 10 MPa, and with the affine flow on (the default of a
/// uniaxial depletion) to that whole mean stress, uncapped: the walls then run at
/// strain_rate_per_s, and the inertial number goes unchecked, up to the first measured state
/// (default_auto_rate_stress_floor, run_spec.hpp).
inline constexpr Parameter auto_rate_stress_floor_MPa{"auto_rate_stress_floor_MPa",
                                                      "MPa",
                                                      0.5,
                                                      {0.0, 1000.0, true, true},
                                                      "mean stress the wall-speed rule assumes below it"};
/// Mean |net force| / mean |contact force|.
inline constexpr Parameter equilibrium_unbalanced_ratio{"equilibrium_unbalanced_ratio", "1", 1e-3, kTolerance,
                                                        "unbalanced-force ratio that counts as equilibrium"};
/// |sigma - target| / target on stress-controlled axes.
inline constexpr Parameter equilibrium_stress_tolerance{"equilibrium_stress_tolerance", "1", 0.01, kTolerance,
                                                        "relative stress error that counts as on target"};
/// Flags (0 false, 1 true). hold_after_removal: after a control check at which grains were
/// removed, the strain-controlled walls stop until the state is an equilibrium again.
/// affine_flow: every grain also moves with the walls' homogeneous strain (its lab default is the
/// protocol's, rve::default_affine_flow: on for uniaxial depletion).
inline constexpr Parameter hold_after_removal{
    "hold_after_removal", "", 0.0, kFlag,
    "true: the strain-controlled walls stop after each grain removal until equilibrium"};
inline constexpr Parameter affine_flow{"affine_flow", "", 0.0, kFlag,
                                       "true: every grain also moves with the walls' homogeneous strain"};
// At most 1e12: the count is held as a 64-bit integer and converted through a double, and a
// value near the integer's limit would wrap; 1e12 steps of the smallest sample are days of work.
inline constexpr Parameter max_steps_per_stage{
    "max_steps_per_stage", "", 400000.0, Interval{1.0, 1e12, false, false}, "time steps a stage may take"};
/// Removed grains / initial grains that stops the run (1: all of them).
inline constexpr Parameter breakdown_removed_fraction{
    "breakdown_removed_fraction",
    "1",
    0.05,
    {0.0, 1.0, true, false},
    "removed grains / initial grains that count as breakdown"};
/// A ramp of more steps than a stage takes would never reach full speed; 1e6 is well past that.
inline constexpr Parameter wall_ramp_steps{
    "wall_ramp_steps",
    "",
    0.0,
    {0.0, 1e6, false, false},
    "time steps over which a strain step's walls accelerate from rest and brake to rest (0: none)"};
inline constexpr Parameter skin_fraction{"skin_fraction", "1", 0.2, kPositive,
                                         "Verlet skin over the smallest radius"};
/// OpenMP threads of one sample: at most the cores of the largest shared-memory node (256 on
/// today's two-socket machines); a typo (threads = 80000) is caught rather than spawned.
inline constexpr Parameter threads{"threads",
                                   "",
                                   1.0,
                                   {1.0, 256.0, false, false},
                                   "OpenMP threads of this instance; the results depend on this count only "
                                   "(fewer threads run its slices while another process holds a core)"};
inline constexpr Parameter output_every_steps{"output_every_steps", "", 500.0, kAtLeastOne,
                                              "time steps between curve samples"};
inline constexpr Parameter failure_check_every_steps{"failure_check_every_steps", "", 10.0, kAtLeastOne,
                                                     "time steps between crack checks"};

/// Effective in-situ stresses, MPa: compressive (the SSCM carries no tension) and below 1 GPa,
/// beyond the grain-crushing pressure of any sandstone (a few hundred MPa at most); the bound
/// also catches a stress written in kPa or Pa. The column's reference stresses and the
/// sscm_rve FMU's sigma_v0_MPa, sigma_h0_MPa take the same interval.
inline constexpr Interval kInSituStressMPa{0.0, 1000.0, true, true};
/// The uniaxial-depletion protocol's in-situ state (and the FMU's): the paper's 35 / 22 MPa.
inline constexpr Parameter initial_axial_MPa{"initial_axial_MPa", "MPa", 35.0, kInSituStressMPa,
                                             "in-situ vertical effective stress (z)"};
inline constexpr Parameter initial_lateral_MPa{"initial_lateral_MPa", "MPa", 22.0, kInSituStressMPa,
                                               "in-situ horizontal effective stress (x, y)"};

}  // namespace dem::rve::parameter
