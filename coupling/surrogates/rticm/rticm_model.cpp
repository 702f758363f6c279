// The RTiCM FMU: maps FMI variables to the plain Rticm class (rticm.hpp; Pruiksma et al. 2015,
// NAM 2021 parameters). One input, the total vertical strain eps_zz at the END of the step (the
// column imposes strain, reads stress, like the DEM material point); time in seconds.
//
// Outputs, with sigma = sigma_zz_MPa the effective vertical stress from the model:
//   sigma_xx_MPa = sigma_yy_MPa = sigma_h0 + nu/(1 - nu) (sigma_zz - sigma_v0)  (uniaxial strain,
//                  elastic lateral response; the model itself is one-dimensional)
//   eps_vol = eps_zz (no lateral strain)
//   porosity_current = 1 - (1 - porosity)/(1 - eps_vol)  (solid volume conserved)
//   tangent_zz_MPa = d sigma_zz / d eps_zz of the last step: the consistent step tangent from
//                  CVODE's sensitivity (1/c_md for a short step; before any step, 1/c_md);
//                  tangent_is_exact = 1 (exact for the integrated step, to CVODE's tolerance)
//   status = 0 ok; a discarded step leaves 5 (solver_failure: CVODE gave up) or 6
//                  (outside_domain: the target leaves the domain both surrogates share,
//                  coupling/surrogates/uniaxial.hpp: no volume or pore space left, or a tensile
//                  effective stress), with the reason in the log
// The shared names, units and descriptions come from coupling/schema/point_variables.hpp. There
// are no DEM outputs (grains, contacts, quasi-static checks): a continuum law has none.
//
// The initial value of eps_zz, if not 0, is applied instantaneously (elastic) at initialisation.
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "coupling/fmi2/model.hpp"
#include "coupling/schema/point_variables.hpp"
#include "coupling/surrogates/parameters.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"
#include "coupling/surrogates/uniaxial.hpp"
#include "dem/common/binary.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

using namespace sscm::fmi;
namespace rt = sscm::rticm;
namespace schema = sscm::schema;
namespace surrogate = sscm::surrogates::parameter;

enum class Vr : std::uint32_t {
  // parameters (fixed, exact); 1-5 as in the linear surrogate
  porosity = 1,
  C_m_per_MPa = 2,
  sigma_v0_MPa = 3,
  sigma_h0_MPa = 4,
  poisson_ratio = 5,
  cmd_factor = 10,
  cmref_factor = 11,
  b = 12,
  sigma_ref_rate_MPa_per_yr = 13,
  rtol = 14,
  atol_strain = 15,
  // input
  eps_zz = 100,
  // outputs
  sigma_zz_MPa = 200,
  sigma_xx_MPa = 201,
  sigma_yy_MPa = 202,
  eps_vol = 203,
  porosity_current = 204,
  tangent_zz_MPa = 205,
  // 206-209 were the DEM-only outputs (broken_grains, contacts, unbalanced_ratio,
  // inertial_number), removed; not reused, so an old value reference cannot read something else.
  status = 210,
  tangent_is_exact = 211,
  // locals
  eps_inelastic = 300,
  c_m_per_MPa = 301,
  inelastic_rate_per_s = 302,
  cvode_steps = 303,
};

using sscm::fmi::table::local;
using sscm::fmi::table::output;
using sscm::fmi::table::parameter;

const Variable variables[] = {
    parameter(Vr::porosity, schema::porosity, 0.215),
    table::parameter_of(Vr::C_m_per_MPa, surrogate::C_m_per_MPa),
    table::parameter_of(Vr::cmd_factor, surrogate::cmd_factor),
    table::parameter_of(Vr::cmref_factor, surrogate::cmref_factor),
    table::parameter_of(Vr::b, surrogate::b),
    table::parameter_of(Vr::sigma_ref_rate_MPa_per_yr, surrogate::sigma_ref_rate_MPa_per_yr),
    // sigma_v0 is also the RTiCM reference stress sigma_ref; both in (0, 1000] MPa.
    table::parameter_of(Vr::sigma_v0_MPa, schema::sigma_v0, 35.0, surrogate::kReferenceStressMPa),
    table::parameter_of(Vr::sigma_h0_MPa, schema::sigma_h0, 22.0, surrogate::kReferenceStressMPa),
    table::parameter_of(Vr::poisson_ratio, surrogate::poisson_ratio),
    table::parameter_of(Vr::rtol, surrogate::rtol),
    table::parameter_of(Vr::atol_strain, surrogate::atol_strain),
    sscm::fmi::table::input(Vr::eps_zz, schema::eps_zz, 0.0),
    output(Vr::sigma_zz_MPa, schema::sigma_zz),
    output(Vr::sigma_xx_MPa, schema::sigma_xx),
    output(Vr::sigma_yy_MPa, schema::sigma_yy),
    output(Vr::eps_vol, schema::eps_vol),
    output(Vr::porosity_current, schema::porosity_current),
    output(Vr::tangent_zz_MPa, schema::tangent_zz),
    output(Vr::tangent_is_exact, schema::tangent_is_exact, Type::integer),
    output(Vr::status, schema::status, Type::integer),
    local(Vr::eps_inelastic, "eps_inelastic", "1", "inelastic (secular) strain eps_i"),
    local(Vr::c_m_per_MPa, "c_m_per_MPa", "1/MPa", "the isotach of the state, c_m"),
    local(Vr::inelastic_rate_per_s, "inelastic_rate_per_s", "1/s", "d eps_i / dt at the step end"),
    local(Vr::cvode_steps, "cvode_steps", "", "CVODE internal steps in the last step", Type::integer),
};

