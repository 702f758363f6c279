// FMU loading (dlopen/dlsym) and the Instance wrapper; see fmu.hpp. This file is the C
// boundary of the importer: fmi2Component, fmi2FMUstate and the logger's componentEnvironment
// (void* in the C ABI) appear only here.
#include "coupling/importer/fmu.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <type_traits>

#include "coupling/fmi2/fmi2_abi.h"
#include "coupling/importer/zip.hpp"

static_assert(std::is_same_v<fmi2ValueReference, std::uint32_t>);
static_assert(std::is_same_v<fmi2Real, double>);
static_assert(std::is_same_v<fmi2Integer, std::int32_t>);

namespace sscm::importer {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Fmu

struct Fmu::Api {
  // One pointer per function of SSCM_FMI2_FUNCTIONS (coupling/fmi2/fmi2_abi.h).
#define SSCM_DECLARE(name) fmi2##name##TYPE* name = nullptr;
  SSCM_FMI2_FUNCTIONS(SSCM_DECLARE)
#undef SSCM_DECLARE
};

struct Fmu::TempDir {
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "sscm-fmu-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw FmuError("mkdtemp('" + pattern + "') failed");
    path = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path path;
};

struct Fmu::Library {
  explicit Library(const fs::path& so) : handle(dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL)) {
    if (!handle) {
      const char* why = dlerror();
      throw FmuError("dlopen('" + so.string() + "') failed: " + (why ? why : "unknown reason"));
    }
  }
  ~Library() { dlclose(handle); }
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;

  template <class Function>
  void load(Function*& slot, const char* symbol, std::vector<std::string>& missing) const {
    dlerror();
    void* address = dlsym(handle, symbol);
    if (!address) {
      missing.emplace_back(symbol);
      return;
    }
    slot = reinterpret_cast<Function*>(address);
  }

  void* handle;
};

std::shared_ptr<Fmu> Fmu::open(const fs::path& fmu_or_directory) {
  return std::shared_ptr<Fmu>(new Fmu(fmu_or_directory));
}

Fmu::Fmu(const fs::path& fmu_or_directory) {
  std::error_code ec;
  if (fs::is_directory(fmu_or_directory, ec)) {
    directory_ = fs::canonical(fmu_or_directory);
  } else if (fs::is_regular_file(fmu_or_directory, ec)) {
    temp_dir_ = std::make_unique<TempDir>();
    extract_zip(fmu_or_directory, temp_dir_->path);
    directory_ = fs::canonical(temp_dir_->path);
  } else {
    throw FmuError("no FMU at '" + fmu_or_directory.string() + "' (neither an .fmu file nor a directory)");
  }
  const fs::path xml = directory_ / "modelDescription.xml";
  if (!fs::is_regular_file(xml, ec))
    throw FmuError("'" + fmu_or_directory.string() + "' has no modelDescription.xml at its root");
  model_description_ = ModelDescription::from_file(xml);
  const std::string& model = model_description_.model_name;
  if (!model_description_.co_simulation)
    throw FmuError("FMU '" + model + "' has no CoSimulation element (Model Exchange only?)");

  const std::string& id = model_description_.co_simulation->model_identifier;
  library_path_ = directory_ / "binaries" / "linux64" / (id + ".so");
  if (!fs::is_regular_file(library_path_, ec)) {
    std::string platforms;
    for (const auto& entry : fs::directory_iterator(directory_ / "binaries", ec))
      platforms += (platforms.empty() ? "" : ", ") + entry.path().filename().string();
    throw FmuError("FMU '" + model + "' has no binaries/linux64/" + id +
                   ".so (platforms in binaries/: " + (platforms.empty() ? "none" : platforms) + ")");
  }
  library_ = std::make_unique<Library>(library_path_);

  api_ = std::make_unique<Api>();
  Api& a = *api_;
  std::vector<std::string> missing;
  const Library& l = *library_;
#define SSCM_LOAD(name) l.load(a.name, "fmi2" #name, missing);
  SSCM_FMI2_FUNCTIONS(SSCM_LOAD)
#undef SSCM_LOAD
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw FmuError(library_path_.string() + " lacks FMI 2.0 function(s): " + list);
  }

  const char* version = a.GetVersion();
  if (!version || std::string_view(version) != "2.0")
    throw FmuError(library_path_.string() + ": fmi2GetVersion() returned \"" +
                   (version ? version : "(null)") + "\", expected \"2.0\"");
  const char* platform = a.GetTypesPlatform();
  if (!platform || std::string_view(platform) != "default")
    throw FmuError(library_path_.string() + ": fmi2GetTypesPlatform() returned \"" +
                   (platform ? platform : "(null)") + "\", expected \"default\"");
}

