// The sscm_rve FMU: the variable table and the thin mapping between value references and the
// RvePoint (rve_point.hpp), which knows nothing of FMI. Time is in seconds and plays no role:
// the sample is quasi-static, each fmi2DoStep drives the walls to the step's strain targets and
// equilibrates, whatever the step size.
//
// The variables every material point shares (porosity, in-situ stresses, eps_zz, the stresses,
// eps_vol, porosity_current, the tangent, status and the DEM outputs) take their names, units
// and descriptions from coupling/schema/point_variables.hpp, with the RVE's ranges where they are
// narrower (the porosity the packing generator can build, in-situ stresses). Every parameter's
// default and range is the one case files have (parameter_of). tangent_zz_MPa is a
// secant (of the last step; after initialisation, of a rolled-back 1e-4 probe), so
// tangent_is_exact = 0. status is the dem::rve::Status of the last drive, written before a
// discarded step is reported, so a master reads the failing status in stepFailed.
#include <cmath>
#include <limits>

#include "coupling/fmi2/model.hpp"
#include "coupling/rve_fmu/rve_point.hpp"
#include "coupling/schema/point_variables.hpp"
#include "dem/common/binary.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/packing/parameters.hpp"
#include "dem/rve/parameters.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

using sscm::fmi::Causality;
using sscm::fmi::Initial;
using sscm::fmi::Type;
using sscm::fmi::Variability;
using sscm::fmi::Variable;
constexpr double nan_ = std::numeric_limits<double>::quiet_NaN();
namespace schema = sscm::schema;

// The status output is dem::rve::Status cast to an integer; the shared codes must mean the same.
static_assert(static_cast<int>(dem::rve::Status::ok) == static_cast<int>(schema::PointStatus::ok));
static_assert(static_cast<int>(dem::rve::Status::not_quasi_static) ==
              static_cast<int>(schema::PointStatus::not_quasi_static));
static_assert(static_cast<int>(dem::rve::Status::breakdown) ==
              static_cast<int>(schema::PointStatus::breakdown));
static_assert(static_cast<int>(dem::rve::Status::unstable_time_step) ==
              static_cast<int>(schema::PointStatus::unstable_time_step));
static_assert(static_cast<int>(dem::rve::Status::no_equilibrium) ==
              static_cast<int>(schema::PointStatus::no_equilibrium));

enum class Vr : std::uint32_t {
  // parameters: the sample
  porosity = 1,
  d_min_um,
  d_max_um,
  size_factor,
  seed,
  sigma_v0_MPa,
  sigma_h0_MPa,
  correlated_material,
  E_g_GPa,
  R_r,
  C_el,
  delta_c_um,
  k_r,
  gamma,
  T_c_um,
  K_IC_MPa_sqrt_m,
  kappa,
  mu,
  lateral_mode,
  // parameters: quasi-static numerics
  time_step_safety,
  density_scaling,
  strain_rate_per_s,
  max_inertial_number,
  equilibrium_unbalanced_ratio,
  breakdown_removed_fraction,
  threads,
  use_cache,
  equilibrium_stress_tolerance,
  wall_ramp_steps,
  step_max_inertial_number,
  step_equilibrium_unbalanced_ratio,
  shear_form,
  mass_scaling_max,
  step_affine_flow,
  // inputs
  eps_zz = 100,
  eps_xx,
  eps_yy,
  sigma_xx_target_MPa,
  sigma_yy_target_MPa,
  // outputs
  sigma_xx_MPa = 200,
  sigma_yy_MPa,
  sigma_zz_MPa,
  eps_xx_out,
  eps_yy_out,
  eps_zz_out,
  eps_vol,
  porosity_now,
  broken_grains,
  contacts,
  grains,
  unbalanced_ratio,
  inertial_number,
  tangent_zz_MPa,
  particle_steps,
  status,
  tangent_is_exact,
};

// The defaults and ranges are the case files' (dem/packing/parameters.hpp, dem/rve/parameters.hpp,
// dem/contact/sscm_parameters.hpp) and the RVE point's (rve_point.hpp), so the FMU, `sscm-rve run`
// and the column start from the same values and refuse the same ones.
const sscm::rve_fmu::PointSettings kPoint{};

using sscm::fmi::table::input;
using sscm::fmi::table::output;
using sscm::fmi::table::parameter;
using sscm::fmi::table::with_range;