const ModelInfo info{
    .model_name = "sscm RTiCM rate-type isotach compaction model",
    .model_identifier = "sscm_rticm",
    .description =
        "Rate-type isotach compaction model (Pruiksma et al. 2015, NAM 2021 parameters), "
        "strain driven, integrated with SUNDIALS CVODE",
    .version = SSCM_VERSION,
    .variables = variables,
    .default_start_time = 0.0,
    .default_stop_time = 30.0 * rt::seconds_per_year,
    .default_step_size = rt::seconds_per_year,
};

constexpr std::uint64_t state_tag = 0x52544943'4d000001ULL;  // "RTICM", format 1

rt::Parameters parameters_from(const Values& v) {
  rt::Parameters p;
  p.compressibility_per_MPa = v.get(Vr::C_m_per_MPa);
  p.cmd_factor = v.get(Vr::cmd_factor);
  p.cmref_factor = v.get(Vr::cmref_factor);
  p.b = v.get(Vr::b);
  p.sigma_ref_rate_MPa_per_yr = v.get(Vr::sigma_ref_rate_MPa_per_yr);
  p.sigma_ref_MPa = v.get(Vr::sigma_v0_MPa);
  p.rtol = v.get(Vr::rtol);
  p.atol_strain = v.get(Vr::atol_strain);
  return p;
}