Fmu::~Fmu() = default;

std::string Fmu::resource_uri() const {
  // RFC 3986: keep the unreserved characters and '/', %-escape every other byte.
  static constexpr char hex[] = "0123456789ABCDEF";
  std::string uri = "file://";
  for (const unsigned char c : directory_.string()) {
    const bool unreserved = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                            c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    if (unreserved) {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += hex[c >> 4];
      uri += hex[c & 0xF];
    }
  }
  return uri + "/resources/";
}

// ---------------------------------------------------------------------------------------------
// Instance

namespace {

const char* status_name(fmi2Status s) {
  switch (s) {
    case fmi2OK:
      return "fmi2OK";
    case fmi2Warning:
      return "fmi2Warning";
    case fmi2Discard:
      return "fmi2Discard";
    case fmi2Error:
      return "fmi2Error";
    case fmi2Fatal:
      return "fmi2Fatal";
    case fmi2Pending:
      return "fmi2Pending";
  }
  return "(unknown status)";
}

// Where the logger callback writes: one per instance, passed as componentEnvironment.
struct LogSink {
  std::deque<std::string> lines;
  std::uint64_t total = 0;
  std::size_t max_lines = 1000;
  bool verbose = false;

  void add(std::string line) {
    if (verbose) std::cerr << line << '\n';
    lines.push_back(std::move(line));
    ++total;
    while (lines.size() > max_lines) lines.pop_front();
  }
};

extern "C" void sscm_importer_logger(fmi2ComponentEnvironment environment, fmi2String instance_name,
                                     fmi2Status status, fmi2String category, fmi2String message, ...) {
  // No exception may cross back into the FMU.
  try {
    if (!environment) return;
    std::string text;
    if (message) {
      va_list args;
      va_start(args, message);
      va_list copy;
      va_copy(copy, args);
      const int length = std::vsnprintf(nullptr, 0, message, copy);
      va_end(copy);
      if (length > 0) {
        text.resize(static_cast<std::size_t>(length) + 1);
        std::vsnprintf(text.data(), text.size(), message, args);
        text.resize(static_cast<std::size_t>(length));
      }
      va_end(args);
    }
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    std::string line = std::string("[") + status_name(status) + "] [" + (category ? category : "") + "] " +
                       (instance_name ? instance_name : "") + ": " + text;
    static_cast<LogSink*>(environment)->add(std::move(line));
  } catch (...) {
  }
}

// FMI 2.0 requires memory callbacks unless the FMU declares canNotUseMemoryManagementFunctions.
extern "C" void* sscm_importer_allocate(size_t count, size_t size) { return std::calloc(count, size); }
extern "C" void sscm_importer_free(void* pointer) { std::free(pointer); }

}  // namespace

struct Instance::Core {
  std::shared_ptr<Fmu> fmu;
  const Fmu::Api* api = nullptr;
  std::string name;
  LogSink log;
  fmi2CallbackFunctions callbacks{};  // kept alive: some FMUs keep the pointer (against the standard)
  fmi2Component component = nullptr;
  bool fatal = false;

  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;
  ~Core() {
    // After fmi2Fatal the standard allows no further call, not even fmi2FreeInstance.
    if (component && !fatal) api->FreeInstance(component);
  }

  std::vector<std::string> last_lines(std::size_t count = 20) const {
    const std::size_t n = std::min(count, log.lines.size());
    return {log.lines.end() - static_cast<std::ptrdiff_t>(n), log.lines.end()};
  }

  std::string who() const {
    return "FMU '" + fmu->model_description().model_name + "', instance '" + name + "'";
  }

  void usable() const {
    if (fatal) throw FmuError(who() + ": unusable after an earlier fmi2Fatal", last_lines());
  }

