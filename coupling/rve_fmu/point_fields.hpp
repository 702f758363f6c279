// The RVE material point's settings as one table: each PointSettings member with the parameter
// that defines it (key and FMU variable name, unit, default, range, description). The sscm_rve
// FMU's parameters (coupling/rve_fmu/rve_fmu.cpp: value reference 1 + the entry's index), the
// column's [material.rve] reader (coupling/points/factory.cpp), the point's validation and its
// case (RvePoint's constructor) and cases/KEYS.md are generated from it, so that every key a lab
// case gives its sample ([sample], [material], [numerics]) the FMU and the column take too, with
// the same default and range (tests/coupling/rve_fmu/test_point_fields.cpp compares them).
//
// The parameters are those of the lab's case files (dem/packing/parameters.hpp,
// dem/contact/sscm_parameters.hpp, dem/rve/parameters.hpp), except the point's own ones
// (rve_point.hpp's parameter namespace and the flags below). Three lab keys have defaults derived
// from other values, which an FMU start value cannot express: time_step_s (none: the estimate),
// auto_rate_stress_floor_MPa (the protocol's rule) and [material] history_retention_um (T_c_um).
// Their entries carry a sentinel (PointField::derived) outside the lab's range that stands for
// the derived default: it is their default, the FMU's start value (its declared min includes it)
// and the column's default, and it is left out of the point's case text (its cache key).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

#include "coupling/rve_fmu/rve_point.hpp"
#include "coupling/schema/point_variables.hpp"
#include "dem/common/parameter.hpp"
#include "dem/contact/correlations.hpp"
#include "dem/packing/generator.hpp"

