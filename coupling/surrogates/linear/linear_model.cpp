// Linear compaction surrogate: the reservoir rock as a linear-elastic material under uniaxial
// strain with compaction coefficient C_m (the classic reservoir-engineering law,
// eps_zz = C_m * (sigma_zz' - sigma_v0), e.g. Geertsma 1973; Fjaer et al. 2008, ch. 12).
// Given the vertical strain from the in-situ state (shortening positive):
//   sigma_zz' = sigma_v0' + eps_zz / C_m,
//   sigma_xx' = sigma_yy' = sigma_h0' + nu / (1 - nu) * (sigma_zz' - sigma_v0')   (uniaxial strain),
//   eps_vol   = eps_zz,  porosity_current = 1 - (1 - porosity) / (1 - eps_vol)   (solid volume conserved),
//   tangent   = d sigma_zz' / d eps_zz = 1 / C_m.
// Effective stresses in MPa, compression positive. Time (s) is ignored: the law is rate
// independent. The shared variables (names, units, descriptions) come from
// coupling/schema/point_variables.hpp, as in the RVE FMU, so a column can swap one for the other;
// there are no DEM outputs (grains, contacts, quasi-static checks): a continuum law has none,
// and zeros would read as a measurement. tangent_is_exact = 1 (1/C_m is the exact derivative);
// status is 0, or 6 (outside_domain) for a step outside the law's domain (uniaxial.hpp: no volume
// or pore space left, tensile effective stress), which is discarded with the reason.
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "coupling/fmi2/model.hpp"
#include "coupling/schema/point_variables.hpp"
#include "coupling/surrogates/parameters.hpp"
#include "coupling/surrogates/uniaxial.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

using namespace sscm::fmi;
namespace schema = sscm::schema;
namespace surrogate = sscm::surrogates::parameter;

enum class Vr : std::uint32_t {
  // parameters (fixed, exact)
  porosity = 1,
  C_m_per_MPa = 2,
  sigma_v0_MPa = 3,
  sigma_h0_MPa = 4,
  poisson_ratio = 5,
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
};

using sscm::fmi::table::output;
using sscm::fmi::table::parameter;

const Variable variables[] = {
    parameter(Vr::porosity, schema::porosity, 0.215),
    table::parameter_of(Vr::C_m_per_MPa, surrogate::C_m_per_MPa),
    parameter(Vr::sigma_v0_MPa, schema::sigma_v0, 35.0),
    parameter(Vr::sigma_h0_MPa, schema::sigma_h0, 22.0),
    table::parameter_of(Vr::poisson_ratio, surrogate::poisson_ratio),
    sscm::fmi::table::input(Vr::eps_zz, schema::eps_zz, 0.0),
    output(Vr::sigma_zz_MPa, schema::sigma_zz),
    output(Vr::sigma_xx_MPa, schema::sigma_xx),
    output(Vr::sigma_yy_MPa, schema::sigma_yy),
    output(Vr::eps_vol, schema::eps_vol),
    output(Vr::porosity_current, schema::porosity_current),
    output(Vr::tangent_zz_MPa, schema::tangent_zz),
    output(Vr::tangent_is_exact, schema::tangent_is_exact, Type::integer),
    output(Vr::status, schema::status, Type::integer),
};

const ModelInfo model_info{
    .model_name = "sscm_linear",
    .model_identifier = "sscm_linear",
    .description =
        "Linear uniaxial-strain compaction law (compaction coefficient C_m), same interface as the RVE",
    .version = SSCM_VERSION,
    .variables = variables,
};

class LinearModel final : public Model {
 public:
  void initialize(Values& v) override {
    const double phi0 = v.get(Vr::porosity);
    const double c_m = v.get(Vr::C_m_per_MPa);
    const double nu = v.get(Vr::poisson_ratio);
    if (!(phi0 > 0.0 && phi0 < 1.0))
      throw InvalidValue("porosity must be in (0, 1); got " + std::to_string(phi0));
    for (const auto& [p, value] :
         {std::pair{surrogate::C_m_per_MPa, c_m}, std::pair{surrogate::poisson_ratio, nu}})
      if (std::string problem = surrogate::out_of_range(p, value); !problem.empty())
        throw InvalidValue(problem);
    // An initial strain outside the domain is bad input, not a step to cut.
    if (std::string why = evaluate(v); !why.empty()) throw InvalidValue("initial " + why);
  }
  void do_step(double, double, Values& v) override {
    // Outside the law's domain (no volume or no pore space left, tensile stress) there is no
    // answer: the master must cut. status is written before the discard: the glue keeps the
    // values, and FMI 2.0 lets the master read them in stepFailed to learn why; the other
    // outputs still describe the last accepted step.
    if (std::string why = evaluate(v); !why.empty()) {
      set_status(v, schema::PointStatus::outside_domain);
      throw StepDiscarded(why);
    }
  }
  // The outputs are a function of parameters and the input, all saved by the glue.
  std::vector<std::byte> save_state() const override { return {}; }
  void restore_state(std::span<const std::byte>, const Values&) override {}

 private:
  // Writes the outputs for the current input and returns "", or returns why the input lies
  // outside the domain (coupling/surrogates/uniaxial.hpp) and writes nothing.
  static std::string evaluate(Values& v) {
    const double eps = v.get(Vr::eps_zz);
    if (std::string why = sscm::surrogates::strain_outside_domain(v.get(Vr::porosity), eps); !why.empty())
      return why;
    const double c_m = v.get(Vr::C_m_per_MPa);
    const double nu = v.get(Vr::poisson_ratio);
    const double sigma_v0 = v.get(Vr::sigma_v0_MPa);
    const double sigma_zz = sigma_v0 + eps / c_m;
    const double sigma_h =
        sscm::surrogates::uniaxial_lateral_stress(v.get(Vr::sigma_h0_MPa), nu, sigma_zz, sigma_v0);
    if (std::string why = sscm::surrogates::stress_outside_domain(eps, sigma_zz, sigma_h); !why.empty())
      return why;
    v.set(Vr::sigma_zz_MPa, sigma_zz);
    v.set(Vr::sigma_xx_MPa, sigma_h);
    v.set(Vr::sigma_yy_MPa, sigma_h);
    v.set(Vr::eps_vol, eps);
    v.set(Vr::porosity_current, sscm::surrogates::porosity_after_strain(v.get(Vr::porosity), eps));
    v.set(Vr::tangent_zz_MPa, 1.0 / c_m);
    v.set(Vr::tangent_is_exact, 1.0);  // 1/C_m is the derivative itself, not an estimate
    set_status(v, schema::PointStatus::ok);
    return {};
  }
  static void set_status(Values& v, schema::PointStatus s) {
    v.set(Vr::status, static_cast<double>(static_cast<std::int32_t>(s)));
  }
};

}  // namespace

const sscm::fmi::ModelInfo& sscm_fmu_model_info() { return model_info; }

std::unique_ptr<sscm::fmi::Model> sscm_fmu_make_model(const sscm::fmi::InstanceContext&) {
  return std::make_unique<LinearModel>();
}
