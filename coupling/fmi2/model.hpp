// The contract between a model (physics, or a continuum law) and the FMI 2.0 Co-Simulation glue
// (coupling/fmi2/fmu_glue.cpp). A model knows nothing of the C ABI: it declares its variables in
// one table (from which modelDescription.xml and the guid are generated), reads parameters and
// inputs from a Values store, writes its outputs there, and saves / restores its own dynamic
// state as bytes. The glue owns lifecycle, Get/Set rules, logging and the exception barrier
// (the split of the Reference-FMUs' model.c and fmi2Functions.c).
//
// One FMU shared object = fmu_glue.cpp + one model source that defines the two functions at the
// bottom (model_info, make_model), both with hidden visibility.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/schema/point_variables.hpp"
#include "dem/common/parameter.hpp"

namespace sscm::fmi {

enum class Type { real, integer, boolean };
enum class Causality { parameter, calculated_parameter, input, output, local };
enum class Variability { constant, fixed, tunable, discrete, continuous };
/// FMI 2.0 `initial`; `none` omits the attribute (inputs, and what FMI forbids it on).
enum class Initial { none, exact, approx, calculated };

/// One ScalarVariable. Values of Integer and Boolean variables are stored as double (exact for
/// 32-bit integers; booleans 0/1). `min`/`max` NaN when not declared.
struct Variable {
  std::uint32_t vr;  // value reference, unique per model
  const char* name;
  Type type;
  Causality causality;
  Variability variability;
  Initial initial;
  double start;      // written as start= when causality/initial allow it
  const char* unit;  // "" for none (Real only); written as a Unit definition
  const char* description;
  double min;
  double max;
};

/// Table builders shared by the models (E: the model's enum class of value references).
/// Parameters are fixed and exact; inputs continuous with no `initial`; outputs and locals
/// calculated, continuous when Real and discrete otherwise (FMI 2.0 section 2.2.7: only Real
/// variables can be continuous), with no unit unless Real.
namespace table {
inline constexpr double none = std::numeric_limits<double>::quiet_NaN();
template <class E>
constexpr Variable parameter(E vr, const char* name, double start, const char* unit, const char* description,
                             double min = none, double max = none, Type type = Type::real) {
  return {static_cast<std::uint32_t>(vr),
          name,
          type,
          Causality::parameter,
          Variability::fixed,
          Initial::exact,
          start,
          unit,
          description,
          min,
          max};
}
template <class E>
constexpr Variable input(E vr, const char* name, double start, const char* unit, const char* description) {
  return {static_cast<std::uint32_t>(vr),
          name,
          Type::real,
          Causality::input,
          Variability::continuous,
          Initial::none,
          start,
          unit,
          description,
          none,
          none};
}
template <class E>
constexpr Variable calculated(E vr, Causality causality, const char* name, const char* unit,
                              const char* description, Type type) {
  return {static_cast<std::uint32_t>(vr),
          name,
          type,
          causality,
          type == Type::real ? Variability::continuous : Variability::discrete,
          Initial::calculated,
          0.0,
          type == Type::real ? unit : "",
          description,
          none,
          none};
}
template <class E>
constexpr Variable output(E vr, const char* name, const char* unit, const char* description,
                          Type type = Type::real) {
  return calculated(vr, Causality::output, name, unit, description, type);
}
template <class E>
constexpr Variable local(E vr, const char* name, const char* unit, const char* description,
                         Type type = Type::real) {
  return calculated(vr, Causality::local, name, unit, description, type);
}

// The same builders for the variables every material point shares (coupling/schema/
// point_variables.hpp): name, unit, description and declared range come from the entry, so the
// three FMUs and the importer cannot drift apart. A model whose own range is narrower than the
// entry's (the RVE's porosity) narrows it with with_range().
template <class E>
constexpr Variable parameter(E vr, const schema::PointVariable& e, double start, Type type = Type::real) {
  return parameter(vr, e.name, start, e.unit, e.description, e.min, e.max, type);
}
template <class E>
constexpr Variable input(E vr, const schema::PointVariable& e, double start) {
  Variable v = input(vr, e.name, start, e.unit, e.description);
  v.min = e.min;
  v.max = e.max;
  return v;
}
template <class E>
constexpr Variable output(E vr, const schema::PointVariable& e, Type type = Type::real) {
  Variable v = output(vr, e.name, e.unit, e.description, type);
  v.min = e.min;
  v.max = e.max;
  return v;
}
/// `v` with its declared range replaced ([min, max]; NaN: none).
constexpr Variable with_range(Variable v, double min, double max) {
  v.min = min;
  v.max = max;
  return v;
}
/// A parameter from its definition (dem/common/parameter.hpp): name, start (the default), unit,
/// description and declared range, so that the FMU, the case files and the column read one
/// definition of each. FMI's min and max are closed: an open end (C_m_per_MPa > 0) is enforced
/// by the model's own check, with the definition's wording.
template <class E>
constexpr Variable parameter_of(E vr, const dem::Parameter& p, Type type = Type::real) {
  return parameter(vr, p.name, p.default_value, p.unit, p.description, p.range.lo, p.range.hi, type);
}
/// A shared variable (point_variables.hpp) with this model's range.
template <class E>
constexpr Variable parameter_of(E vr, const schema::PointVariable& e, double start,
                                const dem::Interval& range) {
  return with_range(parameter(vr, e, start), range.lo, range.hi);
}
}  // namespace table

/// Everything the XML generator and the glue need to know about a model.
struct ModelInfo {
  const char* model_name;        // modelName
  const char* model_identifier;  // the .so file name and the CoSimulation modelIdentifier
  const char* description;
  const char* version;  // project version (SSCM_VERSION)
  std::span<const Variable> variables;
  // Default experiment (written to the XML).
  double default_start_time = 0.0;
  double default_stop_time = 1.0;
  double default_step_size = 0.1;
};

/// The guid both sides agree on: a hash of the model identifier, the version and the variable
/// table (names, value references, types, causalities, variabilities, initial, start), written
/// as {8-4-4-4-12} hex. Changing any variable changes the guid. Implemented in fmu_model.cpp.
std::string model_guid(const ModelInfo& info);

/// The `initial` FMI 2.0 implies when a Variable says Initial::none (table in section 2.2.7):
/// parameters and constants exact, inputs none, everything else calculated.
Initial effective_initial(const Variable& v);
/// Whether FMI requires/allows a start value: inputs, and initial exact or approx.
bool has_start(const Variable& v);
/// Throws std::logic_error naming the variable when the table breaks an FMI 2.0 rule
/// (causality/variability/initial combination, continuous non-Real, duplicate names or value
/// references, start outside [min, max]). Implemented in fmu_model.cpp.
void check_model_info(const ModelInfo& info);

/// Current values of all variables, addressed by value reference (an enum class of the model).
class Values {
 public:
  explicit Values(std::span<const Variable> vars);
  template <class E>
  double get(E vr) const {
    return value_.at(index(static_cast<std::uint32_t>(vr)));
  }
  template <class E>
  void set(E vr, double v) {
    value_.at(index(static_cast<std::uint32_t>(vr))) = v;
  }
  /// Position of a value reference in the table; throws std::out_of_range for an unknown one.
  std::size_t index(std::uint32_t vr) const;
  std::span<const Variable> variables() const { return vars_; }
  std::vector<double>& raw() { return value_; }
  const std::vector<double>& raw() const { return value_; }

