// Test helper: an FMI 2.0 CS shared object opened with dlopen, all 34 functions resolved by
// name (as an importer does), a logger that records every message, and value references
// looked up by name in the generated modelDescription.xml; and FmuTest, the GoogleTest fixture
// over them that the FMU tests share.
#pragma once
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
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
inline void record_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                          fmi2String category, fmi2String format, ...) {
  char buf[4096];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  static_cast<std::vector<LogRecord>*>(env)->push_back(
      {instance ? instance : "", status, category ? category : "", buf});
}

// SSCM_FMI2_FUNCTIONS: the 34 names, from coupling/fmi2/fmi2_abi.h.
struct FmuApi {
#define SSCM_DECLARE(f) fmi2##f##TYPE* f = nullptr;
  SSCM_FMI2_FUNCTIONS(SSCM_DECLARE)
#undef SSCM_DECLARE
  void* handle = nullptr;
  int resolved = 0;

  explicit FmuApi(const std::string& so) {
    handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) throw std::runtime_error(std::string("dlopen: ") + dlerror());
#define SSCM_RESOLVE(f)                                                 \
  f = reinterpret_cast<fmi2##f##TYPE*>(dlsym(handle, "fmi2" #f));       \
  if (f == nullptr) throw std::runtime_error("missing symbol fmi2" #f); \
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
    if (!std::regex_search(xml, m, std::regex("guid=\"([^\"]+)\"")))
      throw std::runtime_error("no guid in " + path);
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

/// Fixture over one FMU: its .so opened, its modelDescription.xml read, a recording logger, and
/// every instance it creates freed in TearDown. FMU-specific helpers go in the derived fixture.
class FmuTest : public ::testing::Test {
 protected:
  /// `so`: the FMU's shared object; `fmu_dir`: the unpacked FMU (modelDescription.xml, resources/).
  FmuTest(const std::string& so, const std::string& fmu_dir)
      : api(so), md(fmu_dir + "/modelDescription.xml"), resource_uri("file://" + fmu_dir + "/resources/") {}

  FmuApi api;
  ModelDescription md;
  const std::string resource_uri;
  std::vector<LogRecord> log;
  fmi2CallbackFunctions callbacks{record_logger, nullptr, nullptr, nullptr, &log};
  std::vector<fmi2Component> instances;

  void TearDown() override {
    for (auto c : instances) api.FreeInstance(c);
  }
  fmi2Component instantiate(const char* name = "mp", fmi2Boolean logging = fmi2False) {
    fmi2Component c = api.Instantiate(name, fmi2CoSimulation, md.guid.c_str(), resource_uri.c_str(),
                                      &callbacks, fmi2False, logging);
    if (c != nullptr) instances.push_back(c);
    return c;
  }
  void free(fmi2Component c) {
    api.FreeInstance(c);
    instances.erase(std::find(instances.begin(), instances.end(), c));
  }
  fmi2Component initialised(const char* name = "mp") {
    fmi2Component c = instantiate(name);
    EXPECT_NE(c, nullptr);
    EXPECT_EQ(api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
    EXPECT_EQ(api.EnterInitializationMode(c), fmi2OK);
    EXPECT_EQ(api.ExitInitializationMode(c), fmi2OK);
    return c;
  }
  double get(fmi2Component c, const char* name) {
    const fmi2ValueReference vr = md[name];
    double x = -1.0;
    EXPECT_EQ(api.GetReal(c, &vr, 1, &x), fmi2OK) << name;
    return x;
  }
  /// An Integer variable; -1000 when the call fails (the failure is reported).
  fmi2Integer get_integer(fmi2Component c, const char* name) {
    const fmi2ValueReference vr = md[name];
    fmi2Integer x = -1000;
    EXPECT_EQ(api.GetInteger(c, &vr, 1, &x), fmi2OK) << name;
    return x;
  }
  fmi2Status set(fmi2Component c, const char* name, double x) {
    const fmi2ValueReference vr = md[name];
    return api.SetReal(c, &vr, 1, &x);
  }
  /// The Real variables `names`, read in one GetReal call, in that order.
  std::vector<double> get_reals(fmi2Component c, std::initializer_list<const char*> names) {
    std::vector<fmi2ValueReference> vrs;
    for (const char* n : names) vrs.push_back(md[n]);
    std::vector<double> out(vrs.size());
    EXPECT_EQ(api.GetReal(c, vrs.data(), vrs.size(), out.data()), fmi2OK);
    return out;
  }
  /// Whether some logged message contains `text` (the logger must have been called).
  bool logged(const std::string& text) const {
    return std::any_of(log.begin(), log.end(),
                       [&](const LogRecord& r) { return r.message.find(text) != std::string::npos; });
  }
  static bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  }
};

}  // namespace sscm_test
