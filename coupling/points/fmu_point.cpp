// FmuMaterialPoint: the MaterialPoint contract (coupling/material_point.hpp) over an FMI 2.0
// Co-Simulation FMU. The committed state is an fmi2FMUstate; a trial restores it (unless the
// instance is still there), sets eps_zz and takes one fmi2DoStep of dt; fmi2Discard becomes a
// refusal typed by the FMU's `status` output (schema::refusal_of), cut_increment when the FMU
// has none.
#include "coupling/points/fmu_point.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

namespace sscm::coupling {

using importer::Causality;
using importer::FmuError;
using importer::VariableType;

namespace {

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

// A parameter value for a message, to 17 significant digits (1.5 shows as 1.5).
std::string number(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

constexpr const schema::PointVariable* real_outputs[] = {&schema::sigma_zz, &schema::sigma_xx,
                                                         &schema::sigma_yy, &schema::tangent_zz,
                                                         &schema::eps_vol,  &schema::porosity_current};

}  // namespace

FmuMaterialPoint::FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name,
                                   Options options, Uninitialised) {
  if (!fmu) throw std::invalid_argument("FmuMaterialPoint: null Fmu");
  const importer::ModelDescription& md = fmu->model_description();
  // Check the interface before instantiating, so that a wrong FMU fails with one clear message.
  std::vector<std::string> problems;
  auto check = [&](const importer::ScalarVariable* v, std::initializer_list<VariableType> types,
                   Causality causality) {
    if (v->causality != causality) {
      problems.push_back("'" + v->name + "' is " + std::string(to_string(v->causality)) + ", not " +
                         std::string(to_string(causality)));
      return false;
    }
    if (std::find(types.begin(), types.end(), v->type) == types.end()) {
      problems.push_back("'" + v->name + "' has type " + std::string(to_string(v->type)));
      return false;
    }
    return true;
  };
  auto require = [&](const schema::PointVariable& entry, std::initializer_list<VariableType> types,
                     Causality causality) {
    const importer::ScalarVariable* v = md.find(entry.name);
    if (!v) {
      problems.push_back(std::string("no variable '") + entry.name + "'");
      return 0u;
    }
    check(v, types, causality);
    return v->value_reference;
  };
  auto optional = [&](const schema::PointVariable& entry,
                      std::initializer_list<VariableType> types) -> std::optional<std::uint32_t> {
    const importer::ScalarVariable* v = md.find(entry.name);
    if (!v || !check(v, types, Causality::output)) return std::nullopt;
    return v->value_reference;
  };
  eps_zz_vr_ = require(schema::eps_zz, {VariableType::real}, Causality::input);
  for (const auto* entry : real_outputs)
    real_vrs_.push_back(require(*entry, {VariableType::real}, Causality::output));
  status_vr_ = optional(schema::status, {VariableType::integer});
  tangent_exact_vr_ = optional(schema::tangent_is_exact, {VariableType::integer, VariableType::boolean});
  if (tangent_exact_vr_)
    tangent_exact_is_boolean_ = md.find(schema::tangent_is_exact.name)->type == VariableType::boolean;
  // DEM diagnostics: all or nothing.
  const auto broken = optional(schema::broken_grains, {VariableType::integer});
  const auto contacts = optional(schema::contacts, {VariableType::integer});
  const auto unbalanced = optional(schema::unbalanced_ratio, {VariableType::real});
  const auto inertial = optional(schema::inertial_number, {VariableType::real});
  const auto steps = optional(schema::particle_steps, {VariableType::real});
  has_dem_ = broken && contacts && unbalanced && inertial && steps;
  if (has_dem_) {
    dem_int_vrs_ = {*broken, *contacts};
    dem_real_vrs_ = {*unbalanced, *inertial, *steps};
  }
  if (!problems.empty())
    throw FmuError("FMU '" + md.model_name + "' is not a material point: " + join(problems, "; "));
  if (!fmu->co_simulation().can_get_and_set_fmu_state)
    throw FmuError("FMU '" + md.model_name +
                   "' cannot be a material point: no canGetAndSetFMUstate (rollback)");

  importer::InstanceOptions instance_options;
  instance_options.verbose = options.verbose;
  instance_ =
      std::make_unique<importer::Instance>(std::move(fmu), std::move(instance_name), instance_options);
}

FmuMaterialPoint::FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name,
                                   const Parameters& parameters, Options options)
    : FmuMaterialPoint(fmu, std::move(instance_name), options, Uninitialised{}) {
  const importer::ModelDescription& md = fmu->model_description();
  for (const auto& [name, value] : parameters) {
    const importer::ScalarVariable* v = md.find(name);
    if (!v || v->causality != Causality::parameter) {
      const auto known = md.names_with(Causality::parameter);
      throw FmuError("FMU '" + md.model_name +
                     "': " + (v ? "'" + name + "' is not a parameter" : "unknown parameter '" + name + "'") +
                     "; its parameters are: " + (known.empty() ? std::string("(none)") : join(known, ", ")));
    }
    switch (v->type) {
      case VariableType::real:
        instance_->set_real(name, value);
        break;
      case VariableType::integer:
        // Exact, never rounded: the FMU would otherwise run with a value nobody asked for.
        if (!importer::holds_exactly(v->type, value))
          throw FmuError("FMU '" + md.model_name + "': " + name + " is an Integer parameter; " +
                         number(value) + " is not a 32-bit integer");
        instance_->set_integer(name, static_cast<std::int32_t>(value));
        break;
      case VariableType::boolean:
        if (!importer::holds_exactly(v->type, value))
          throw FmuError("FMU '" + md.model_name + "': " + name + " is a Boolean parameter; " +
                         number(value) + " is not 0 or 1");
        instance_->set_boolean(name, value == 1.0);
        break;
      default:
        throw FmuError("FMU '" + md.model_name + "': parameter '" + name + "' has type " +
                       std::string(to_string(v->type)) + ", which a number cannot set");
    }
  }
  // The in-situ state is at eps_zz = 0 whatever the XML's start value says.
  instance_->set_real(std::span(&eps_zz_vr_, 1), std::span<const double>(std::array{0.0}));
  instance_->setup_experiment(0.0);
  instance_->enter_initialization_mode();
  instance_->exit_initialization_mode();
  committed_state_ = instance_->get_state();
  set_committed(read_trial(), 0.0, 0.0);
}

