// Writes modelDescription.xml (FMI 2.0 Co-Simulation) from a ModelInfo: capability flags of the
// shared glue (fmu_glue.cpp), unit definitions for the units used, log categories, the default
// experiment, the variables and the model structure (Outputs, InitialUnknowns by 1-based
// index). Numbers are written in shortest round-trip form.
#include "coupling/fmi2/xml_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

namespace sscm::fmi {
namespace {

std::string escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\t':
        out += "&#9;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string real_text(double x) {
  if (std::isinf(x)) return x > 0 ? "INF" : "-INF";  // xs:double spelling
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

std::string int_text(double x) { return std::to_string(static_cast<long long>(x)); }

std::string attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + escape(value) + "\"";
}

const char* causality_text(Causality c) {
  switch (c) {
    case Causality::parameter:
      return "parameter";
    case Causality::calculated_parameter:
      return "calculatedParameter";
    case Causality::input:
      return "input";
    case Causality::output:
      return "output";
    case Causality::local:
      return "local";
  }
  return "local";
}

const char* variability_text(Variability v) {
  switch (v) {
    case Variability::constant:
      return "constant";
    case Variability::fixed:
      return "fixed";
    case Variability::tunable:
      return "tunable";
    case Variability::discrete:
      return "discrete";
    case Variability::continuous:
      return "continuous";
  }
  return "continuous";
}

const char* initial_text(Initial i) {
  switch (i) {
    case Initial::exact:
      return "exact";
    case Initial::approx:
      return "approx";
    case Initial::calculated:
      return "calculated";
    case Initial::none:
      return "";
  }
  return "";
}

// SI decomposition of the units sscm uses (kg, m, s exponents and factor); others are
// declared by name only.
struct KnownUnit {
  const char* name;
  int kg, m, s;
  double factor;
};
constexpr KnownUnit known_units[] = {
    {"Pa", 1, -1, -2, 1.0}, {"MPa", 1, -1, -2, 1e6}, {"1/Pa", -1, 1, 2, 1.0}, {"1/MPa", -1, 1, 2, 1e-6},
    {"s", 0, 0, 1, 1.0},    {"m", 0, 1, 0, 1.0},     {"mm", 0, 1, 0, 1e-3},   {"kg", 1, 0, 0, 1.0},
    {"N", 1, 1, -2, 1.0},   {"1", 0, 0, 0, 1.0},     {"1/s", 0, 0, -1, 1.0},  {"kg/m3", 1, -3, 0, 1.0},
};

std::string unit_xml(const std::string& name) {
  std::string out = "    <Unit" + attr("name", name);
  for (const KnownUnit& u : known_units) {
    if (name != u.name) continue;
    out += ">\n      <BaseUnit";
    if (u.kg != 0) out += attr("kg", std::to_string(u.kg));
    if (u.m != 0) out += attr("m", std::to_string(u.m));
    if (u.s != 0) out += attr("s", std::to_string(u.s));
    if (u.factor != 1.0) out += attr("factor", real_text(u.factor));
    return out + "/>\n    </Unit>\n";
  }
  return out + "/>\n";
}

}  // namespace

