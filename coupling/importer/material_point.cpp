// FmuMaterialPoint and MockMaterialPoint; the interface and its call sequence are documented
// in coupling/material_point.hpp.
#include "coupling/material_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include "coupling/importer/fmu.hpp"

namespace sscm::coupling {

using importer::Causality;
using importer::FmuError;
using importer::VariableType;

namespace {

constexpr const char* real_output_names[] = {"sigma_xx_MPa",   "sigma_yy_MPa", "sigma_zz_MPa",
                                             "tangent_zz_MPa", "eps_vol",      "porosity_current"};

void check_dt(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    throw std::invalid_argument("MaterialPoint::step: dt_s must be finite and > 0; got " +
                                std::to_string(dt_s));
}

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

// Serialized point: magic, time, target, then the FMU's bytes.
constexpr char serial_magic[8] = {'S', 'S', 'C', 'M', 'M', 'P', '1', '\0'};
constexpr std::size_t serial_header = sizeof serial_magic + 2 * sizeof(double);

}  // namespace

// ---------------------------------------------------------------------------------------------
// FmuMaterialPoint

class FmuMaterialPoint::FmuState final : public MaterialPoint::State {
 public:
  FmuState(const FmuMaterialPoint* owner, importer::Instance::State state, double time, double target)
      : owner(owner), state(std::move(state)), time(time), target(target) {}
  const FmuMaterialPoint* owner;
  importer::Instance::State state;
  double time;
  double target;
};

FmuMaterialPoint::FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name,
                                   Options options, Uninitialised) {
  if (!fmu) throw std::invalid_argument("FmuMaterialPoint: null Fmu");
  const importer::ModelDescription& md = fmu->model_description();
  // Check the interface before instantiating, so that a wrong FMU fails with one clear message.
  std::vector<std::string> problems;
  auto require = [&](const char* name, std::initializer_list<VariableType> types, Causality causality) {
    const importer::ScalarVariable* v = md.find(name);
    if (!v) {
      problems.push_back(std::string("no variable '") + name + "'");
    } else if (v->causality != causality) {
      problems.push_back("'" + v->name + "' is " + std::string(to_string(v->causality)) + ", not " +
                         std::string(to_string(causality)));
    } else if (std::find(types.begin(), types.end(), v->type) == types.end()) {
      problems.push_back("'" + v->name + "' has type " + std::string(to_string(v->type)));
    }
    return v ? v->value_reference : 0u;
  };
  eps_zz_vr_ = require("eps_zz", {VariableType::real}, Causality::input);
  for (const char* name : real_output_names)
    real_output_vrs_.push_back(require(name, {VariableType::real}, Causality::output));
  broken_grains_vr_ = require("broken_grains", {VariableType::integer}, Causality::output);
  if (!problems.empty())
    throw FmuError("FMU '" + md.model_name + "' is not a material point: " + join(problems, "; "));
  if (!fmu->co_simulation().can_get_and_set_fmu_state)
    throw FmuError("FMU '" + md.model_name +
                   "' cannot be a material point: no canGetAndSetFMUstate (rollback)");
  if (const auto start = md.find("eps_zz")->start_value()) target_ = *start;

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
        instance_->set_integer(name, static_cast<std::int32_t>(std::lround(value)));
        break;
      case VariableType::boolean:
        instance_->set_boolean(name, value != 0.0);
        break;
      default:
        throw FmuError("FMU '" + md.model_name + "': parameter '" + name + "' has type " +
                       std::string(to_string(v->type)) + ", which a number cannot set");
    }
  }
  instance_->setup_experiment(0.0);
  instance_->enter_initialization_mode();
  instance_->exit_initialization_mode();
  read_outputs();
}

FmuMaterialPoint::~FmuMaterialPoint() = default;

void FmuMaterialPoint::read_outputs() {
  double reals[std::size(real_output_names)];
  instance_->get_real(real_output_vrs_, reals);
  std::int32_t broken = 0;
  instance_->get_integer(std::span(&broken_grains_vr_, 1), std::span(&broken, 1));
  outputs_ = PointOutputs{reals[0], reals[1], reals[2], reals[3], reals[4], reals[5], broken};
}

std::unique_ptr<MaterialPoint::State> FmuMaterialPoint::save() const {
  if (failed_) throw std::logic_error("FmuMaterialPoint::save after a refused step: restore() first");
  return std::make_unique<FmuState>(this, instance_->get_state(), time_, target_);
}

void FmuMaterialPoint::restore(const State& state) {
  const auto* s = dynamic_cast<const FmuState*>(&state);
  if (!s || s->owner != this)
    throw std::invalid_argument("FmuMaterialPoint::restore: the state was not saved by this material point");
  instance_->set_state(s->state);
  time_ = s->time;
  target_ = s->target;
  failed_ = false;
  read_outputs();
}

