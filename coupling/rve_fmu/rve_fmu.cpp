// The sscm_rve FMU: the variable table and the thin mapping between value references and the
// RvePoint (rve_point.hpp), which knows nothing of FMI. Time is in seconds and plays no role:
// the sample is quasi-static, each fmi2DoStep drives the walls to the step's strain targets and
// equilibrates, whatever the step size.
//
// The parameters are the point's settings table (point_fields.hpp): one variable per entry, with
// its definition's name, start (the default), unit, description and range, so that the FMU, the
// lab's case files and the column take the same keys. The inputs and outputs every material
// point shares (eps_zz, the stresses, eps_vol, porosity_current, the tangent, status and the DEM
// outputs) take their names, units and descriptions from coupling/schema/point_variables.hpp
// (so do the in-situ stresses, through point_fields.hpp). tangent_zz_MPa is a
// secant (of the last step; after initialisation, of a rolled-back 1e-4 probe), so
// tangent_is_exact = 0. status is the dem::rve::Status of the last drive, written before a
// discarded step is reported, so a master reads the failing status in stepFailed.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <vector>

#include "coupling/fmi2/model.hpp"
#include "coupling/rve_fmu/point_fields.hpp"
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

// Value references: the parameters are 1 + their index in kPointFields (point_fields.hpp, where
// new ones go at the end); inputs from 100, outputs from 200.
enum class Vr : std::uint32_t {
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

using sscm::fmi::table::input;
using sscm::fmi::table::output;
using sscm::fmi::table::parameter_of;  // from a definition: FMU, case files and column read one
using sscm::rve_fmu::kPointFields;

constexpr double kLargestInteger = 2147483647.0;

constexpr std::uint32_t parameter_vr(std::size_t index) { return static_cast<std::uint32_t>(index + 1); }

sscm::fmi::Type fmi_type(dem::ValueType t) {
  switch (t) {
    case dem::ValueType::integer:
      return Type::integer;
    case dem::ValueType::boolean:
      return Type::boolean;
    case dem::ValueType::real:
      break;
  }
  return Type::real;
}

// The parameters, one per entry of kPointFields: name, start (the default), unit, description
// and range from its definition (booleans have no range in FMI).
std::vector<Variable> make_variables() {
  std::vector<Variable> v;
  for (std::size_t i = 0; i < std::size(kPointFields); ++i) {
    const auto& f = kPointFields[i].field;
    Variable var = parameter_of(parameter_vr(i), *f.parameter, fmi_type(f.type()));
    if (f.type() == dem::ValueType::boolean) var.min = var.max = nan_;
    // A derived default's sentinel (point_fields.hpp) lies below the range: the declared min
    // includes it, and the point's own check refuses the rest of what lies between.
    if (!std::isnan(kPointFields[i].derived)) var.min = std::min(var.min, kPointFields[i].derived);
    // An fmi2Integer is 32 bits: an unbounded count ends at its largest value.
    if (f.type() == dem::ValueType::integer && !(var.max <= kLargestInteger)) var.max = kLargestInteger;
    v.push_back(var);
  }
  const Variable rest[] = {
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
  v.insert(v.end(), std::begin(rest), std::end(rest));
  return v;
}

const std::vector<Variable>& variables() {
  static const std::vector<Variable> v = make_variables();
  return v;
}

const sscm::fmi::ModelInfo kInfo{
    "sscm_rve",
    "sscm_rve",
    "DEM digital sample of Slochteren sandstone with the SSCM contact model (Mehranpour et al. 2021) as a "
    "strain-driven material point: consolidated to the in-situ effective stresses at initialisation, then "
    "each step "
    "drives the walls quasi-statically to the strain targets",
    SSCM_VERSION,
    variables(),
    0.0,
    1.0,
    0.1,
};

sscm::rve_fmu::PointSettings settings_from(const sscm::fmi::Values& v) {
  sscm::rve_fmu::PointSettings s;
  for (std::size_t i = 0; i < std::size(kPointFields); ++i)
    kPointFields[i].field.set(s, v.get(static_cast<Vr>(parameter_vr(i))));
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