using sscm::fmi::table::parameter_of;  // from a definition: FMU, case files and column read one

namespace sample = dem::packing::parameter;
namespace numerics = dem::rve::parameter;
namespace material = dem::contact::sscm_parameter;
namespace point = sscm::rve_fmu::parameter;

const Variable kVariables[] = {
    parameter_of(Vr::porosity, schema::porosity, kPoint.porosity, sample::porosity.range),
    parameter_of(Vr::d_min_um, sample::d_min_um),
    parameter_of(Vr::d_max_um, sample::d_max_um),
    parameter_of(Vr::size_factor, sample::size_factor),
    parameter_of(Vr::seed, sample::seed, Type::integer),
    parameter_of(Vr::sigma_v0_MPa, schema::sigma_v0, kPoint.sigma_v0_MPa, numerics::initial_axial_MPa.range),
    parameter_of(Vr::sigma_h0_MPa, schema::sigma_h0, kPoint.sigma_h0_MPa,
                 numerics::initial_lateral_MPa.range),
    parameter(Vr::correlated_material, "correlated_material", 0, "",
              "true: every SSCM parameter from the porosity correlations (Fig. 9); false: the values below",
              nan_, nan_, Type::boolean),
    parameter_of(Vr::E_g_GPa, material::E_g_GPa),
    parameter_of(Vr::R_r, material::R_r),
    parameter_of(Vr::C_el, material::C_el),
    parameter_of(Vr::delta_c_um, material::delta_c_um),
    parameter_of(Vr::k_r, material::k_r),
    parameter_of(Vr::gamma, material::gamma),
    parameter_of(Vr::T_c_um, material::T_c_um),
    parameter_of(Vr::K_IC_MPa_sqrt_m, material::K_IC_MPa_sqrt_m),
    parameter_of(Vr::kappa, material::kappa),
    parameter_of(Vr::mu, material::mu),
    parameter(Vr::lateral_mode, "lateral_mode", 0, "",
              "0: lateral walls follow the strain inputs eps_xx, eps_yy (0: uniaxial strain); 1: lateral "
              "stress servo to "
              "sigma_xx_target_MPa, sigma_yy_target_MPa",
              0, 1, Type::integer),
    parameter_of(Vr::time_step_safety, numerics::time_step_safety),
    parameter_of(Vr::density_scaling, numerics::density_scaling),
    parameter_of(Vr::strain_rate_per_s, numerics::strain_rate_per_s),
    parameter_of(Vr::max_inertial_number, numerics::max_inertial_number),
    parameter_of(Vr::equilibrium_unbalanced_ratio, numerics::equilibrium_unbalanced_ratio),
    parameter_of(Vr::breakdown_removed_fraction, numerics::breakdown_removed_fraction),
    parameter_of(Vr::threads, numerics::threads, Type::integer),
    parameter(Vr::use_cache, "use_cache", 1, "", "reuse a cached consolidated state (HDF5) when one matches",
              nan_, nan_, Type::boolean),
    parameter_of(Vr::equilibrium_stress_tolerance, point::equilibrium_stress_tolerance),
    parameter_of(Vr::wall_ramp_steps, point::step_wall_ramp_steps, Type::integer),
    parameter_of(Vr::step_max_inertial_number, point::step_max_inertial_number),
    parameter_of(Vr::step_equilibrium_unbalanced_ratio, point::step_equilibrium_unbalanced_ratio),
    parameter_of(Vr::shear_form, material::shear_form, Type::integer),
    parameter_of(Vr::mass_scaling_max, numerics::mass_scaling_max),
    parameter(Vr::step_affine_flow, "step_affine_flow", kPoint.step_affine_flow ? 1 : 0, "",
              "true: the strain steps move every grain with the walls' homogeneous strain (the affine "
              "background flow), "
              "so the whole sample strains from the first time step; false: only the walls move",
              nan_, nan_, Type::boolean),

    input(Vr::eps_zz, schema::eps_zz, 0.0),
    input(Vr::eps_xx, "eps_xx", 0.0, "1", "target strain along x (lateral_mode 0)"),
    input(Vr::eps_yy, "eps_yy", 0.0, "1", "target strain along y (lateral_mode 0)"),
    input(Vr::sigma_xx_target_MPa, "sigma_xx_target_MPa", 22.0, "MPa",
          "lateral effective stress target along x (lateral_mode 1)"),
    input(Vr::sigma_yy_target_MPa, "sigma_yy_target_MPa", 22.0, "MPa",
          "lateral effective stress target along y (lateral_mode 1)"),

    // The stresses are those on the walls.
    output(Vr::sigma_xx_MPa, schema::sigma_xx),
    output(Vr::sigma_yy_MPa, schema::sigma_yy),
    output(Vr::sigma_zz_MPa, schema::sigma_zz),
    output(Vr::eps_xx_out, "eps_xx_actual", "1", "strain along x reached, from the in-situ state"),
    output(Vr::eps_yy_out, "eps_yy_actual", "1", "strain along y reached"),
    output(Vr::eps_zz_out, "eps_zz_actual", "1", "strain along z reached"),
    output(Vr::eps_vol, schema::eps_vol),
    output(Vr::porosity_now, schema::porosity_current),
    output(Vr::broken_grains, schema::broken_grains, Type::integer),
    output(Vr::contacts, schema::contacts, Type::integer),
    output(Vr::grains, "grains", "", "grains in the sample", Type::integer),
    output(Vr::unbalanced_ratio, schema::unbalanced_ratio),
    output(Vr::inertial_number, schema::inertial_number),
    // A secant: of the last step, or after initialisation of a rolled-back 1e-4 probe.
    output(Vr::tangent_zz_MPa, schema::tangent_zz),
    output(Vr::tangent_is_exact, schema::tangent_is_exact, Type::integer),
    output(Vr::particle_steps, schema::particle_steps),
    // 0..4 (dem::rve::Status); 5 and 6 are the surrogates' and never occur here.
    output(Vr::status, schema::status, Type::integer),
};

