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

}  // namespace dem::rve