  // fmi2OK and fmi2Warning pass; everything else throws.
  void check(fmi2Status status, const char* function) {
    if (status == fmi2OK || status == fmi2Warning) return;
    if (status == fmi2Fatal) fatal = true;
    throw FmuError(who() + ": " + function + " returned " + status_name(status), last_lines());
  }

  const ScalarVariable& variable(std::string_view var_name, VariableType type) const {
    const ScalarVariable* v = fmu->model_description().find(var_name);
    if (!v) throw FmuError(who() + ": no variable named '" + std::string(var_name) + "'");
    if (v->type != type)
      throw FmuError(who() + ": variable '" + v->name + "' is " + std::string(to_string(v->type)) + ", not " +
                     std::string(to_string(type)));
    return *v;
  }
};

struct Instance::State::Handle {
  std::shared_ptr<Instance::Core> core;
  fmi2FMUstate state = nullptr;

  Handle(std::shared_ptr<Instance::Core> c, fmi2FMUstate s) : core(std::move(c)), state(s) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (state && !core->fatal) core->api->FreeFMUstate(core->component, &state);
  }
};

Instance::State::State(std::unique_ptr<Handle> handle) : handle_(std::move(handle)) {}
Instance::State::State(State&&) noexcept = default;
Instance::State& Instance::State::operator=(State&&) noexcept = default;
Instance::State::~State() = default;

Instance::Instance(std::shared_ptr<Fmu> fmu, std::string instance_name, InstanceOptions options) {
  if (!fmu) throw std::invalid_argument("sscm::importer::Instance: null Fmu");
  auto core = std::make_shared<Core>();
  core->fmu = std::move(fmu);
  core->api = &core->fmu->api();
  core->name = std::move(instance_name);
  core->log.max_lines = std::max<std::size_t>(options.max_log_lines, 1);
  core->log.verbose = options.verbose;
  core->callbacks.logger = &sscm_importer_logger;
  core->callbacks.allocateMemory = &sscm_importer_allocate;
  core->callbacks.freeMemory = &sscm_importer_free;
  core->callbacks.stepFinished = nullptr;
  core->callbacks.componentEnvironment = &core->log;
  const ModelDescription& md = core->fmu->model_description();
  const std::string uri = core->fmu->resource_uri();
  core->component = core->api->Instantiate(core->name.c_str(), fmi2CoSimulation, md.guid.c_str(), uri.c_str(),
                                           &core->callbacks, options.visible ? fmi2True : fmi2False,
                                           options.logging_on ? fmi2True : fmi2False);
  if (!core->component)
    throw FmuError(
        core->who() + ": fmi2Instantiate returned NULL (guid " + md.guid + ", resources " + uri + ")",
        core->last_lines());
  core_ = std::move(core);
}

Instance::~Instance() = default;
Instance::Instance(Instance&&) noexcept = default;
Instance& Instance::operator=(Instance&&) noexcept = default;

Instance::Core& Instance::core() const {
  if (!core_) throw std::logic_error("sscm::importer::Instance used after being moved from");
  core_->usable();
  return *core_;
}

const std::string& Instance::name() const { return core().name; }
const Fmu& Instance::fmu() const { return *core().fmu; }

void Instance::setup_experiment(double start_time, std::optional<double> stop_time,
                                std::optional<double> tolerance) {
  Core& c = core();
  c.check(c.api->SetupExperiment(c.component, tolerance ? fmi2True : fmi2False, tolerance.value_or(0.0),
                                 start_time, stop_time ? fmi2True : fmi2False, stop_time.value_or(0.0)),
          "fmi2SetupExperiment");
}

void Instance::enter_initialization_mode() {
  Core& c = core();
  c.check(c.api->EnterInitializationMode(c.component), "fmi2EnterInitializationMode");
}

void Instance::exit_initialization_mode() {
  Core& c = core();
  c.check(c.api->ExitInitializationMode(c.component), "fmi2ExitInitializationMode");
}

void Instance::terminate() {
  Core& c = core();
  c.check(c.api->Terminate(c.component), "fmi2Terminate");
}

void Instance::reset() {
  Core& c = core();
  c.check(c.api->Reset(c.component), "fmi2Reset");
}

std::uint32_t Instance::value_reference(std::string_view var_name, VariableType type) const {
  return core().variable(var_name, type).value_reference;
}

