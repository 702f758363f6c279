// The variables every material-point FMU shares (the RVE and the two continuum surrogates) and
// that the importer's FmuMaterialPoint reads: one list of names, units, ranges and descriptions
// instead of a copy in each FMU's table and another in the importer. The FMUs build their
// variable tables from these entries (coupling/fmi2/model.hpp, table::output(vr, entry)); the
// importer finds its value references by the same names.
//
// Sign conventions: effective stresses compression positive (MPa, the field's unit, as in the
// FMU variable names); strains from the in-situ state, shortening positive.
//
// `status` is the outcome of the last fmi2DoStep; a master maps it onto its refusals with
// refusal_of(): breakdown is a material failure (stop), everything else a reason to cut the
// increment and try again.
#pragma once
#include <cstdint>
#include <limits>
#include <string_view>

namespace sscm::schema {

/// One shared variable: FMI name, unit ("" for none), description, declared range (NaN: none).
struct PointVariable {
  const char* name;
  const char* unit;
  const char* description;
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

// Parameters every material point has.
inline constexpr PointVariable porosity{"porosity", "1", "in-situ porosity (fraction)", 0.0, 1.0};
inline constexpr PointVariable sigma_v0{"sigma_v0_MPa", "MPa", "in-situ vertical effective stress (z)"};
inline constexpr PointVariable sigma_h0{"sigma_h0_MPa", "MPa", "in-situ horizontal effective stress (x, y)"};

// The input: total vertical strain at the end of the step.
inline constexpr PointVariable eps_zz{
    "eps_zz", "1",
    "target vertical strain at the end of the step, from the in-situ state, "
    "shortening positive"};

// Outputs every material point has.
inline constexpr PointVariable sigma_zz{"sigma_zz_MPa", "MPa",
                                        "effective vertical stress (z), compression positive"};
inline constexpr PointVariable sigma_xx{"sigma_xx_MPa", "MPa",
                                        "effective horizontal stress (x), compression positive"};
inline constexpr PointVariable sigma_yy{"sigma_yy_MPa", "MPa",
                                        "effective horizontal stress (y), compression positive"};
inline constexpr PointVariable eps_vol{"eps_vol", "1",
                                       "volumetric strain from the in-situ state, shortening positive"};
inline constexpr PointVariable porosity_current{"porosity_current", "1", "current porosity (fraction)"};
inline constexpr PointVariable tangent_zz{
    "tangent_zz_MPa", "MPa",
    "d sigma_zz / d eps_zz of the last step, for a Newton master "
    "(tangent_is_exact says whether it is the exact derivative or a secant)"};
inline constexpr PointVariable tangent_is_exact{
    "tangent_is_exact", "",
    "1: tangent_zz_MPa is the exact derivative of the step's end stress "
    "with respect to its end strain; 0: a secant estimate"};
inline constexpr PointVariable status{
    "status", "",
    "outcome of the last step: 0 ok, 1 not_quasi_static, 2 breakdown, 3 "
    "unstable_time_step, 4 no_equilibrium, 5 solver_failure, 6 outside_domain",
    0.0, 6.0};

// DEM-only outputs (the RVE FMU; the surrogates do not have them).
inline constexpr PointVariable broken_grains{"broken_grains", "", "grains removed after grain failure"};
inline constexpr PointVariable contacts{"contacts", "", "grain-grain contacts carrying force"};
inline constexpr PointVariable unbalanced_ratio{
    "unbalanced_ratio", "1", "mean unbalanced force over mean contact force (quasi-static check)"};
inline constexpr PointVariable inertial_number{"inertial_number", "1",
                                               "inertial number of the loading (quasi-static check)"};
inline constexpr PointVariable particle_steps{"particle_steps", "1", "cumulative particle-steps (cost)"};

/// Values of the `status` output.
enum class PointStatus : std::int32_t {
  ok = 0,
  not_quasi_static = 1,
  breakdown = 2,
  unstable_time_step = 3,
  no_equilibrium = 4,
  solver_failure = 5,  // an integrator (CVODE) failed
  outside_domain = 6,  // the target leaves the law's domain (tensile stress, no volume left)
};

/// What a master does with a refused step.
enum class Refusal : std::uint8_t {
  none = 0,              // accepted
  cut_increment = 1,     // not quasi-static, no equilibrium, an integrator failure: try a smaller step
  material_failure = 2,  // breakdown: stop and name the point
};

inline constexpr Refusal refusal_of(PointStatus s) {
  switch (s) {
    case PointStatus::ok:
      return Refusal::none;
    case PointStatus::breakdown:
      return Refusal::material_failure;
    default:
      return Refusal::cut_increment;
  }
}

inline constexpr std::string_view to_string(PointStatus s) {
  switch (s) {
    case PointStatus::ok:
      return "ok";
    case PointStatus::not_quasi_static:
      return "not_quasi_static";
    case PointStatus::breakdown:
      return "breakdown";
    case PointStatus::unstable_time_step:
      return "unstable_time_step";
    case PointStatus::no_equilibrium:
      return "no_equilibrium";
    case PointStatus::solver_failure:
      return "solver_failure";
    case PointStatus::outside_domain:
      return "outside_domain";
  }
  return "unknown";
}

inline constexpr std::string_view to_string(Refusal r) {
  switch (r) {
    case Refusal::none:
      return "none";
    case Refusal::cut_increment:
      return "cut_increment";
    case Refusal::material_failure:
      return "material_failure";
  }
  return "unknown";
}

}  // namespace sscm::schema