namespace sscm::rve_fmu {

namespace parameter {
// The in-situ effective stresses the sample is consolidated to (a lab case's
// [protocol] initial_axial_MPa and initial_lateral_MPa), under the names every material point has.
inline constexpr dem::Parameter sigma_v0_MPa{
    schema::sigma_v0.name, schema::sigma_v0.unit, dem::rve::parameter::initial_axial_MPa.default_value,
    dem::rve::parameter::kInSituStressMPa, schema::sigma_v0.description};
inline constexpr dem::Parameter sigma_h0_MPa{
    schema::sigma_h0.name, schema::sigma_h0.unit, dem::rve::parameter::initial_lateral_MPa.default_value,
    dem::rve::parameter::kInSituStressMPa, schema::sigma_h0.description};
// A lab case's [material] correlated.
inline constexpr dem::Parameter correlated_material{
    "correlated_material", "", 0.0, dem::kFlag,
    "true: every SSCM parameter from the porosity correlations (Fig. 9); false: the values below"};
inline constexpr dem::Parameter lateral_mode{
    "lateral_mode", "", 0.0, dem::kFlag,
    "0: lateral walls follow the strain inputs eps_xx, eps_yy (0: uniaxial strain); 1: lateral stress "
    "servo to sigma_xx_target_MPa, sigma_yy_target_MPa"};
inline constexpr dem::Parameter use_cache{"use_cache", "", 1.0, dem::kFlag,
                                          "reuse a cached consolidated state (HDF5) when one matches"};
inline constexpr dem::Parameter log_microstate{
    "log_microstate", "", 0.0, dem::kFlag,
    "true: after each strain step, one log line with the contact microstate (deciles of F_max / F_n, dT / "
    "T_c "
    "and crack length / radius over the touching grain pairs, the broken grains and their distance to the "
    "walls; dem/rve/microstate.hpp)"};
inline constexpr dem::Parameter step_affine_flow{
    "step_affine_flow", "", 1.0, dem::kFlag,
    "true: the strain steps move every grain with the walls' homogeneous strain (the affine background "
    "flow), so the whole sample strains from the first time step; false: only the walls move"};
// The lab keys with derived defaults (file comment), each with the lab's range and its sentinel
// as the default.
inline constexpr dem::Parameter time_step_s{
    dem::rve::parameter::time_step_s.name, dem::rve::parameter::time_step_s.unit, 0.0,
    dem::rve::parameter::time_step_s.range,
    "fixed time step instead of the estimate (checked against the critical one); 0: none, the estimate"};
inline constexpr dem::Parameter auto_rate_stress_floor_MPa{
    dem::rve::parameter::auto_rate_stress_floor_MPa.name,
    dem::rve::parameter::auto_rate_stress_floor_MPa.unit, 0.0,
    dem::rve::parameter::auto_rate_stress_floor_MPa.range,
    "mean stress the wall-speed rule assumes below it; 0: the protocol's rule (half the in-situ mean "
    "stress, at most 10 MPa; with affine_flow the whole in-situ mean stress)"};
// The lab's [material] history_retention_um (dem/config/run_case.cpp): [0, inf), 0 resets the
// shear history on opening.
inline constexpr dem::Parameter history_retention_um{
    "history_retention_um",
    "um",
    -1.0,
    {0.0, std::numeric_limits<double>::infinity(), false, true},
    "opening beyond which a contact's shear history is forgotten; -1: T_c_um"};
}  // namespace parameter

/// Where a setting goes.
enum class PointRole {
  in_situ,   // porosity and in-situ stresses: the column sets them per point
  sample,    // the case's [sample]
  material,  // the case's [material]
  numerics,  // the case's [numerics] key of the same name (the consolidation and the steps)
  step,      // the strain steps' control only (replaces a [numerics] value for the steps)
  point,     // the point's own (lateral condition, cache, ...)
};

struct PointField {
  dem::Field<PointSettings> field;
  PointRole role;
  bool column = true;  // the column's [material.rve] takes it (lateral_mode: the column's points
                       // are under uniaxial strain)
  double column_default = std::numeric_limits<double>::quiet_NaN();  // NaN: the parameter's
  // The value that stands for a default derived from other values (file comment), outside the
  // parameter's range; NaN: none.
  double derived = std::numeric_limits<double>::quiet_NaN();
};

/// Whether `value` is `f`'s derived-default sentinel.
inline bool is_derived(const PointField& f, double value) {
  return !std::isnan(f.derived) && value == f.derived;
}

namespace fields {
template <double dem::contact::PaperParams::*F>
constexpr dem::Accessor<PointSettings> in_material() {
  return {dem::ValueType::real, [](const PointSettings& s) { return s.material.*F; },
          [](PointSettings& s, double v) { s.material.*F = v; }};
}
inline constexpr dem::Accessor<PointSettings> kLateral{
    dem::ValueType::integer, [](const PointSettings& s) { return static_cast<double>(s.lateral); },
    [](PointSettings& s, double v) { s.lateral = v != 0.0 ? Lateral::stress_servo : Lateral::fixed_strain; }};
namespace sample = dem::packing::parameter;
namespace numerics = dem::rve::parameter;
namespace material = dem::contact::sscm_parameter;
namespace point = parameter;
using P = PointSettings;
using dem::contact::PaperParams;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace fields

/// In the FMU's value-reference order (vr = 1 + index): new entries go at the end.
inline constexpr PointField kPointFields[] = {
    {{&fields::sample::porosity, &fields::P::porosity}, PointRole::in_situ},
    {{&fields::sample::d_min_um, &fields::P::d_min_um}, PointRole::sample},
    {{&fields::sample::d_max_um, &fields::P::d_max_um}, PointRole::sample},
    {{&fields::sample::size_factor, &fields::P::size_factor}, PointRole::sample},
    {{&fields::sample::seed, &fields::P::seed}, PointRole::sample},
    {{&fields::point::sigma_v0_MPa, &fields::P::sigma_v0_MPa}, PointRole::in_situ},
    {{&fields::point::sigma_h0_MPa, &fields::P::sigma_h0_MPa}, PointRole::in_situ},
    // A column spans porosities: there every SSCM parameter follows the porosity by default.
    {{&fields::point::correlated_material, &fields::P::correlated_material}, PointRole::material, true, 1.0},
    {{&fields::material::E_g_GPa, fields::in_material<&fields::PaperParams::E_g_GPa>()}, PointRole::material},
    {{&fields::material::R_r, fields::in_material<&fields::PaperParams::R_r>()}, PointRole::material},
    {{&fields::material::C_el, fields::in_material<&fields::PaperParams::C_el_table>()}, PointRole::material},
    {{&fields::material::delta_c_um, fields::in_material<&fields::PaperParams::delta_c_um>()},
     PointRole::material},
    {{&fields::material::k_r, fields::in_material<&fields::PaperParams::k_r>()}, PointRole::material},
    {{&fields::material::gamma, fields::in_material<&fields::PaperParams::gamma>()}, PointRole::material},
    {{&fields::material::T_c_um, fields::in_material<&fields::PaperParams::T_c_um>()}, PointRole::material},
    {{&fields::material::K_IC_MPa_sqrt_m, fields::in_material<&fields::PaperParams::K_IC_MPa_sqrt_m>()},
     PointRole::material},
    {{&fields::material::kappa, fields::in_material<&fields::PaperParams::kappa>()}, PointRole::material},
    {{&fields::material::mu, fields::in_material<&fields::PaperParams::mu>()}, PointRole::material},
    {{&fields::point::lateral_mode, fields::kLateral}, PointRole::point, false},
    {{&fields::point::time_step_safety, &fields::P::time_step_safety}, PointRole::numerics},
    {{&fields::numerics::density_scaling, &fields::P::density_scaling}, PointRole::numerics},
    {{&fields::point::strain_rate_per_s, &fields::P::strain_rate_per_s}, PointRole::numerics},
    {{&fields::point::max_inertial_number, &fields::P::max_inertial_number}, PointRole::numerics},
    {{&fields::numerics::equilibrium_unbalanced_ratio, &fields::P::equilibrium_unbalanced_ratio},
     PointRole::numerics},
    {{&fields::numerics::breakdown_removed_fraction, &fields::P::breakdown_removed_fraction},
     PointRole::numerics},
    {{&fields::numerics::threads, &fields::P::threads}, PointRole::numerics},
    {{&fields::point::use_cache, &fields::P::use_cache}, PointRole::point},
    {{&fields::point::equilibrium_stress_tolerance, &fields::P::equilibrium_stress_tolerance},
     PointRole::numerics},
    {{&fields::point::step_wall_ramp_steps, &fields::P::wall_ramp_steps}, PointRole::step},
    {{&fields::point::step_max_inertial_number, &fields::P::step_max_inertial_number}, PointRole::step},
    {{&fields::point::step_equilibrium_unbalanced_ratio, &fields::P::step_equilibrium_unbalanced_ratio},
     PointRole::step},
    {{&fields::material::shear_form, &fields::P::shear_form}, PointRole::material},
    {{&fields::numerics::mass_scaling_max, &fields::P::mass_scaling_max}, PointRole::numerics},
    {{&fields::point::step_affine_flow, &fields::P::step_affine_flow}, PointRole::step},
    {{&fields::numerics::local_damping, &fields::P::local_damping}, PointRole::numerics},
    {{&fields::numerics::max_steps_per_stage, &fields::P::max_steps_per_stage}, PointRole::numerics},
    {{&fields::numerics::skin_fraction, &fields::P::skin_fraction}, PointRole::numerics},
    {{&fields::numerics::output_every_steps, &fields::P::output_every_steps}, PointRole::numerics},
    {{&fields::numerics::failure_check_every_steps, &fields::P::failure_check_every_steps},
     PointRole::numerics},
    {{&fields::numerics::hold_after_removal, &fields::P::hold_after_removal}, PointRole::numerics},
    {{&fields::point::affine_flow, &fields::P::affine_flow}, PointRole::numerics},
    {{&fields::sample::density_kg_m3, &fields::P::density_kg_m3}, PointRole::sample},
    {{&fields::material::clay_reference_stress_MPa,
      fields::in_material<&fields::PaperParams::clay_reference_stress_MPa>()},
     PointRole::material},
    {{&fields::point::time_step_s, &fields::P::time_step_s}, PointRole::numerics, true, fields::kNaN, 0.0},
    {{&fields::point::auto_rate_stress_floor_MPa, &fields::P::auto_rate_stress_floor_MPa},
     PointRole::numerics,
     true,
     fields::kNaN,
     0.0},
    {{&fields::point::history_retention_um, &fields::P::history_retention_um},
     PointRole::material,
     true,
     fields::kNaN,
     -1.0},
    {{&fields::point::condition_strain, &fields::P::condition_strain}, PointRole::point},
    {{&fields::point::log_microstate, &fields::P::log_microstate}, PointRole::point},
    {{&fields::point::step_strain_rate_per_s, &fields::P::step_strain_rate_per_s}, PointRole::step},
};

/// The entry named `name`, or nullptr.
inline const PointField* find_point_field(std::string_view name) {
  for (const PointField& f : kPointFields)
    if (name == f.field.parameter->name) return &f;
  return nullptr;
}

/// The porosity a sample with correlated parameters is built for: `porosity` held inside the
/// correlations' range [0.10, 0.30] (Fig. 9 of the paper).
inline double correlated_porosity(double porosity) {
  return std::clamp(porosity, dem::contact::kCorrelationPorosityMin, dem::contact::kCorrelationPorosityMax);
}

/// The lab sweep's grain sizes at `porosity` (dem::contact::grain_size_group) into `s`.
inline void grain_sizes_of(double porosity, PointSettings& s) {
  const auto group = dem::contact::grain_size_group(porosity);
  s.d_min_um = group.d_min_um;
  s.d_max_um = group.d_max_um;
}

/// The grain count of the sample `s` builds at `porosity`: round(expected_count) of its box, the
/// paper's times s.size_factor (dem/packing/generator.cpp), as the generator draws it.
inline std::int64_t sample_grains(const PointSettings& s, double porosity) {
  dem::packing::PackingSpec ps;
  ps.porosity = porosity;
  ps.d_min = s.d_min_um * 1e-6;
  ps.d_max = s.d_max_um * 1e-6;
  for (int a = 0; a < 3; ++a) ps.box[a] = dem::packing::kPaperBoxM[a] * s.size_factor;
  return std::llround(dem::packing::expected_count(ps));
}

/// The default the column's [material.rve] gives a field.
inline double column_default(const PointField& f) {
  return std::isnan(f.column_default) ? f.field.parameter->default_value : f.column_default;
}

}  // namespace sscm::rve_fmu
