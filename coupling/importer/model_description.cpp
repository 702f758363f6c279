// modelDescription.xml reader; see model_description.hpp. Attribute names and defaults follow
// fmi2ModelDescription.xsd, fmi2ScalarVariable.xsd and fmi2AttributeGroups.xsd.
#include "coupling/importer/model_description.hpp"

#include <array>
#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include "coupling/importer/xml.hpp"

namespace sscm::importer {
namespace {

[[noreturn]] void fail(const xml::Element& at, const std::string& what) {
  throw ModelDescriptionError("modelDescription.xml line " + std::to_string(at.line) + ", <" + at.name +
                              ">: " + what);
}

std::optional<double> parse_double(std::string_view s) {
  // xs:double lexical form, read locale-independently; from_chars takes no leading '+'.
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<double> double_attribute(const xml::Element& e, std::string_view key) {
  const std::string* v = e.attribute(key);
  if (!v) return std::nullopt;
  const auto d = parse_double(*v);
  if (!d) fail(e, "attribute " + std::string(key) + "=\"" + *v + "\" is not a number");
  return d;
}

bool bool_attribute(const xml::Element& e, std::string_view key, bool fallback = false) {
  const std::string* v = e.attribute(key);
  if (!v) return fallback;
  if (*v == "true" || *v == "1") return true;
  if (*v == "false" || *v == "0") return false;
  fail(e, "attribute " + std::string(key) + "=\"" + *v + "\" is not a boolean");
}

std::string string_attribute(const xml::Element& e, std::string_view key) {
  const std::string* v = e.attribute(key);
  return v ? *v : std::string();
}

template <class Enum, std::size_t N>
Enum enum_attribute(const xml::Element& e, std::string_view key, Enum fallback,
                    const std::array<std::pair<std::string_view, Enum>, N>& table) {
  const std::string* v = e.attribute(key);
  if (!v) return fallback;
  for (const auto& [text, value] : table)
    if (text == *v) return value;
  fail(e, "unknown " + std::string(key) + "=\"" + *v + "\"");
}

constexpr std::array<std::pair<std::string_view, Causality>, 6> causalities{{
    {"parameter", Causality::parameter},
    {"calculatedParameter", Causality::calculated_parameter},
    {"input", Causality::input},
    {"output", Causality::output},
    {"local", Causality::local},
    {"independent", Causality::independent},
}};
constexpr std::array<std::pair<std::string_view, Variability>, 5> variabilities{{
    {"constant", Variability::constant},
    {"fixed", Variability::fixed},
    {"tunable", Variability::tunable},
    {"discrete", Variability::discrete},
    {"continuous", Variability::continuous},
}};
constexpr std::array<std::pair<std::string_view, Initial>, 3> initials{{
    {"exact", Initial::exact},
    {"approx", Initial::approx},
    {"calculated", Initial::calculated},
}};
constexpr std::array<std::pair<std::string_view, VariableType>, 5> types{{
    {"Real", VariableType::real},
    {"Integer", VariableType::integer},
    {"Boolean", VariableType::boolean},
    {"String", VariableType::string},
    {"Enumeration", VariableType::enumeration},
}};

template <class Enum, std::size_t N>
std::string_view name_of(Enum value, const std::array<std::pair<std::string_view, Enum>, N>& table) {
  for (const auto& [text, v] : table)
    if (v == value) return text;
  return "?";
}

ScalarVariable parse_variable(const xml::Element& e, int index) {
  ScalarVariable v;
  v.index = index;
  const std::string* name = e.attribute("name");
  if (!name || name->empty()) fail(e, "ScalarVariable without a name");
  v.name = *name;
  const std::string* vr = e.attribute("valueReference");
  if (!vr) fail(e, "ScalarVariable '" + v.name + "' has no valueReference");
  {
    std::uint32_t value = 0;
    const auto [end, ec] = std::from_chars(vr->data(), vr->data() + vr->size(), value);
    if (vr->empty() || ec != std::errc() || end != vr->data() + vr->size())
      fail(e, "ScalarVariable '" + v.name + "': valueReference=\"" + *vr + "\" is not an unsigned int");
    v.value_reference = value;
  }
  v.description = string_attribute(e, "description");
  v.causality = enum_attribute(e, "causality", Causality::local, causalities);
  v.variability = enum_attribute(e, "variability", Variability::continuous, variabilities);
  v.initial = enum_attribute(e, "initial", Initial::unspecified, initials);

  const xml::Element* typed = nullptr;
  for (const xml::Element& c : e.children) {
    for (const auto& [text, t] : types) {
      if (c.name == text) {
        if (typed) fail(e, "ScalarVariable '" + v.name + "' has more than one type element");
        typed = &c;
        v.type = t;
      }
    }
  }
  if (!typed)
    fail(e,
         "ScalarVariable '" + v.name + "' has no type element (Real, Integer, Boolean, String, Enumeration)");
  if (const std::string* s = typed->attribute("start")) v.start = *s;
  v.unit = string_attribute(*typed, "unit");
  if (v.type != VariableType::boolean && v.type != VariableType::string) {
    v.min = double_attribute(*typed, "min");
    v.max = double_attribute(*typed, "max");
  }
  if (v.start && v.type != VariableType::string && v.type != VariableType::boolean && !parse_double(*v.start))
    fail(*typed, "ScalarVariable '" + v.name + "': start=\"" + *v.start + "\" is not a number");
  if (v.start && v.type == VariableType::boolean && *v.start != "true" && *v.start != "false" &&
      *v.start != "1" && *v.start != "0")
    fail(*typed, "ScalarVariable '" + v.name + "': start=\"" + *v.start + "\" is not a boolean");
  return v;
}

}  // namespace

std::string_view to_string(VariableType t) { return name_of(t, types); }
std::string_view to_string(Causality c) { return name_of(c, causalities); }
std::string_view to_string(Variability v) { return name_of(v, variabilities); }
std::string_view to_string(Initial i) {
  return i == Initial::unspecified ? "unspecified" : name_of(i, initials);
}

std::optional<double> ScalarVariable::start_value() const {
  if (!start || type == VariableType::string) return std::nullopt;
  if (type == VariableType::boolean) return (*start == "true" || *start == "1") ? 1.0 : 0.0;
  return parse_double(*start);
}

ModelDescription ModelDescription::parse(std::string_view xml_text) {
  const xml::Element root = xml::parse(xml_text);
  if (root.name != "fmiModelDescription") fail(root, "the root element must be <fmiModelDescription>");
  ModelDescription md;
  md.fmi_version = string_attribute(root, "fmiVersion");
  if (md.fmi_version != "2.0") fail(root, "fmiVersion=\"" + md.fmi_version + "\": only FMI 2.0 is supported");
  md.model_name = string_attribute(root, "modelName");
  md.guid = string_attribute(root, "guid");
  if (md.model_name.empty()) fail(root, "modelName is missing");
  if (md.guid.empty()) fail(root, "guid is missing");
  md.description = string_attribute(root, "description");
  md.generation_tool = string_attribute(root, "generationTool");
  md.has_model_exchange = root.child("ModelExchange") != nullptr;

  if (const xml::Element* cs = root.child("CoSimulation")) {
    CoSimulationCapabilities c;
    c.model_identifier = string_attribute(*cs, "modelIdentifier");
    if (c.model_identifier.empty()) fail(*cs, "modelIdentifier is missing");
    c.needs_execution_tool = bool_attribute(*cs, "needsExecutionTool");
    c.can_handle_variable_communication_step_size =
        bool_attribute(*cs, "canHandleVariableCommunicationStepSize");
    c.can_interpolate_inputs = bool_attribute(*cs, "canInterpolateInputs");
    c.max_output_derivative_order =
        static_cast<int>(double_attribute(*cs, "maxOutputDerivativeOrder").value_or(0.0));
    c.can_run_asynchronuously = bool_attribute(*cs, "canRunAsynchronuously");
    c.can_be_instantiated_only_once_per_process = bool_attribute(*cs, "canBeInstantiatedOnlyOncePerProcess");
    c.can_not_use_memory_management_functions = bool_attribute(*cs, "canNotUseMemoryManagementFunctions");
    c.can_get_and_set_fmu_state = bool_attribute(*cs, "canGetAndSetFMUstate");
    c.can_serialize_fmu_state = bool_attribute(*cs, "canSerializeFMUstate");
    c.provides_directional_derivative = bool_attribute(*cs, "providesDirectionalDerivative");
    md.co_simulation = std::move(c);
  }
  if (const xml::Element* de = root.child("DefaultExperiment")) {
    md.default_experiment.start_time = double_attribute(*de, "startTime");
    md.default_experiment.stop_time = double_attribute(*de, "stopTime");
    md.default_experiment.tolerance = double_attribute(*de, "tolerance");
    md.default_experiment.step_size = double_attribute(*de, "stepSize");
  }
  if (const xml::Element* mv = root.child("ModelVariables")) {
    int index = 0;
    for (const xml::Element& e : mv->children) {
      if (e.name != "ScalarVariable") continue;
      ScalarVariable v = parse_variable(e, ++index);
      if (!md.by_name_.emplace(v.name, md.variables.size()).second)
        fail(e, "two ScalarVariables are named '" + v.name + "'");
      md.variables.push_back(std::move(v));
    }
  }
  return md;
}

ModelDescription ModelDescription::from_file(const std::filesystem::path& xml_file) {
  std::ifstream in(xml_file, std::ios::binary);
  if (!in) throw ModelDescriptionError("cannot open '" + xml_file.string() + "'");
  // The size limit before reading, so that an oversize file is never loaded into memory.
  std::error_code size_error;
  const std::uintmax_t bytes = std::filesystem::file_size(xml_file, size_error);
  if (!size_error && bytes > xml::max_document_bytes)
    throw ModelDescriptionError(xml_file.string() + ": XML: the document has " + std::to_string(bytes) +
                                " bytes; at most " + std::to_string(xml::max_document_bytes) +
                                " are allowed");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse(text.str());
  } catch (const ModelDescriptionError& e) {
    throw ModelDescriptionError(xml_file.string() + ": " + e.message());
  }
}

const ScalarVariable* ModelDescription::find(std::string_view name) const {
  const auto it = by_name_.find(std::string(name));
  return it == by_name_.end() ? nullptr : &variables[it->second];
}

const ScalarVariable& ModelDescription::variable(std::string_view name) const {
  if (const ScalarVariable* v = find(name)) return *v;
  throw FmuError("FMU '" + model_name + "' has no variable named '" + std::string(name) + "'");
}

std::vector<std::string> ModelDescription::names_with(Causality causality) const {
  std::vector<std::string> names;
  for (const ScalarVariable& v : variables)
    if (v.causality == causality) names.push_back(v.name);
  return names;
}

}  // namespace sscm::importer
