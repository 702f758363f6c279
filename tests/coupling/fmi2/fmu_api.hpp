// Test helper: an FMI 2.0 CS shared object opened with dlopen, all 34 functions resolved by
// name (as an importer does), a logger that records every message, and value references
// looked up by name in the generated modelDescription.xml.
#pragma once
#include <dlfcn.h>

#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "coupling/fmi2/fmi2_abi.h"

namespace sscm_test {

struct LogRecord {
  std::string instance;
  fmi2Status status;
  std::string category;
  std::string message;
};

/// Logger with the FMI signature; the component environment is the std::vector<LogRecord>.
inline void record_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                          fmi2String format, ...) {
  char buf[4096];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  static_cast<std::vector<LogRecord>*>(env)->push_back(
      {instance ? instance : "", status, category ? category : "", buf});
}

#define SSCM_FMI2_FUNCTIONS(X)                                                                                  \
  X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance) X(SetupExperiment)       \
  X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset) X(GetReal) X(GetInteger)          \
  X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) \
  X(FreeFMUstate) X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate)                        \
  X(GetDirectionalDerivative) X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep)   \
  X(GetStatus) X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus) X(GetStringStatus)

struct FmuApi {
#define SSCM_DECLARE(f) fmi2##f##TYPE* f = nullptr;
  SSCM_FMI2_FUNCTIONS(SSCM_DECLARE)
#undef SSCM_DECLARE
  void* handle = nullptr;
  int resolved = 0;

  explicit FmuApi(const std::string& so) {
    handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) throw std::runtime_error(std::string("dlopen: ") + dlerror());
#define SSCM_RESOLVE(f)                                                       \
  f = reinterpret_cast<fmi2##f##TYPE*>(dlsym(handle, "fmi2" #f));              \
  if (f == nullptr) throw std::runtime_error("missing symbol fmi2" #f);       \
  ++resolved;
    SSCM_FMI2_FUNCTIONS(SSCM_RESOLVE)
#undef SSCM_RESOLVE
  }
  ~FmuApi() {
    if (handle != nullptr) dlclose(handle);
  }
  FmuApi(const FmuApi&) = delete;
  FmuApi& operator=(const FmuApi&) = delete;
};

/// The few facts a test needs from modelDescription.xml.
struct ModelDescription {
  std::string guid;
  std::map<std::string, fmi2ValueReference> vr;

  explicit ModelDescription(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string xml = ss.str();
    std::smatch m;
    if (!std::regex_search(xml, m, std::regex("guid=\"([^\"]+)\""))) throw std::runtime_error("no guid in " + path);
    guid = m[1];
    const std::regex var("<ScalarVariable name=\"([^\"]+)\" valueReference=\"([0-9]+)\"");
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), var); it != std::sregex_iterator(); ++it)
      vr[(*it)[1]] = static_cast<fmi2ValueReference>(std::stoul((*it)[2]));
  }
  fmi2ValueReference operator[](const std::string& name) const {
    auto it = vr.find(name);
    if (it == vr.end()) throw std::runtime_error("no variable " + name);
    return it->second;
  }
};

}  // namespace sscm_test