const sscm::fmi::ModelInfo kInfo{
    "sscm_rve",
    "sscm_rve",
    "DEM digital sample of Slochteren sandstone with the SSCM contact model (Mehranpour et al. 2021) as a "
    "strain-driven material point: consolidated to the in-situ effective stresses at initialisation, then "
    "each step "
    "drives the walls quasi-statically to the strain targets",
    SSCM_VERSION,
    kVariables,
    0.0,
    1.0,
    0.1,
};

sscm::rve_fmu::PointSettings settings_from(const sscm::fmi::Values& v) {
  sscm::rve_fmu::PointSettings s;
  s.porosity = v.get(Vr::porosity);
  s.d_min_um = v.get(Vr::d_min_um);
  s.d_max_um = v.get(Vr::d_max_um);
  s.size_factor = v.get(Vr::size_factor);
  s.seed = static_cast<std::int64_t>(v.get(Vr::seed));
  s.sigma_v0_MPa = v.get(Vr::sigma_v0_MPa);
  s.sigma_h0_MPa = v.get(Vr::sigma_h0_MPa);
  s.correlated_material = v.get(Vr::correlated_material) != 0.0;
  s.material = {.E_g_GPa = v.get(Vr::E_g_GPa),
                .R_r = v.get(Vr::R_r),
                .C_el_table = v.get(Vr::C_el),
                .delta_c_um = v.get(Vr::delta_c_um),
                .k_r = v.get(Vr::k_r),
                .gamma = v.get(Vr::gamma),
                .T_c_um = v.get(Vr::T_c_um),
                .K_IC_MPa_sqrt_m = v.get(Vr::K_IC_MPa_sqrt_m),
                .kappa = v.get(Vr::kappa),
                .mu = v.get(Vr::mu)};
  s.lateral = v.get(Vr::lateral_mode) != 0.0 ? sscm::rve_fmu::Lateral::stress_servo
                                             : sscm::rve_fmu::Lateral::fixed_strain;
  s.time_step_safety = v.get(Vr::time_step_safety);
  s.density_scaling = v.get(Vr::density_scaling);
  s.strain_rate_per_s = v.get(Vr::strain_rate_per_s);
  s.max_inertial_number = v.get(Vr::max_inertial_number);
  s.equilibrium_unbalanced_ratio = v.get(Vr::equilibrium_unbalanced_ratio);
  s.breakdown_removed_fraction = v.get(Vr::breakdown_removed_fraction);
  s.threads = static_cast<std::int64_t>(v.get(Vr::threads));
  s.use_cache = v.get(Vr::use_cache) != 0.0;
  s.equilibrium_stress_tolerance = v.get(Vr::equilibrium_stress_tolerance);
  s.wall_ramp_steps = static_cast<std::int64_t>(v.get(Vr::wall_ramp_steps));
  s.step_max_inertial_number = v.get(Vr::step_max_inertial_number);
  s.step_equilibrium_unbalanced_ratio = v.get(Vr::step_equilibrium_unbalanced_ratio);
  s.shear_form = static_cast<std::int64_t>(v.get(Vr::shear_form));
  s.mass_scaling_max = v.get(Vr::mass_scaling_max);
  s.step_affine_flow = v.get(Vr::step_affine_flow) != 0.0;
  return s;
}

