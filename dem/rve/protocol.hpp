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
#include <string>

#include "dem/io/json.hpp"
#include "dem/rve/rve.hpp"

namespace dem::rve {

struct ProtocolResult {
  Status status = Status::ok;
  std::string failed_stage;  // stage where a non-ok status arose ("" if none)
  io::JsonObject results;    // the protocol's figures, for summary.json
};

ProtocolResult run_protocol(Rve& rve);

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