void Instance::set_real(std::string_view var_name, double value) {
  const std::uint32_t vr = value_reference(var_name, VariableType::real);
  set_real(std::span(&vr, 1), std::span(&value, 1));
}

double Instance::get_real(std::string_view var_name) const {
  const std::uint32_t vr = value_reference(var_name, VariableType::real);
  double value = 0.0;
  get_real(std::span(&vr, 1), std::span(&value, 1));
  return value;
}

void Instance::set_integer(std::string_view var_name, std::int32_t value) {
  const std::uint32_t vr = value_reference(var_name, VariableType::integer);
  set_integer(std::span(&vr, 1), std::span(&value, 1));
}

std::int32_t Instance::get_integer(std::string_view var_name) const {
  const std::uint32_t vr = value_reference(var_name, VariableType::integer);
  std::int32_t value = 0;
  get_integer(std::span(&vr, 1), std::span(&value, 1));
  return value;
}

void Instance::set_boolean(std::string_view var_name, bool value) {
  Core& c = core();
  const fmi2ValueReference vr = c.variable(var_name, VariableType::boolean).value_reference;
  const fmi2Boolean b = value ? fmi2True : fmi2False;
  c.check(c.api->SetBoolean(c.component, &vr, 1, &b), "fmi2SetBoolean");
}

bool Instance::get_boolean(std::string_view var_name) const {
  Core& c = core();
  const fmi2ValueReference vr = c.variable(var_name, VariableType::boolean).value_reference;
  fmi2Boolean b = fmi2False;
  c.check(c.api->GetBoolean(c.component, &vr, 1, &b), "fmi2GetBoolean");
  return b != fmi2False;
}

void Instance::set_string(std::string_view var_name, const std::string& value) {
  Core& c = core();
  const fmi2ValueReference vr = c.variable(var_name, VariableType::string).value_reference;
  const fmi2String s = value.c_str();
  c.check(c.api->SetString(c.component, &vr, 1, &s), "fmi2SetString");
}

std::string Instance::get_string(std::string_view var_name) const {
  Core& c = core();
  const fmi2ValueReference vr = c.variable(var_name, VariableType::string).value_reference;
  fmi2String s = nullptr;
  c.check(c.api->GetString(c.component, &vr, 1, &s), "fmi2GetString");
  return s ? std::string(s) : std::string();
}

namespace {
void check_lengths(std::size_t references, std::size_t values, const char* function) {
  if (references != values)
    throw std::invalid_argument(std::string("sscm::importer::Instance::") + function + ": " +
                                std::to_string(references) + " value references but " +
                                std::to_string(values) + " values");
}
}  // namespace

void Instance::set_real(std::span<const std::uint32_t> vrs, std::span<const double> values) {
  check_lengths(vrs.size(), values.size(), "set_real");
  Core& c = core();
  c.check(c.api->SetReal(c.component, vrs.data(), vrs.size(), values.data()), "fmi2SetReal");
}

void Instance::get_real(std::span<const std::uint32_t> vrs, std::span<double> values) const {
  check_lengths(vrs.size(), values.size(), "get_real");
  Core& c = core();
  c.check(c.api->GetReal(c.component, vrs.data(), vrs.size(), values.data()), "fmi2GetReal");
}

void Instance::set_integer(std::span<const std::uint32_t> vrs, std::span<const std::int32_t> values) {
  check_lengths(vrs.size(), values.size(), "set_integer");
  Core& c = core();
  c.check(c.api->SetInteger(c.component, vrs.data(), vrs.size(), values.data()), "fmi2SetInteger");
}

void Instance::get_integer(std::span<const std::uint32_t> vrs, std::span<std::int32_t> values) const {
  check_lengths(vrs.size(), values.size(), "get_integer");
  Core& c = core();
  c.check(c.api->GetInteger(c.component, vrs.data(), vrs.size(), values.data()), "fmi2GetInteger");
}

StepStatus Instance::do_step(double current_time, double step_size, bool no_set_fmu_state_prior) {
  Core& c = core();
  const fmi2Status s =
      c.api->DoStep(c.component, current_time, step_size, no_set_fmu_state_prior ? fmi2True : fmi2False);
  if (s == fmi2Discard) return StepStatus::discard;
  if (s == fmi2Pending)
    throw FmuError(c.who() + ": fmi2DoStep returned fmi2Pending (asynchronous stepping is not supported)",
                   c.last_lines());
  c.check(s, "fmi2DoStep");
  return StepStatus::ok;
}