class RveModel final : public sscm::fmi::Model {
 public:
  explicit RveModel(const sscm::fmi::InstanceContext& ctx) : ctx_(ctx) {}

  void initialize(sscm::fmi::Values& v) override {
    make_point(v);
    if (!point_->initialize()) throw sscm::fmi::InvalidValue(point_->reason());
    write(v);
  }

  void do_step(double, double, sscm::fmi::Values& v) override {
    sscm::rve_fmu::PointTargets t;
    t.eps = {v.get(Vr::eps_xx), v.get(Vr::eps_yy), v.get(Vr::eps_zz)};
    // The FMI boundary: MPa variables, SI point.
    t.lateral_Pa = {v.get(Vr::sigma_xx_target_MPa) * 1e6, v.get(Vr::sigma_yy_target_MPa) * 1e6};
    for (double e : t.eps)
      if (!std::isfinite(e) || std::abs(e) > 0.5)
        throw sscm::fmi::InvalidValue("strain input outside [-0.5, 0.5] or not finite");
    const bool ok = point_->step(t);
    write(v);
    if (!ok) throw sscm::fmi::StepDiscarded(point_->reason());
  }

  std::vector<std::byte> save_state() const override {
    return point_ ? point_->save() : std::vector<std::byte>{};
  }

  void restore_state(std::span<const std::byte> bytes, const sscm::fmi::Values& v) override {
    if (bytes.empty()) {
      point_.reset();
      return;
    }
    make_point(v);
    point_->restore(bytes);
  }

 private:
  void make_point(const sscm::fmi::Values& v) {
    sscm::rve_fmu::PointLog log;
    if (ctx_.log_info) log.info = ctx_.log_info;
    if (ctx_.log_warning) log.warning = ctx_.log_warning;
    try {
      point_ = std::make_unique<sscm::rve_fmu::RvePoint>(settings_from(v), log);
    } catch (const std::exception& e) {
      throw sscm::fmi::InvalidValue(e.what());
    }
  }

  void write(sscm::fmi::Values& v) const {
    const auto& o = point_->outputs();
    // The FMI boundary: the point's Pa as the variables' MPa (rve_point.hpp, to_MPa).
    using sscm::rve_fmu::to_MPa;
    v.set(Vr::sigma_xx_MPa, to_MPa(o.sigma_Pa[0]));
    v.set(Vr::sigma_yy_MPa, to_MPa(o.sigma_Pa[1]));
    v.set(Vr::sigma_zz_MPa, to_MPa(o.sigma_Pa[2]));
    v.set(Vr::eps_xx_out, o.eps[0]);
    v.set(Vr::eps_yy_out, o.eps[1]);
    v.set(Vr::eps_zz_out, o.eps[2]);
    v.set(Vr::eps_vol, o.eps_vol);
    v.set(Vr::porosity_now, o.porosity);
    v.set(Vr::broken_grains, static_cast<double>(o.broken_grains));
    v.set(Vr::contacts, static_cast<double>(o.contacts));
    v.set(Vr::grains, static_cast<double>(o.grains));
    v.set(Vr::unbalanced_ratio, o.unbalanced_ratio);
    v.set(Vr::inertial_number, o.inertial_number);
    v.set(Vr::tangent_zz_MPa, o.secant_zz_MPa);  // kept as published (PointOutputs)
    v.set(Vr::particle_steps, o.particle_steps);
    v.set(Vr::status, o.status);
    v.set(Vr::tangent_is_exact, 0.0);  // a secant, see the table
  }

  sscm::fmi::InstanceContext ctx_;
  std::unique_ptr<sscm::rve_fmu::RvePoint> point_;
};

}  // namespace

const sscm::fmi::ModelInfo& sscm_fmu_model_info() { return kInfo; }

std::unique_ptr<sscm::fmi::Model> sscm_fmu_make_model(const sscm::fmi::InstanceContext& ctx) {
  return std::make_unique<RveModel>(ctx);
}
