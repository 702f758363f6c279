// The parts of an FMI 2.0 modelDescription.xml that a Co-Simulation importer needs (FMI 2.0.5
// standard, section 2.2): the header attributes, the CoSimulation element and its capability
// flags, DefaultExperiment, and the ScalarVariables with their attributes. Missing optional
// attributes get the standard's defaults (causality local, variability continuous).
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "coupling/importer/error.hpp"

namespace sscm::importer {

enum class VariableType { real, integer, boolean, string, enumeration };
/// Whether `value` is exactly a value of a variable of type `t`: an Integer is a whole number in
/// fmi2Integer's 32-bit range, a Boolean 0 or 1, a Real any number; String and Enumeration none.
/// Masters refuse what is not, rather than round it.
inline bool holds_exactly(VariableType t, double value) {
  switch (t) {
    case VariableType::real:
      return true;
    case VariableType::integer:
      return value == std::floor(value) && value >= -2147483648.0 && value <= 2147483647.0;
    case VariableType::boolean:
      return value == 0.0 || value == 1.0;
    default:
      return false;
  }
}
enum class Causality { parameter, calculated_parameter, input, output, local, independent };
enum class Variability { constant, fixed, tunable, discrete, continuous };
/// `unspecified` when the attribute is absent (the standard then implies one from causality
/// and variability).
enum class Initial { unspecified, exact, approx, calculated };

std::string_view to_string(VariableType);
std::string_view to_string(Causality);
std::string_view to_string(Variability);
std::string_view to_string(Initial);

struct ScalarVariable {
  std::string name;
  std::uint32_t value_reference = 0;
  std::string description;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  Initial initial = Initial::unspecified;
  VariableType type = VariableType::real;
  std::optional<std::string> start;  // as written (decoded); parse with start_value()
  std::string unit;                  // Real only; "" when absent
  std::optional<double> min, max;    // Real/Integer/Enumeration only
  int index = 0;                     // 1-based position in ModelVariables (ModelStructure's index)

  /// The start value as a number (Real, Integer, Enumeration; Boolean "true"/"false"/"1"/"0"
  /// as 1/0); nullopt when there is no start or the type is String.
  std::optional<double> start_value() const;
};

struct CoSimulationCapabilities {
  std::string model_identifier;
  bool needs_execution_tool = false;
  bool can_handle_variable_communication_step_size = false;
  bool can_interpolate_inputs = false;
  int max_output_derivative_order = 0;
  bool can_run_asynchronuously = false;  // sic, the standard's spelling
  bool can_be_instantiated_only_once_per_process = false;
  bool can_not_use_memory_management_functions = false;
  bool can_get_and_set_fmu_state = false;
  bool can_serialize_fmu_state = false;
  bool provides_directional_derivative = false;
};

struct DefaultExperiment {
  std::optional<double> start_time, stop_time, tolerance, step_size;  // s (tolerance: relative)
};

class ModelDescription {
 public:
  /// Parses the XML text; throws ModelDescriptionError (with a line number for XML errors).
  static ModelDescription parse(std::string_view xml_text);
  static ModelDescription from_file(const std::filesystem::path& xml_file);

  std::string fmi_version;  // always "2.0" (anything else is refused)
  std::string model_name;
  std::string guid;
  std::string description;
  std::string generation_tool;
  std::optional<CoSimulationCapabilities> co_simulation;  // nullopt: no CoSimulation element
  bool has_model_exchange = false;
  DefaultExperiment default_experiment;
  std::vector<ScalarVariable> variables;  // in document order

  /// The variable called `name`, or nullptr.
  const ScalarVariable* find(std::string_view name) const;
  /// The variable called `name`; throws FmuError naming it and the model when absent.
  const ScalarVariable& variable(std::string_view name) const;
  /// Names of the variables with the given causality, in document order.
  std::vector<std::string> names_with(Causality causality) const;

 private:
  std::unordered_map<std::string, std::size_t> by_name_;
};

}  // namespace sscm::importer