double Instance::last_successful_time() const {
  Core& c = core();
  fmi2Real t = 0.0;
  c.check(c.api->GetRealStatus(c.component, fmi2LastSuccessfulTime, &t),
          "fmi2GetRealStatus(fmi2LastSuccessfulTime)");
  return t;
}

bool Instance::terminated() const {
  Core& c = core();
  fmi2Boolean b = fmi2False;
  c.check(c.api->GetBooleanStatus(c.component, fmi2Terminated, &b), "fmi2GetBooleanStatus(fmi2Terminated)");
  return b != fmi2False;
}

Instance::State Instance::get_state() {
  Core& c = core();
  if (!c.fmu->co_simulation().can_get_and_set_fmu_state)
    throw FmuError(c.who() + ": the FMU does not declare canGetAndSetFMUstate");
  fmi2FMUstate state = nullptr;
  c.check(c.api->GetFMUstate(c.component, &state), "fmi2GetFMUstate");
  if (!state) throw FmuError(c.who() + ": fmi2GetFMUstate returned a NULL state", c.last_lines());
  return State(std::make_unique<State::Handle>(core_, state));
}

void Instance::set_state(const State& state) {
  Core& c = core();
  if (!state.handle_) throw std::invalid_argument(c.who() + ": set_state with a moved-from State");
  if (state.handle_->core != core_)
    throw FmuError(c.who() + ": set_state with a state of instance '" + state.handle_->core->name +
                   "' (move states between instances with serialize/deserialize)");
  c.check(c.api->SetFMUstate(c.component, state.handle_->state), "fmi2SetFMUstate");
}

std::vector<std::byte> Instance::serialize(const State& state) const {
  Core& c = core();
  if (!c.fmu->co_simulation().can_serialize_fmu_state)
    throw FmuError(c.who() + ": the FMU does not declare canSerializeFMUstate");
  if (!state.handle_) throw std::invalid_argument(c.who() + ": serialize with a moved-from State");
  if (state.handle_->core != core_)
    throw FmuError(c.who() + ": serialize with a state of instance '" + state.handle_->core->name + "'");
  std::size_t size = 0;
  c.check(c.api->SerializedFMUstateSize(c.component, state.handle_->state, &size),
          "fmi2SerializedFMUstateSize");
  std::vector<std::byte> bytes(size);
  c.check(c.api->SerializeFMUstate(c.component, state.handle_->state,
                                   reinterpret_cast<fmi2Byte*>(bytes.data()), size),
          "fmi2SerializeFMUstate");
  return bytes;
}

Instance::State Instance::deserialize(std::span<const std::byte> bytes) {
  Core& c = core();
  if (!c.fmu->co_simulation().can_serialize_fmu_state)
    throw FmuError(c.who() + ": the FMU does not declare canSerializeFMUstate");
  fmi2FMUstate state = nullptr;
  c.check(c.api->DeSerializeFMUstate(c.component, reinterpret_cast<const fmi2Byte*>(bytes.data()),
                                     bytes.size(), &state),
          "fmi2DeSerializeFMUstate");
  if (!state) throw FmuError(c.who() + ": fmi2DeSerializeFMUstate returned a NULL state", c.last_lines());
  return State(std::make_unique<State::Handle>(core_, state));
}

std::vector<std::string> Instance::log(std::size_t count) const {
  if (!core_) throw std::logic_error("sscm::importer::Instance used after being moved from");
  return core_->last_lines(count);
}

std::uint64_t Instance::log_count() const {
  if (!core_) throw std::logic_error("sscm::importer::Instance used after being moved from");
  return core_->log.total;
}

std::vector<std::string> Instance::log_since(std::uint64_t count) const {
  if (!core_) throw std::logic_error("sscm::importer::Instance used after being moved from");
  const std::uint64_t fresh = core_->log.total > count ? core_->log.total - count : 0;
  return core_->last_lines(static_cast<std::size_t>(fresh));
}

void Instance::set_verbose(bool verbose) {
  if (!core_) throw std::logic_error("sscm::importer::Instance used after being moved from");
  core_->log.verbose = verbose;
}

}  // namespace sscm::importer
