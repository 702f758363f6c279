// Linear compaction surrogate: the reservoir rock as a linear-elastic material under uniaxial
// strain with compaction coefficient C_m (the classic reservoir-engineering law,
// eps_zz = C_m * (sigma_zz' - sigma_v0), e.g. Geertsma 1973; Fjaer et al. 2008, ch. 12).
// Given the vertical strain from the in-situ state (shortening positive):
//   sigma_zz' = sigma_v0' + eps_zz / C_m,
//   sigma_xx' = sigma_yy' = sigma_h0' + nu / (1 - nu) * (sigma_zz' - sigma_v0')   (uniaxial strain),
//   eps_vol   = eps_zz,  porosity_current = 1 - (1 - porosity) / (1 - eps_vol)   (solid volume conserved),
//   tangent   = d sigma_zz' / d eps_zz = 1 / C_m.
// Effective stresses in MPa, compression positive. Time (s) is ignored: the law is rate
// independent. Same outputs as the RVE FMU, so a column can swap one for the other.
#include <cmath>
#include <limits>
#include <string>

#include "coupling/fmi2/model.hpp"
#include "coupling/surrogates/uniaxial.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

using namespace sscm::fmi;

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
  broken_grains = 206,
  contacts = 207,
  unbalanced_ratio = 208,
  inertial_number = 209,
};

using sscm::fmi::table::output;
using sscm::fmi::table::parameter;
constexpr double nan = sscm::fmi::table::none;

const Variable variables[] = {
    parameter(Vr::porosity, "porosity", 0.215, "1", "in-situ porosity, in (0, 1)", 0.0, 1.0),
    parameter(Vr::C_m_per_MPa, "C_m_per_MPa", 1e-4, "1/MPa", "uniaxial compaction coefficient, > 0", 0.0, nan),
    parameter(Vr::sigma_v0_MPa, "sigma_v0_MPa", 35.0, "MPa", "in-situ vertical effective stress", nan, nan),
    parameter(Vr::sigma_h0_MPa, "sigma_h0_MPa", 22.0, "MPa", "in-situ horizontal effective stress", nan, nan),
    parameter(Vr::poisson_ratio, "poisson_ratio", 0.2, "1", "drained Poisson ratio, in [0, 0.5)", 0.0, 0.5),
    sscm::fmi::table::input(Vr::eps_zz, "eps_zz", 0.0, "1", "vertical strain from the in-situ state, shortening positive"),
    output(Vr::sigma_zz_MPa, "sigma_zz_MPa", "MPa", "vertical effective stress, compression positive"),
    output(Vr::sigma_xx_MPa, "sigma_xx_MPa", "MPa", "horizontal effective stress (x)"),
    output(Vr::sigma_yy_MPa, "sigma_yy_MPa", "MPa", "horizontal effective stress (y)"),
    output(Vr::eps_vol, "eps_vol", "1", "volumetric strain, shortening positive"),
    output(Vr::porosity_current, "porosity_current", "1", "current porosity"),
    output(Vr::tangent_zz_MPa, "tangent_zz_MPa", "MPa", "d sigma_zz / d eps_zz for a Newton master"),
    output(Vr::broken_grains, "broken_grains", "", "broken grains (always 0: no grains)", Type::integer),
    output(Vr::contacts, "contacts", "", "contacts (always 0: no grains)", Type::integer),
    output(Vr::unbalanced_ratio, "unbalanced_ratio", "1", "unbalanced force ratio (0: exact equilibrium)"),
    output(Vr::inertial_number, "inertial_number", "1", "inertial number (0: quasi-static)"),
};


const ModelInfo model_info{
    .model_name = "sscm_linear",
    .model_identifier = "sscm_linear",
    .description = "Linear uniaxial-strain compaction law (compaction coefficient C_m), same interface as the RVE",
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
    if (!(c_m > 0.0) || !std::isfinite(c_m))
      throw InvalidValue("C_m_per_MPa must be > 0; got " + std::to_string(c_m));
    if (!(nu >= 0.0 && nu < 0.5)) throw InvalidValue("poisson_ratio must be in [0, 0.5); got " + std::to_string(nu));
    if (!(v.get(Vr::eps_zz) < 1.0)) throw InvalidValue("eps_zz must be < 1; got " + std::to_string(v.get(Vr::eps_zz)));
    evaluate(v);
  }
  void do_step(double, double, Values& v) override {
    // A strain of 1 or more would leave no volume: the law has no answer, the master must cut.
    if (!(v.get(Vr::eps_zz) < 1.0))
      throw StepDiscarded("eps_zz = " + std::to_string(v.get(Vr::eps_zz)) + " leaves no volume (must be < 1)");
    evaluate(v);
  }
  // The outputs are a function of parameters and the input, all saved by the glue.
  std::vector<std::byte> save_state() const override { return {}; }
  void restore_state(std::span<const std::byte>, const Values&) override {}

 private:
  static void evaluate(Values& v) {
    const double eps = v.get(Vr::eps_zz);
    const double c_m = v.get(Vr::C_m_per_MPa);
    const double nu = v.get(Vr::poisson_ratio);
    const double sigma_v0 = v.get(Vr::sigma_v0_MPa);
    const double sigma_zz = sigma_v0 + eps / c_m;
    const double sigma_h = sscm::surrogates::uniaxial_lateral_stress(v.get(Vr::sigma_h0_MPa), nu, sigma_zz, sigma_v0);
    v.set(Vr::sigma_zz_MPa, sigma_zz);
    v.set(Vr::sigma_xx_MPa, sigma_h);
    v.set(Vr::sigma_yy_MPa, sigma_h);
    v.set(Vr::eps_vol, eps);
    v.set(Vr::porosity_current, sscm::surrogates::porosity_after_strain(v.get(Vr::porosity), eps));
    v.set(Vr::tangent_zz_MPa, 1.0 / c_m);
    v.set(Vr::broken_grains, 0.0);
    v.set(Vr::contacts, 0.0);
    v.set(Vr::unbalanced_ratio, 0.0);
    v.set(Vr::inertial_number, 0.0);
  }
};

}  // namespace

const sscm::fmi::ModelInfo& sscm_fmu_model_info() { return model_info; }

std::unique_ptr<sscm::fmi::Model> sscm_fmu_make_model(const sscm::fmi::InstanceContext&) {
  return std::make_unique<LinearModel>();
}