FmuMaterialPoint::~FmuMaterialPoint() = default;

Trial FmuMaterialPoint::read_trial() {
  double reals[std::size(real_outputs)];
  instance_->get_real(real_vrs_, reals);
  Trial t;
  t.response.sigma_v_Pa = reals[0] * 1e6;
  t.response.sigma_h_Pa = 0.5 * (reals[1] + reals[2]) * 1e6;
  t.response.tangent_Pa = reals[3] * 1e6;
  t.response.eps_vol = reals[4];
  t.response.porosity = reals[5];
  if (tangent_exact_vr_) {
    if (tangent_exact_is_boolean_) {
      t.response.tangent_exact = instance_->get_boolean(schema::tangent_is_exact.name);
    } else {
      std::int32_t exact = 0;
      instance_->get_integer(std::span(&*tangent_exact_vr_, 1), std::span(&exact, 1));
      t.response.tangent_exact = exact != 0;
    }
  }
  if (has_dem_) {
    std::int32_t ints[2];
    double dem_reals[3];
    instance_->get_integer(dem_int_vrs_, ints);
    instance_->get_real(dem_real_vrs_, dem_reals);
    t.dem = DemDiagnostics{ints[0], ints[1], dem_reals[0], dem_reals[1], dem_reals[2]};
  }
  return t;
}

Trial FmuMaterialPoint::run_trial(double eps, double, double dt_s) {
  if (!(dt_s > 0.0))
    throw std::invalid_argument("FmuMaterialPoint: an FMU step needs dt_s > 0 (fmi2DoStep); got " +
                                std::to_string(dt_s));
  if (!live_is_committed_) instance_->set_state(*committed_state_);
  live_is_committed_ = false;
  const std::uint64_t log_before = instance_->log_count();
  instance_->set_real(std::span(&eps_zz_vr_, 1), std::span(&eps, 1));
  if (instance_->do_step(committed_time(), dt_s) == importer::StepStatus::discard) {
    Trial t;
    t.refusal = Refusal::cut_increment;
    if (status_vr_) {
      std::int32_t status = 0;
      instance_->get_integer(std::span(&*status_vr_, 1), std::span(&status, 1));
      if (status >= 0 && status <= 6)
        t.refusal = schema::refusal_of(static_cast<schema::PointStatus>(status));
      if (t.refusal == Refusal::none)
        t.refusal = Refusal::cut_increment;  // discarded with status ok: still refused
    }
    const auto lines = instance_->log_since(log_before);
    t.reason = lines.empty()
                   ? "fmi2DoStep returned fmi2Discard at t = " + std::to_string(committed_time()) + " s"
                   : join(lines, "\n");
    t.response = committed().response;
    return t;
  }
  return read_trial();
}

void FmuMaterialPoint::accept(double, double) {
  committed_state_ = instance_->get_state();
  live_is_committed_ = true;
}

std::vector<std::byte> FmuMaterialPoint::save_committed() const {
  return instance_->serialize(*committed_state_);
}

std::unique_ptr<FmuMaterialPoint> FmuMaterialPoint::from_checkpoint(std::shared_ptr<importer::Fmu> fmu,
                                                                    std::string instance_name,
                                                                    std::span<const std::byte> bytes,
                                                                    Options options) {
  const CheckpointHeader h = parse_checkpoint(bytes);
  if (h.kind != "fmu")
    throw FmuError("FmuMaterialPoint::from_checkpoint: a checkpoint of a '" + h.kind +
                   "' point, not of an FMU point");
  std::unique_ptr<FmuMaterialPoint> mp(
      new FmuMaterialPoint(std::move(fmu), std::move(instance_name), options, Uninitialised{}));
  mp->committed_state_ = mp->instance_->deserialize(h.body);
  mp->instance_->set_state(*mp->committed_state_);
  mp->live_is_committed_ = true;
  mp->set_committed(h.committed, h.committed_eps, h.committed_time);
  return mp;
}

}  // namespace sscm::coupling