 private:
  std::span<const Variable> vars_;
  std::vector<double> value_;
  std::vector<std::pair<std::uint32_t, std::size_t>> sorted_;  // (vr, index), sorted by vr
};

/// A step the model could not complete (breakdown, not quasi-static, ...): fmi2Discard.
struct StepDiscarded : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Bad parameter or input values: fmi2Error with the message (which key, which value, range).
struct InvalidValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Where the instance lives and how to talk to the importer's logger.
struct InstanceContext {
  std::string instance_name;
  std::string resource_dir;  // absolute path of the unpacked resources/ folder ("" if not given)
  std::function<void(const std::string&)> log_info;     // category "logInfo"
  std::function<void(const std::string&)> log_warning;  // category "logWarning"
};

class Model {
 public:
  virtual ~Model() = default;
  /// fmi2ExitInitializationMode: parameters and inputs are set in `v`; set up the model and
  /// write every output (and calculated parameter) into `v`. Throw InvalidValue for bad input.
  virtual void initialize(Values& v) = 0;
  /// fmi2DoStep: advance from `t` by `h` (> 0) with the inputs in `v`; write the outputs.
  /// Throw StepDiscarded when the step cannot be completed; the glue then keeps the instance in
  /// stepFailed (the model's state may be partly advanced: the master restores a saved state).
  /// Values written into `v` before the throw are kept and readable in stepFailed (FMI 2.0
  /// allows fmi2Get* there): write `status` first, so the master learns why.
  virtual void do_step(double t, double h, Values& v) = 0;
  /// The model's dynamic state beyond the values the glue saves (the glue saves all variable
  /// values, the time and the lifecycle phase itself). Bytes only, no pointers: restorable in
  /// another process. Called only after initialize().
  virtual std::vector<std::byte> save_state() const = 0;
  /// Restores what save_state wrote. `v` already holds the saved variable values (parameters
  /// included), so a model in a freshly instantiated FMU can rebuild itself from them.
  virtual void restore_state(std::span<const std::byte> bytes, const Values& v) = 0;
};

}  // namespace sscm::fmi

// Defined once per FMU by its model source (hidden visibility).
const sscm::fmi::ModelInfo& sscm_fmu_model_info();
std::unique_ptr<sscm::fmi::Model> sscm_fmu_make_model(const sscm::fmi::InstanceContext& ctx);