std::string model_description_xml(const ModelInfo& info) {
  check_model_info(info);
  const auto vars = info.variables;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<fmiModelDescription" + attr("fmiVersion", "2.0") + attr("modelName", info.model_name) +
       attr("guid", model_guid(info)) + attr("description", info.description) +
       attr("version", info.version) + attr("generationTool", std::string("sscm ") + info.version) +
       attr("variableNamingConvention", "flat") + attr("numberOfEventIndicators", "0") + ">\n";
  x += "  <CoSimulation" + attr("modelIdentifier", info.model_identifier) +
       attr("canHandleVariableCommunicationStepSize", "true") + attr("canInterpolateInputs", "false") +
       attr("maxOutputDerivativeOrder", "0") + attr("canRunAsynchronuously", "false") +
       attr("canBeInstantiatedOnlyOncePerProcess", "false") +
       attr("canNotUseMemoryManagementFunctions", "true") + attr("canGetAndSetFMUstate", "true") +
       attr("canSerializeFMUstate", "true") + attr("providesDirectionalDerivative", "false") + "/>\n";

  std::vector<std::string> units;
  for (const Variable& v : vars)
    if (v.type == Type::real && v.unit != nullptr && *v.unit != '\0') {
      bool seen = false;
      for (const auto& u : units) seen = seen || u == v.unit;
      if (!seen) units.emplace_back(v.unit);
    }
  if (!units.empty()) {
    x += "  <UnitDefinitions>\n";
    for (const auto& u : units) x += unit_xml(u);
    x += "  </UnitDefinitions>\n";
  }

  x += "  <LogCategories>\n";
  x += "    <Category name=\"logStatusError\" description=\"calls that return fmi2Error or fmi2Fatal\"/>\n";
  x += "    <Category name=\"logStatusDiscard\" description=\"steps the model discarded (fmi2Discard)\"/>\n";
  x += "    <Category name=\"logWarning\" description=\"warnings of the model or the glue\"/>\n";
  x += "    <Category name=\"logInfo\" description=\"progress messages (with debug logging on)\"/>\n";
  x += "  </LogCategories>\n";
  x += "  <DefaultExperiment" + attr("startTime", real_text(info.default_start_time)) +
       attr("stopTime", real_text(info.default_stop_time)) +
       attr("stepSize", real_text(info.default_step_size)) + "/>\n";

  x += "  <ModelVariables>\n";
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const Variable& v = vars[i];
    x += "    <!-- index " + std::to_string(i + 1) + " -->\n";
    x += "    <ScalarVariable" + attr("name", v.name) + attr("valueReference", std::to_string(v.vr));
    if (v.description != nullptr && *v.description != '\0') x += attr("description", v.description);
    x +=
        attr("causality", causality_text(v.causality)) + attr("variability", variability_text(v.variability));
    if (v.initial != Initial::none) x += attr("initial", initial_text(v.initial));
    x += ">\n      ";
    const bool start = has_start(v);
    switch (v.type) {
      case Type::real:
        x += "<Real";
        if (v.unit != nullptr && *v.unit != '\0') x += attr("unit", v.unit);
        if (!std::isnan(v.min)) x += attr("min", real_text(v.min));
        if (!std::isnan(v.max)) x += attr("max", real_text(v.max));
        if (start) x += attr("start", real_text(v.start));
        break;
      case Type::integer:
        x += "<Integer";
        if (!std::isnan(v.min)) x += attr("min", int_text(v.min));
        if (!std::isnan(v.max)) x += attr("max", int_text(v.max));
        if (start) x += attr("start", int_text(v.start));
        break;
      case Type::boolean:
        x += "<Boolean";
        if (start) x += attr("start", v.start != 0.0 ? "true" : "false");
        break;
    }
    x += "/>\n    </ScalarVariable>\n";
  }
  x += "  </ModelVariables>\n";

  // ModelStructure: every output; the initial unknowns are the outputs with initial approx or
  // calculated and all calculated parameters, in index order (FMI 2.0 section 2.2.8).
  std::string outputs, initial_unknowns;
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const Variable& v = vars[i];
    const std::string unknown = "      <Unknown" + attr("index", std::to_string(i + 1)) + "/>\n";
    const Initial in = effective_initial(v);
    if (v.causality == Causality::output) outputs += unknown;
    if ((v.causality == Causality::output && (in == Initial::approx || in == Initial::calculated)) ||
        v.causality == Causality::calculated_parameter)
      initial_unknowns += unknown;
  }
  x += "  <ModelStructure>\n";
  if (!outputs.empty()) x += "    <Outputs>\n" + outputs + "    </Outputs>\n";
  if (!initial_unknowns.empty())
    x += "    <InitialUnknowns>\n" + initial_unknowns + "    </InitialUnknowns>\n";
  x += "  </ModelStructure>\n";
  x += "</fmiModelDescription>\n";
  return x;
}

}  // namespace sscm::fmi