std::string number(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

// The parameters only the FMU uses (the Rticm class validates its own).
void check_fmu_only_parameters(const Values& v) {
  const double phi = v.get(Vr::porosity);
  if (!(phi > 0.0 && phi < 1.0))
    throw InvalidValue("RTiCM parameter porosity must be in (0, 1); got " + number(phi));
  const double sh = v.get(Vr::sigma_h0_MPa);
  if (!surrogate::kReferenceStressMPa.contains(sh))
    throw InvalidValue("RTiCM parameter sigma_h0_MPa must be in (0, 1000]; got " + number(sh));
  if (std::string problem = surrogate::out_of_range(surrogate::poisson_ratio, v.get(Vr::poisson_ratio));
      !problem.empty())
    throw InvalidValue("RTiCM parameter " + problem);
}

class RticmModel final : public Model {
 public:
  void initialize(Values& v) override {
    check_fmu_only_parameters(v);
    // An initial strain outside the domain is bad input, not a step to cut.
    if (std::string why = sscm::surrogates::strain_outside_domain(v.get(Vr::porosity), v.get(Vr::eps_zz));
        !why.empty())
      throw InvalidValue("initial " + why);
    try {
      model_.emplace(parameters_from(v));
      if (v.get(Vr::eps_zz) != 0.0) model_->impose_instantaneous_strain(v.get(Vr::eps_zz));
    } catch (const rt::InvalidParameter& e) {
      throw InvalidValue(e.what());
    } catch (const std::invalid_argument& e) {
      throw InvalidValue(e.what());
    } catch (const rt::StepFailure& e) {
      throw InvalidValue(e.what());  // an initial strain outside the domain is bad input
    }
    if (std::string why = stress_outside_domain(v); !why.empty()) throw InvalidValue("initial " + why);
    write_outputs(v);
  }

  void do_step(double /*t*/, double h, Values& v) override {
    // The domain the linear surrogate shares (uniaxial.hpp): a strain that leaves no volume or
    // pore space is refused before CVODE sees it; a step whose end state has a tensile lateral
    // stress is undone (the RTiCM class itself refuses a tensile vertical one).
    const double eps = v.get(Vr::eps_zz);
    if (std::string why = sscm::surrogates::strain_outside_domain(v.get(Vr::porosity), eps); !why.empty()) {
      set_status(v, schema::PointStatus::outside_domain);
      throw StepDiscarded("RTiCM: " + why);
    }
    const rt::State before = model_->state();
    try {
      model_->step(eps, h);
    } catch (const rt::StepFailure& e) {
      // Written before the discard: the glue keeps the values, and FMI 2.0 lets the master read
      // them in stepFailed. The other outputs still describe the unchanged state (the step
      // leaves it as it was), which is what they are.
      set_status(v, e.cause == rt::StepFailure::Cause::solver ? schema::PointStatus::solver_failure
                                                              : schema::PointStatus::outside_domain);
      throw StepDiscarded(e.what());
    } catch (const std::invalid_argument& e) {
      throw InvalidValue(e.what());
    }
    if (std::string why = stress_outside_domain(v); !why.empty()) {
      model_->set_state(before);
      set_status(v, schema::PointStatus::outside_domain);
      throw StepDiscarded("RTiCM: " + why);
    }
    write_outputs(v);
  }

  std::vector<std::byte> save_state() const override {
    dem::common::ByteWriter w;
    w.tag(state_tag);
    w.put(model_->state());
    return w.take();
  }

  void restore_state(std::span<const std::byte> bytes, const Values& v) override {
    dem::common::ByteReader r(bytes);
    r.expect_tag(state_tag, "an RTiCM state (format 1)");
    const auto s = r.get<rt::State>();
    if (!r.at_end()) throw std::runtime_error("RTiCM state: trailing bytes");
    // A fresh instance (or one whose parameters the saved values change) rebuilds the model.
    const rt::Parameters p = parameters_from(v);
    if (!model_ || !same(model_->parameters(), p)) model_.emplace(p);
    model_->set_state(s);
  }

 private:
  static bool same(const rt::Parameters& a, const rt::Parameters& b) {
    return a.compressibility_per_MPa == b.compressibility_per_MPa && a.cmd_factor == b.cmd_factor &&
           a.cmref_factor == b.cmref_factor && a.b == b.b &&
           a.sigma_ref_rate_MPa_per_yr == b.sigma_ref_rate_MPa_per_yr && a.sigma_ref_MPa == b.sigma_ref_MPa &&
           a.rtol == b.rtol && a.atol_strain == b.atol_strain;
  }

  // Why the model's state lies outside the shared domain (uniaxial.hpp), or "".
  std::string stress_outside_domain(const Values& v) const {
    const double sigma = model_->sigma_MPa();
    const double sigma_h = sscm::surrogates::uniaxial_lateral_stress(
        v.get(Vr::sigma_h0_MPa), v.get(Vr::poisson_ratio), sigma, v.get(Vr::sigma_v0_MPa));
    return sscm::surrogates::stress_outside_domain(model_->eps(), sigma, sigma_h);
  }

  void write_outputs(Values& v) const {
    const rt::Rticm& m = *model_;
    const double sigma = m.sigma_MPa();
    const double nu = v.get(Vr::poisson_ratio);
    const double sigma_h = sscm::surrogates::uniaxial_lateral_stress(v.get(Vr::sigma_h0_MPa), nu, sigma,
                                                                     v.get(Vr::sigma_v0_MPa));
    const double eps_vol = m.eps();
    v.set(Vr::sigma_zz_MPa, sigma);
    v.set(Vr::sigma_xx_MPa, sigma_h);
    v.set(Vr::sigma_yy_MPa, sigma_h);
    v.set(Vr::eps_vol, eps_vol);
    v.set(Vr::porosity_current, sscm::surrogates::porosity_after_strain(v.get(Vr::porosity), eps_vol));
    v.set(Vr::tangent_zz_MPa, m.tangent_MPa());
    v.set(Vr::tangent_is_exact, 1.0);  // CVODE's sensitivity of the step, not a secant
    set_status(v, schema::PointStatus::ok);
    v.set(Vr::eps_inelastic, m.eps_inelastic());
    v.set(Vr::c_m_per_MPa, m.c_m());
    v.set(Vr::inelastic_rate_per_s, m.inelastic_rate_per_s());
    v.set(Vr::cvode_steps, static_cast<double>(m.last_step_stats().internal_steps));
  }

  static void set_status(Values& v, schema::PointStatus s) {
    v.set(Vr::status, static_cast<double>(static_cast<std::int32_t>(s)));
  }

  std::optional<rt::Rticm> model_;
};

}  // namespace

const sscm::fmi::ModelInfo& sscm_fmu_model_info() { return info; }

std::unique_ptr<sscm::fmi::Model> sscm_fmu_make_model(const sscm::fmi::InstanceContext& /*ctx*/) {
  return std::make_unique<RticmModel>();
}
