// The case file of one RVE run (`sscm-rve run`): sample, SSCM parameters, numerics, protocol.
//
// Mehranpour et al. (2021): the SSCM parameters are given in the units of their Table 1 (GPa,
// micrometres, MPa sqrt(m), C_el as printed) and converted to SI once, here, through
// SscmParams::from_paper_units; or they come from the Fig. 9 porosity correlations
// (`correlated = true`, section 4.2) at the sample's porosity. Stresses are in MPa in the file and
// in Pa in RunCase; strains are fractions. Every check happens here: a bad
// input is a one-line CaseError "<file>: <table.key>: <message>", and the RVE assumes valid input.
//
// Layout:
//   sample = "sample.toml"   # a sample file (dem/config/sample.hpp), relative to this file; or
//   [sample] ...             # an inline [sample] table (and optional [generation]) of the same
//                            # layout; name defaults to this file's stem. Exactly one of the two.
//   [material]               # E_g_GPa, R_r, C_el, delta_c_um, k_r, gamma, T_c_um (0: no clay),
//                            # K_IC_MPa_sqrt_m (inf: no grain failure), kappa, mu, all required;
//                            # clay_reference_stress_MPa optional (1). Or correlated = true: all
//                            # from the correlations, any key given overrides that value.
//   [walls]                  # optional: friction (0); the wall law is the particle law with
//                            # mu = friction, T_c = 0 and K_IC = inf
//   [numerics]               # optional, every key optional (rve::Numerics defaults; the
//                            # max_inertial_number default is rve::default_max_inertial_number
//                            # of the protocol: 1e-4 for triaxial, 3e-4 otherwise):
//                            # time_step_safety, time_step_s, density_scaling, mass_scaling_max,
//                            # local_damping,
//                            # strain_rate_per_s, max_inertial_number, equilibrium_unbalanced_ratio,
//                            # equilibrium_stress_tolerance, max_steps_per_stage,
//                            # breakdown_removed_fraction, hold_after_removal (false:
//                            # true holds the strain-controlled walls after each grain removal
//                            # until equilibrium), affine_flow (default
//                            # rve::default_affine_flow of the protocol: true for
//                            # uniaxial_depletion; grains move with the walls' homogeneous
//                            # strain), wall_ramp_steps (0: strain-controlled
//                            # walls start and stop at full speed), skin_fraction, threads,
//                            # output_every_steps, failure_check_every_steps
//   [protocol]               # type = "uniaxial_depletion" | "hydrostatic_cycles" | "triaxial" |
//                            # "targets", and that type's keys only (see run_case.cpp)
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <string>

#include "dem/io/case_error.hpp"
#include "dem/rve/run_spec.hpp"

namespace dem::config {

// Reads, parses and validates the run case file `path`, and the sample file it names (resolved
// against the case file's folder, so any working directory will do). Throws CaseError on every
// bad input: unreadable file, TOML syntax, missing, mistyped, out-of-range or unknown key.
[[nodiscard]] rve::RunCase load_run_case(const std::filesystem::path& path);

// As load_run_case, for case text already read. `file` is where the text came from: it names the
// case in messages, gives RunCase::name (its stem) and the folder a sample file is relative to.
[[nodiscard]] rve::RunCase parse_run_case_text(std::string text, const std::filesystem::path& file);

// As load_run_case, for a parsed case file. `text` (the file's contents) is copied into
// RunCase::text unchanged; it is not parsed again.
[[nodiscard]] rve::RunCase parse_run_case(const toml::table& root, const std::filesystem::path& file,
                                          std::string text);

}  // namespace dem::config
