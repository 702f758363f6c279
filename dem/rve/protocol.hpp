// Loading protocols of the digital lab (Mehranpour et al. 2021, sections 4-5), each a short
// sequence of Rve::drive stages:
// - hydrostatic_cycles: from `start`, load to each peak and unload to `unload_to`; the permanent
//   volumetric strain after each unloading is measured from the state at `start`;
// - triaxial: hydrostatic consolidation to P_c, then axial (z) strain-controlled loading with
//   the lateral walls servoed at P_c, monotonic or cyclic (unload every `cycle_increment` of
//   differential stress), until past peak, a strain, or a differential stress; a maximum of q is
//   reported as a peak only once q has fallen past it, and a run stopped by the removed-grain
//   limit reports q at breakdown under its own keys;
// - uniaxial_depletion: consolidation to (sigma_z', sigma_x' = sigma_y') = (35, 22) MPa, then the
//   lateral walls fixed (zero lateral strain) while sigma_z' rises to 67 MPa in equilibrated
//   increments; compaction rate = axial strain per 0.1 MPa (1 bar) of the measured
//   effective-stress increase (each equilibrium within the stress tolerance of its target);
// - targets: a list of per-axis stress/strain/fixed stages.
#pragma once
#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "dem/rve/rve.hpp"

namespace dem::rve {

// The protocols' results as typed values, in the units their names carry; summary.json is written
// from them at the edge (run_summary in dem/rve/output.hpp), one key per field, same names.

/// What the consolidation left: grains with one critical crack (one more fails them), and those it
/// failed; what the later loading starts from.
struct ConsolidationDamage {
  std::int64_t grains_with_one_critical_crack = 0;
  std::int64_t grains_failed = 0;
};

/// hydrostatic_cycles: one entry per completed cycle; strains from the state at `start`.
struct CyclesResult {
  std::vector<double> peaks_MPa;
  std::vector<double> volumetric_strain_at_peak;
  std::vector<double> permanent_volumetric_strain;  // after unloading to unload_to
  std::vector<double> irrecoverable_fraction;       // permanent / at peak (0 when at peak <= 0)
  double reference_state_MPa = 0.0;                 // the start stress
};

/// triaxial: q = sigma_z' - (sigma_x' + sigma_y') / 2, strains from the consolidated state. A peak
/// is a maximum that q has fallen past (PeakWatch); a run stopped by the removed-grain limit
/// reports q at breakdown, whatever q was doing then.
struct TriaxialResult {
  ConsolidationDamage consolidation;
  double confining_MPa = 0.0;
  double max_differential_stress_MPa = 0.0;
  double axial_strain_at_max = 0.0;
  bool past_peak = false;
  double final_differential_stress_MPa = 0.0;
  double final_axial_strain = 0.0;
  struct Peak {
    double differential_stress_MPa, axial_strain;
  };
  std::optional<Peak> peak;  // when past_peak
  struct Breakdown {
    double differential_stress_MPa, axial_strain, removed_fraction;
    double limit;  // numerics.breakdown_removed_fraction
  };
  std::optional<Breakdown> breakdown;  // when the run ended in Status::breakdown
};

/// uniaxial_depletion: one entry per equilibrium, the in-situ state first. sigma1 is the measured
/// axial stress (within equilibrium_stress_tolerance of its target), sigma3 the mean lateral one.
struct DepletionResult {
  ConsolidationDamage consolidation;
  std::vector<double> sigma1_MPa, sigma1_target_MPa, axial_strain_from_in_situ, sigma3_MPa;
  double largest_axial_stress_error_MPa = 0.0;
  /// Per bar (0.1 MPa) of the measured stress change; beside it, the target-stress form (the strain
  /// over the change of the targets) and the tangent over the last two increments. When at least one
  /// increment completed and the run ended ok.
  struct Rates {
    double per_bar, per_bar_target_stress, per_bar_tangent;
    double lateral_stress_ratio_final;  // sigma3 / sigma1 at the end
  };
  std::optional<Rates> rates;
  double depletion_reached_MPa = 0.0;  // the last target reached
};

/// targets: the stages the RVE completed.
struct TargetsResult {
  std::int64_t stages_completed = 0;
};

struct ProtocolResult {
  Status status = Status::ok;
  std::string failed_stage;  // stage where a non-ok status arose ("" if none)
  // monostate: the protocol stopped (status) before it had a result, in its consolidation
  std::variant<std::monostate, CyclesResult, TriaxialResult, DepletionResult, TargetsResult> results;
  std::int64_t broken_grains = 0;
};

/// The first stage of a protocol, which brings the generated sample to the state its measurements
/// start from, and its name (the consolidated-state cache keys on both); nullopt for `targets`.
struct ConsolidationStage {
  TargetStage target;
  std::string name;
};
std::optional<ConsolidationStage> consolidation_stage(const Protocol& protocol);

/// How run_protocol treats that stage: `already_consolidated` (an RVE restored from a saved state
/// that has run it) skips it; `after_consolidation` is called once it has run (to save the state).
struct ConsolidationHooks {
  bool already_consolidated = false;
  std::function<void(const Rve&)> after_consolidation;
};

ProtocolResult run_protocol(Rve& rve, const ConsolidationHooks& hooks = {});

// The triaxial peak rule, on the differential stress q and the axial strain since the loading
// began. A maximum of q is a peak once q has fallen past it, either
// - gradually: q is `drop_fraction` below its maximum after a further kPeakStrainBeyond of axial
//   strain (so a servo's start-up transient, or a dip that recovers, is not a peak), or
// - in a collapse: q has fallen below kCollapseFraction of its maximum (or below the gradual
//   rule's 1 - drop_fraction, if that is lower), the sample has shortened past the strain of that
//   maximum, and the maximum came after kPeakStrainBeyond of loading (grain failures can halve q
//   within 0.1 % of strain, before a gradual rule could see it).
// Maxima below kPeakMinimumFraction of the confining stress are never peaks.
struct PeakWatch {
  static constexpr double kPeakStrainBeyond = 0.002;
  static constexpr double kCollapseFraction = 0.5;
  static constexpr double kPeakMinimumFraction = 0.05;

  double confining = 0.0;
  double drop_fraction = Protocol{}.peak_drop_fraction;
  double q_max = 0.0;
  double strain_at_max = 0.0;
  bool past_peak = false;

  void observe(double q, double axial_strain) {
    if (q > q_max) {
      q_max = q;
      strain_at_max = axial_strain;
    }
    if (past_peak || q_max <= kPeakMinimumFraction * confining) return;
    const double beyond = axial_strain - strain_at_max;
    const bool gradual = beyond > kPeakStrainBeyond && q < (1.0 - drop_fraction) * q_max;
    const bool collapse = beyond > 0.0 && strain_at_max > kPeakStrainBeyond &&
                          q < std::min(kCollapseFraction, 1.0 - drop_fraction) * q_max;
    past_peak = gradual || collapse;
  }
};

}  // namespace dem::rve
