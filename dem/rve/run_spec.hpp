// What a `sscm-rve run` case file describes, as validated SI values: the sample, the SSCM
// parameters (Table 1 units in the file, converted once), the numerics of quasi-static control,
// and the loading protocol. Parsed and checked by parse_run_case (dem/config/run_case.cpp); the
// RVE and the protocols assume valid input.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dem/config/sample.hpp"
#include "dem/contact/sscm.hpp"

namespace dem::rve {

struct Numerics {
  // Defaults chosen by cases/study/rve (three seeds, 21.5 % uniaxial-depletion compaction rate):
  // the cheapest values within 2 % of the most expensive setting of their family.
  double time_step_safety = 0.35;         // dt = safety * min_i sqrt(2 m_i / K_i) (a Gershgorin bound, itself conservative), re-evaluated as contacts stiffen; 0.35: 0.19 % from 0.2 (0.5: 2.45 %)
  std::optional<double> time_step;        // s, fixed time step instead (checked against the critical one)
  double density_scaling = 100.0;         // >= 1, masses multiplied (quasi-static: statics unchanged)
  double local_damping = 0.7;             // PFC local damping, [0, 1)
  double strain_rate = 10.0;              // 1/s, largest wall strain rate while loading (> 0)
  bool auto_rate = true;                  // lower the rate so that I <= 0.8 max_inertial_number
                                          // at the current mean stress (floor 0.5 MPa); false:
                                          // always strain_rate, and I is only checked
  double max_inertial_number = 3e-4;      // quasi-static threshold (> 0); 3e-4: 1.65 % from 1e-4 (1e-3: 2.59 %)
  double equilibrium_unbalanced_ratio = 1e-3;  // mean |net force| / mean |contact force| (> 0)
  double equilibrium_stress_tolerance = 0.01;  // |sigma - target| / target on stress-controlled axes
  std::int64_t max_steps_per_stage = 400000;
  double breakdown_removed_fraction = 0.05;    // removed grains / initial grains that stops the run
  // Quasi-static removal: after a control check at which grains were removed, the
  // strain-controlled walls stop (stress servos go on) until the state is an equilibrium again
  // (unbalanced-force ratio and stress tolerance as above), then loading resumes. false: loading
  // goes on through each removal at the wall speed (the default, as before).
  bool hold_after_removal = false;
  // Strain-controlled walls start from rest and stop on their target on a trapezoidal velocity
  // profile: they accelerate to their speed over this many time steps and brake over as many
  // (Rve::drive). 0: full speed at once, stopped on the target (an impulse at both ends).
  std::int64_t wall_ramp_steps = 0;
  double skin_fraction = 0.2;             // Verlet skin / r_min
  int threads = 1;
  std::int64_t output_every = 500;        // steps between curve samples
  std::int64_t failure_check_every = 10;  // steps between crack checks
};

enum class ProtocolType { hydrostatic_cycles, triaxial, uniaxial_depletion, targets };

/// The max_inertial_number a case gets when its [numerics] does not set one. The loading rate is
/// the one numerical setting whose cheapest safe value depends on what the protocol measures
/// (cases/study/rve, three seeds, 21.5 % sample):
///  - compaction (uniaxial depletion; hydrostatic and general paths alike): 3e-4 is 1.65 % from
///    I_max = 1e-4 (Numerics::max_inertial_number);
///  - peak strength (triaxial): under the 10 /s cap, 3e-4 loads as fast as the old 1e-3 at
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
  double confining = 20e6;          // Pa
  enum class Stop { past_peak, strain, stress } stop = Stop::past_peak;
  double max_axial_strain = 0.05;   // stop (strain) or safety limit
  double stop_differential = 0.0;   // Pa, for Stop::stress
  double peak_drop_fraction = 0.05; // past_peak: stop once q fell this fraction below its maximum
  bool cyclic = false;
  double cycle_increment = 10e6;    // Pa of differential stress between unloadings
  double cycle_unload_to = 1e6;     // Pa of differential stress at each unloading
  // uniaxial_depletion (z axial): consolidate to (initial_axial, initial_lateral), then zero
  // lateral strain while sigma_z rises to final_axial in steps of `increment`
  double initial_axial = 35e6, initial_lateral = 22e6, final_axial = 67e6, increment = 1e6;  // Pa
  // targets
  std::vector<TargetStage> stages;
};

struct RunCase {
  std::filesystem::path file;     // the case file
  std::string name;               // case name (file stem)
  std::string text;               // the case file's text, copied into outputs
  config::SampleSpec sample;
  SscmParams particle_law;        // particle-particle
  SscmParams wall_law;            // sphere-wall: elastic part of the particle law, mu = wall friction, no failure;
                                  //   no clay unless [walls] clay_film = true (then the particle law's film)
  double history_retention = 0.0;  // m, an open contact keeps film and F_max while its surfaces are
                                   //   closer than this ([material] history_retention_um, default T_c;
                                   //   0: reset on opening; <= the skin)
  bool correlated_material = false;  // parameters came from the porosity correlations
  Numerics numerics;
  Protocol protocol;
};

}  // namespace dem::rve