void FmuMaterialPoint::set_eps_zz(double eps_zz) { target_ = eps_zz; }

StepResult FmuMaterialPoint::step(double dt_s) {
  check_dt(dt_s);
  if (failed_) throw std::logic_error("FmuMaterialPoint::step after a refused step: restore() first");
  const std::uint64_t log_before = instance_->log_count();
  instance_->set_real(std::span(&eps_zz_vr_, 1), std::span(&target_, 1));
  if (instance_->do_step(time_, dt_s) == importer::StepStatus::discard) {
    failed_ = true;
    const auto lines = instance_->log_since(log_before);
    return {false, lines.empty() ? "fmi2DoStep returned fmi2Discard at t = " + std::to_string(time_) + " s"
                                 : join(lines, "\n")};
  }
  time_ += dt_s;
  read_outputs();
  return {true, {}};
}

std::vector<std::byte> FmuMaterialPoint::serialize() const {
  if (failed_) throw std::logic_error("FmuMaterialPoint::serialize after a refused step: restore() first");
  const std::vector<std::byte> fmu_bytes = instance_->serialize(instance_->get_state());
  std::vector<std::byte> bytes(serial_header + fmu_bytes.size());
  std::memcpy(bytes.data(), serial_magic, sizeof serial_magic);
  std::memcpy(bytes.data() + sizeof serial_magic, &time_, sizeof(double));
  std::memcpy(bytes.data() + sizeof serial_magic + sizeof(double), &target_, sizeof(double));
  std::copy(fmu_bytes.begin(), fmu_bytes.end(), bytes.begin() + serial_header);
  return bytes;
}

std::unique_ptr<FmuMaterialPoint> FmuMaterialPoint::from_serialized(std::shared_ptr<importer::Fmu> fmu,
                                                                    std::string instance_name,
                                                                    std::span<const std::byte> bytes,
                                                                    Options options) {
  if (bytes.size() < serial_header || std::memcmp(bytes.data(), serial_magic, sizeof serial_magic) != 0)
    throw FmuError("FmuMaterialPoint::from_serialized: not a serialized material point");
  std::unique_ptr<FmuMaterialPoint> mp(
      new FmuMaterialPoint(std::move(fmu), std::move(instance_name), options, Uninitialised{}));
  std::memcpy(&mp->time_, bytes.data() + sizeof serial_magic, sizeof(double));
  std::memcpy(&mp->target_, bytes.data() + sizeof serial_magic + sizeof(double), sizeof(double));
  const importer::Instance::State state = mp->instance_->deserialize(bytes.subspan(serial_header));
  mp->instance_->set_state(state);
  mp->read_outputs();
  return mp;
}

// ---------------------------------------------------------------------------------------------
// MockMaterialPoint

class MockMaterialPoint::MockState final : public MaterialPoint::State {
 public:
  // Plain values: a state of one mock may also be restored into another (or a copy).
  MockState(double time, double target, const PointOutputs& outputs)
      : time(time), target(target), outputs(outputs) {}
  double time;
  double target;
  PointOutputs outputs;
};

MockMaterialPoint::MockMaterialPoint(Law law, PointOutputs initial, double start_time_s)
    : law_(std::move(law)), time_(start_time_s), outputs_(initial) {
  if (!law_) throw std::invalid_argument("MockMaterialPoint: empty law");
}

std::unique_ptr<MaterialPoint::State> MockMaterialPoint::save() const {
  if (failed_) throw std::logic_error("MockMaterialPoint::save after a refused step: restore() first");
  return std::make_unique<MockState>(time_, target_, outputs_);
}

void MockMaterialPoint::restore(const State& state) {
  const auto* s = dynamic_cast<const MockState*>(&state);
  if (!s) throw std::invalid_argument("MockMaterialPoint::restore: not a MockMaterialPoint state");
  time_ = s->time;
  target_ = s->target;
  outputs_ = s->outputs;
  failed_ = false;
}

StepResult MockMaterialPoint::step(double dt_s) {
  check_dt(dt_s);
  if (failed_) throw std::logic_error("MockMaterialPoint::step after a refused step: restore() first");
  ++law_calls_;
  const double t_end = time_ + dt_s;
  std::optional<PointOutputs> next = law_(target_, t_end, outputs_);
  if (!next) {
    failed_ = true;
    return {false, "mock: step refused"};
  }
  time_ = t_end;
  outputs_ = *next;
  return {true, {}};
}

}  // namespace sscm::coupling
