// modelDescription.xml for an sscm FMU, generated from the model's variable table (model.hpp),
// so the XML, the guid and the shared object cannot drift apart. FMI 2.0.5 section 2.2; the
// element order follows fmi2ModelDescription.xsd.
#pragma once
#include <string>

#include "coupling/fmi2/model.hpp"

namespace sscm::fmi {

/// The complete modelDescription.xml text (UTF-8). Throws std::logic_error when the variable
/// table breaks an FMI rule (check_model_info).
std::string model_description_xml(const ModelInfo& info);

/// The log categories every sscm FMU declares and fmi2SetDebugLogging accepts.
inline constexpr const char* log_categories[] = {"logStatusError", "logStatusDiscard", "logWarning",
                                                 "logInfo"};

}  // namespace sscm::fmi
