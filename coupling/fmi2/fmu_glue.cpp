// The FMI 2.0 Co-Simulation C ABI shared by every sscm FMU (FMI 2.0.5 sections 2.1 and 4): the
// 34 exported functions, the lifecycle state machine (section 4.2.4), the Get/Set rules by
// state, logging, FMU states and their serialization, and the exception barrier. The physics is
// behind sscm::fmi::Model (model.hpp); this file never knows which model it wraps.
//
// Decisions the standard leaves open (see also the notes at each function):
// - A call out of order, an unknown value reference, a wrong type, a value outside [min, max] or
//   an fmi2Boolean other than fmi2True (1) / fmi2False (0) returns fmi2Error with the reason
//   logged and changes nothing: the instance stays usable.
// - fmi2ExitInitializationMode when the model's initialize() throws: the model object is
//   discarded, a fresh one is made, the instance stays in Initialization Mode and returns
//   fmi2Error with the message, so the master can correct parameters and call Exit again.
// - fmi2DoStep: StepDiscarded -> fmi2Discard and stepFailed, keeping the values the model wrote
//   before throwing (its `status` output, readable with fmi2Get* in stepFailed); any other
//   exception from the model -> fmi2Error and the "error" state (only Get*, status,
//   SetFMUstate, Reset, FreeInstance).
// - An exception that is not a std::exception -> fmi2Fatal; then only fmi2FreeInstance works.
// - fmi2GetBooleanStatus(fmi2Terminated) is fmi2True in the terminated state and after a
//   discarded step (stepFailed), fmi2False otherwise; restoring a state restores it.
// - fmi2GetString/SetString: there are no String variables; nvr == 0 is fmi2OK, otherwise
//   fmi2Error naming the value reference.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include "coupling/fmi2/fmi2_abi.h"
#include "coupling/fmi2/model.hpp"
#include "coupling/fmi2/xml_writer.hpp"
#include "dem/common/binary.hpp"

#define SSCM_FMI2_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using namespace sscm::fmi;

enum class Phase : std::uint32_t {
  instantiated,
  initialization_mode,
  step_complete,
  step_failed,
  terminated,
  error,
  fatal,
};

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::instantiated:
      return "instantiated";
    case Phase::initialization_mode:
      return "initializationMode";
    case Phase::step_complete:
      return "stepComplete";
    case Phase::step_failed:
      return "stepFailed";
    case Phase::terminated:
      return "terminated";
    case Phase::error:
      return "error";
    case Phase::fatal:
      return "fatal";
  }
  return "unknown";
}

constexpr unsigned bit(Phase p) { return 1u << static_cast<unsigned>(p); }
// Phase masks of the FMI 2.0 CS state machine (section 4.2.4, table of allowed calls).
constexpr unsigned any_live = bit(Phase::instantiated) | bit(Phase::initialization_mode) |
                              bit(Phase::step_complete) | bit(Phase::step_failed) | bit(Phase::terminated) |
                              bit(Phase::error);
constexpr unsigned can_get = bit(Phase::initialization_mode) | bit(Phase::step_complete) |
                             bit(Phase::step_failed) | bit(Phase::terminated) | bit(Phase::error);
constexpr unsigned can_set =
    bit(Phase::instantiated) | bit(Phase::initialization_mode) | bit(Phase::step_complete);
constexpr unsigned can_status = bit(Phase::step_complete) | bit(Phase::step_failed) | bit(Phase::terminated);
constexpr unsigned can_save = bit(Phase::instantiated) | bit(Phase::initialization_mode) |
                              bit(Phase::step_complete) | bit(Phase::step_failed) | bit(Phase::terminated);

/// A usage error found by the glue before anything changed: fmi2Error, state unchanged.
struct Misuse : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr char state_magic[8] = {'S', 'S', 'C', 'M', 'F', 'M', 'U', '1'};
constexpr std::uint64_t instance_magic = 0x5353434d464d5532ULL;  // "SSCMFMU2"

/// Everything fmi2GetFMUstate saves (no pointers: it serializes as is).
struct SavedState {
  Phase phase = Phase::instantiated;
  bool initialised = false;
  double time = 0.0;
  double start_time = 0.0;
  bool stop_time_defined = false;
  double stop_time = 0.0;
  double last_successful_time = 0.0;
  fmi2Status last_step_status = fmi2OK;
  std::vector<double> values;
  std::vector<std::byte> model_bytes;  // Model::save_state(), only when initialised
};

// Shortest text that reads back to the same double (0.7, not 0.69999999999999996).
std::string number(double x) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

class Instance {
 public:
  Instance(const char* name, const fmi2CallbackFunctions& cb, bool logging_on, std::string resource_dir)
      : callbacks_(cb),
        name_(name),
        info_(sscm_fmu_model_info()),
        guid_(model_guid(info_)),
        values_(info_.variables),
        info_on_(logging_on) {
    context_.instance_name = name_;
    context_.resource_dir = std::move(resource_dir);
    context_.log_info = [this](const std::string& m) { log_info(m); };
    context_.log_warning = [this](const std::string& m) { log_warning(m); };
    model_ = sscm_fmu_make_model(context_);
  }

  std::uint64_t magic = instance_magic;

  // ---- logging (never throws) ----
  void log(fmi2Status status, const char* category, const std::string& message) noexcept {
    if (callbacks_.logger == nullptr) return;
    callbacks_.logger(callbacks_.componentEnvironment, name_.c_str(), status, category, "%s",
                      message.c_str());
  }
  void log_error(const std::string& m) noexcept {
    if (error_on_) log(fmi2Error, "logStatusError", m);
  }
  void log_fatal(const std::string& m) noexcept {
    if (error_on_) log(fmi2Fatal, "logStatusError", m);
  }
  void log_discard(const std::string& m) noexcept {
    if (discard_on_) log(fmi2Discard, "logStatusDiscard", m);
  }
  void log_warning(const std::string& m) noexcept {
    if (warning_on_) log(fmi2Warning, "logWarning", m);
  }
  void log_info(const std::string& m) noexcept {
    if (info_on_) log(fmi2OK, "logInfo", m);
  }

  void require(unsigned mask, const char* fn) const {
    if ((mask & bit(phase_)) == 0) throw Misuse(std::string(fn) + " called in state " + phase_name(phase_));
  }

  // ---- common functions ----
  void set_debug_logging(bool on, std::size_t n, const fmi2String categories[]) {
    if (n == 0) {
      info_on_ = on;
      return;
    }
    if (categories == nullptr) throw Misuse("fmi2SetDebugLogging: categories is NULL with nCategories > 0");
    bool* flags[] = {&error_on_, &discard_on_, &warning_on_, &info_on_};
    std::vector<bool*> chosen;
    for (std::size_t i = 0; i < n; ++i) {
      const char* c = categories[i] == nullptr ? "" : categories[i];
      bool found = false;
      for (std::size_t k = 0; k < std::size(log_categories); ++k)
        if (std::strcmp(c, log_categories[k]) == 0) {
          chosen.push_back(flags[k]);
          found = true;
        }
      if (!found) throw Misuse(std::string("fmi2SetDebugLogging: unknown log category \"") + c + "\"");
    }
    for (bool* f : chosen) *f = on;
  }

  void setup_experiment(bool tolerance_defined, double tolerance, double start, bool stop_defined,
                        double stop) {
    require(bit(Phase::instantiated), "fmi2SetupExperiment");
    if (!std::isfinite(start))
      throw Misuse("fmi2SetupExperiment: startTime " + number(start) + " is not finite");
    if (stop_defined && !(stop >= start))
      throw Misuse("fmi2SetupExperiment: stopTime " + number(stop) + " before startTime " + number(start));
    if (tolerance_defined)
      log_info("tolerance " + number(tolerance) + " ignored (no internal error control)");
    start_time_ = start;
    time_ = start;
    last_successful_time_ = start;
    stop_time_defined_ = stop_defined;
    stop_time_ = stop;
  }

  void enter_initialization_mode() {
    require(bit(Phase::instantiated), "fmi2EnterInitializationMode");
    phase_ = Phase::initialization_mode;
  }

  void exit_initialization_mode() {
    require(bit(Phase::initialization_mode), "fmi2ExitInitializationMode");
    try {
      model_->initialize(values_);
    } catch (const std::exception& e) {
      // Stay in Initialization Mode with a fresh model so the master may fix values and retry.
      model_ = sscm_fmu_make_model(context_);
      throw Misuse(std::string("fmi2ExitInitializationMode: model initialisation failed: ") + e.what());
    }
    phase_ = Phase::step_complete;
    initialised_ = true;
    time_ = start_time_;
    last_successful_time_ = start_time_;
    last_step_status_ = fmi2OK;
    log_info("initialised at t = " + number(time_));
  }

  void terminate() {
    require(bit(Phase::step_complete) | bit(Phase::step_failed), "fmi2Terminate");
    phase_ = Phase::terminated;
  }

  void reset() {
    require(any_live, "fmi2Reset");
    auto fresh = sscm_fmu_make_model(context_);
    model_ = std::move(fresh);
    values_ = Values(info_.variables);
    phase_ = Phase::instantiated;
    initialised_ = false;
    time_ = start_time_ = last_successful_time_ = 0.0;
    stop_time_defined_ = false;
    stop_time_ = 0.0;
    last_step_status_ = fmi2OK;
  }

  // ---- values ----
  const Variable& variable(fmi2ValueReference vr, Type type, const char* fn) const {
    std::size_t i;
    try {
      i = values_.index(vr);
    } catch (const std::out_of_range&) {
      throw Misuse(std::string(fn) + ": unknown value reference " + std::to_string(vr));
    }
    const Variable& v = info_.variables[i];
    if (v.type != type)
      throw Misuse(std::string(fn) + ": variable " + v.name + " (value reference " + std::to_string(vr) +
                   ") has another type");
    return v;
  }

  template <class T>
  void get(const fmi2ValueReference vr[], std::size_t n, T out[], Type type, const char* fn) {
    require(can_get, fn);
    if (n == 0) return;
    if (vr == nullptr || out == nullptr) throw Misuse(std::string(fn) + ": NULL array with nvr > 0");
    for (std::size_t k = 0; k < n; ++k) variable(vr[k], type, fn);  // check all before writing
    for (std::size_t k = 0; k < n; ++k) {
      const double x = values_.raw()[values_.index(vr[k])];
      if constexpr (std::is_same_v<T, fmi2Real>)
        out[k] = x;
      else if (type == Type::boolean)
        out[k] = x != 0.0 ? fmi2True : fmi2False;
      else
        out[k] = static_cast<T>(x);
    }
  }

  template <class T>
  void set(const fmi2ValueReference vr[], std::size_t n, const T in[], Type type, const char* fn) {
    require(can_set, fn);
    if (n == 0) return;
    if (vr == nullptr || in == nullptr) throw Misuse(std::string(fn) + ": NULL array with nvr > 0");
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Variable& v = variable(vr[k], type, fn);
      check_settable(v, fn);
      // FMI 2.0 section 2.1.2: an fmi2Boolean is fmi2True (1) or fmi2False (0); another value
      // is a master's mistake (a Real or an Integer passed as Boolean), not a truth value.
      if (type == Type::boolean && in[k] != fmi2True && in[k] != fmi2False)
        throw InvalidValue(std::string(fn) + ": variable " + v.name + " = " +
                           number(static_cast<double>(in[k])) +
                           " is not a Boolean (fmi2True = 1 or fmi2False = 0)");
      x[k] = static_cast<double>(in[k]);
      if (std::isnan(x[k]))
        throw InvalidValue(std::string(fn) + ": variable " + v.name + " = nan is not a number");
      const bool below = !std::isnan(v.min) && x[k] < v.min;
      const bool above = !std::isnan(v.max) && x[k] > v.max;
      if (below || above)
        throw InvalidValue("variable " + std::string(v.name) + " = " + number(x[k]) + " outside [" +
                           (std::isnan(v.min) ? std::string("-inf") : number(v.min)) + ", " +
                           (std::isnan(v.max) ? std::string("inf") : number(v.max)) + "]");
    }
    for (std::size_t k = 0; k < n; ++k) values_.raw()[values_.index(vr[k])] = x[k];  // all or nothing
  }

  void check_settable(const Variable& v, const char* fn) const {
    const bool param = v.causality == Causality::parameter;
    const bool input = v.causality == Causality::input;
    const std::string who = std::string(fn) + ": variable " + v.name;
    if (v.variability == Variability::constant) throw Misuse(who + " is a constant");
    if (!param && !input) throw Misuse(who + " is not a parameter or an input and cannot be set");
    if (phase_ == Phase::step_complete && param && v.variability != Variability::tunable)
      throw Misuse(who + " is a fixed parameter and cannot be set after initialisation");
  }

  // ---- co-simulation ----
  fmi2Status do_step(double t, double h) {
    require(bit(Phase::step_complete), "fmi2DoStep");
    if (!(h > 0.0) || !std::isfinite(h))
      throw Misuse("fmi2DoStep: communicationStepSize " + number(h) + " must be > 0");
    if (!std::isfinite(t))
      throw Misuse("fmi2DoStep: currentCommunicationPoint " + number(t) + " is not finite");
    // The master's time may differ from ours in the last bits (sums of step sizes).
    if (std::abs(t - time_) > 1e-9 * std::max(1.0, std::abs(t)) + 1e-12)
      throw Misuse("fmi2DoStep: currentCommunicationPoint " + number(t) + " differs from the FMU time " +
                   number(time_));
    try {
      model_->do_step(t, h, values_);
    } catch (const StepDiscarded& e) {
      phase_ = Phase::step_failed;
      last_step_status_ = fmi2Discard;
      log_discard(std::string("fmi2DoStep from t = ") + number(t) + " by " + number(h) +
                  " discarded: " + e.what());
      return fmi2Discard;
    } catch (const std::exception&) {
      phase_ = Phase::error;
      last_step_status_ = fmi2Error;
      throw;
    }
    time_ = t + h;
    last_successful_time_ = time_;
    last_step_status_ = fmi2OK;
    return fmi2OK;
  }

  fmi2Status status(fmi2StatusKind kind, fmi2Status* out) {
    require(can_status, "fmi2GetStatus");
    if (out == nullptr) throw Misuse("fmi2GetStatus: value is NULL");
    if (kind == fmi2DoStepStatus) {
      *out = last_step_status_;
      return fmi2OK;
    }
    log_info("fmi2GetStatus: status kind " + std::to_string(static_cast<int>(kind)) + " not provided");
    return fmi2Discard;
  }
  fmi2Status real_status(fmi2StatusKind kind, fmi2Real* out) {
    require(can_status, "fmi2GetRealStatus");
    if (out == nullptr) throw Misuse("fmi2GetRealStatus: value is NULL");
    if (kind == fmi2LastSuccessfulTime) {
      *out = last_successful_time_;
      return fmi2OK;
    }
    log_info("fmi2GetRealStatus: status kind " + std::to_string(static_cast<int>(kind)) + " not provided");
    return fmi2Discard;
  }
  fmi2Status boolean_status(fmi2StatusKind kind, fmi2Boolean* out) {
    require(can_status, "fmi2GetBooleanStatus");
    if (out == nullptr) throw Misuse("fmi2GetBooleanStatus: value is NULL");
    if (kind == fmi2Terminated) {
      *out = (phase_ == Phase::terminated || phase_ == Phase::step_failed) ? fmi2True : fmi2False;
      return fmi2OK;
    }
    log_info("fmi2GetBooleanStatus: status kind " + std::to_string(static_cast<int>(kind)) + " not provided");
    return fmi2Discard;
  }
  fmi2Status other_status(const char* fn, fmi2StatusKind kind, const void* out) {
    require(can_status, fn);
    if (out == nullptr) throw Misuse(std::string(fn) + ": value is NULL");
    log_info(std::string(fn) + ": status kind " + std::to_string(static_cast<int>(kind)) + " not provided");
    return fmi2Discard;
  }

  // ---- FMU states ----
  SavedState* owned(fmi2FMUstate s, const char* fn) const {
    auto it = states_.find(static_cast<SavedState*>(s));
    if (it == states_.end()) throw Misuse(std::string(fn) + ": not an FMU state of this instance");
    return it->second.get();
  }

  void save(SavedState& s) const {
    s.phase = phase_;
    s.initialised = initialised_;
    s.time = time_;
    s.start_time = start_time_;
    s.stop_time_defined = stop_time_defined_;
    s.stop_time = stop_time_;
    s.last_successful_time = last_successful_time_;
    s.last_step_status = last_step_status_;
    s.values = values_.raw();
    s.model_bytes.clear();
    if (initialised_) s.model_bytes = model_->save_state();
  }

  void get_state(fmi2FMUstate* state) {
    require(can_save, "fmi2GetFMUstate");
    if (state == nullptr) throw Misuse("fmi2GetFMUstate: FMUstate is NULL");
    if (*state != nullptr) {
      SavedState* s = owned(*state, "fmi2GetFMUstate");
      SavedState fresh;
      save(fresh);
      *s = std::move(fresh);
      return;
    }
    auto s = std::make_unique<SavedState>();
    save(*s);
    SavedState* raw = s.get();
    states_.emplace(raw, std::move(s));
    *state = raw;
  }

  void set_state(fmi2FMUstate state) {
    require(any_live, "fmi2SetFMUstate");
    const SavedState& s = *owned(state, "fmi2SetFMUstate");
    if (s.values.size() != values_.raw().size()) throw Misuse("fmi2SetFMUstate: state of another FMU");
    values_.raw() = s.values;
    phase_ = s.phase;
    initialised_ = s.initialised;
    time_ = s.time;
    start_time_ = s.start_time;
    stop_time_defined_ = s.stop_time_defined;
    stop_time_ = s.stop_time;
    last_successful_time_ = s.last_successful_time;
    last_step_status_ = s.last_step_status;
    try {
      if (initialised_) {
        model_->restore_state(s.model_bytes, values_);
      } else {
        model_ = sscm_fmu_make_model(context_);  // a state from before initialisation
      }
    } catch (const std::exception&) {
      model_ = sscm_fmu_make_model(context_);
      phase_ = Phase::error;
      throw;
    }
  }

  void free_state(fmi2FMUstate* state) {
    require(any_live, "fmi2FreeFMUstate");
    if (state == nullptr || *state == nullptr) return;
    owned(*state, "fmi2FreeFMUstate");
    states_.erase(static_cast<SavedState*>(*state));
    *state = nullptr;
  }

  std::vector<std::byte> serialize(fmi2FMUstate state, const char* fn) const {
    require(any_live, fn);
    const SavedState& s = *owned(state, fn);
    dem::common::ByteWriter w;
    for (char c : state_magic) w.put(c);
    w.put_string(guid_);
    w.put(static_cast<std::uint32_t>(s.phase));
    w.put(static_cast<std::uint8_t>(s.initialised));
    w.put(s.time);
    w.put(s.start_time);
    w.put(static_cast<std::uint8_t>(s.stop_time_defined));
    w.put(s.stop_time);
    w.put(s.last_successful_time);
    w.put(static_cast<std::int32_t>(s.last_step_status));
    w.put_vector(s.values);
    w.put_bytes(s.model_bytes);
    return w.take();
  }

  void deserialize(const fmi2Byte bytes[], std::size_t size, fmi2FMUstate* state) {
    require(any_live, "fmi2DeSerializeFMUstate");
    if (state == nullptr) throw Misuse("fmi2DeSerializeFMUstate: FMUstate is NULL");
    if (bytes == nullptr && size > 0) throw Misuse("fmi2DeSerializeFMUstate: serializedState is NULL");
    if (*state != nullptr) owned(*state, "fmi2DeSerializeFMUstate");
    auto s = std::make_unique<SavedState>();
    try {
      dem::common::ByteReader r(std::span(reinterpret_cast<const std::byte*>(bytes), size));
      for (char c : state_magic)
        if (r.get<char>() != c) throw Misuse("fmi2DeSerializeFMUstate: not a serialized sscm FMU state");
      if (r.get_string() != guid_)
        throw Misuse("fmi2DeSerializeFMUstate: state of another FMU (guid differs)");
      const auto phase = r.get<std::uint32_t>();
      if (phase > static_cast<std::uint32_t>(Phase::terminated) ||
          phase == static_cast<std::uint32_t>(Phase::error))
        throw Misuse("fmi2DeSerializeFMUstate: bad lifecycle phase in the state");
      s->phase = static_cast<Phase>(phase);
      s->initialised = r.get<std::uint8_t>() != 0;
      s->time = r.get<double>();
      s->start_time = r.get<double>();
      s->stop_time_defined = r.get<std::uint8_t>() != 0;
      s->stop_time = r.get<double>();
      s->last_successful_time = r.get<double>();
      const auto st = r.get<std::int32_t>();
      if (st != fmi2OK && st != fmi2Discard && st != fmi2Error)
        throw Misuse("fmi2DeSerializeFMUstate: bad step status in the state");
      s->last_step_status = static_cast<fmi2Status>(st);
      s->values = r.get_vector<double>();
      if (s->values.size() != values_.raw().size())
        throw Misuse("fmi2DeSerializeFMUstate: state of another FMU");
      const auto mb = r.get_bytes();
      s->model_bytes.assign(mb.begin(), mb.end());
      if (!r.at_end()) throw Misuse("fmi2DeSerializeFMUstate: trailing bytes after the state");
    } catch (const Misuse&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw Misuse(std::string("fmi2DeSerializeFMUstate: ") + e.what());
    }
    if (*state != nullptr) {
      *static_cast<SavedState*>(*state) = std::move(*s);
      return;
    }
    SavedState* raw = s.get();
    states_.emplace(raw, std::move(s));
    *state = raw;
  }

  Phase phase() const { return phase_; }
  void set_phase(Phase p) { phase_ = p; }

 private:
  fmi2CallbackFunctions callbacks_;
  std::string name_;
  const ModelInfo& info_;
  std::string guid_;
  InstanceContext context_;
  Values values_;
  std::unique_ptr<Model> model_;
  std::map<SavedState*, std::unique_ptr<SavedState>> states_;

  Phase phase_ = Phase::instantiated;
  bool initialised_ = false;
  double time_ = 0.0;
  double start_time_ = 0.0;
  bool stop_time_defined_ = false;
  double stop_time_ = 0.0;
  double last_successful_time_ = 0.0;
  fmi2Status last_step_status_ = fmi2OK;

  bool error_on_ = true;
  bool discard_on_ = true;
  bool warning_on_ = true;
  bool info_on_ = false;
};

Instance* as_instance(fmi2Component c) {
  auto* inst = static_cast<Instance*>(c);
  if (inst == nullptr || inst->magic != instance_magic) return nullptr;
  return inst;
}

/// The exception barrier: runs `body(instance)` and maps every exception to a status.
template <class F>
fmi2Status guarded(fmi2Component c, const char* fn, F&& body) noexcept {
  Instance* inst = as_instance(c);
  if (inst == nullptr) return fmi2Error;  // nothing to log with
  try {
    if (inst->phase() == Phase::fatal) throw Misuse(std::string(fn) + " called in state fatal");
    return body(*inst);
  } catch (const std::exception& e) {
    try {
      inst->log_error(e.what());
    } catch (...) {  // no memory for the message
    }
    return fmi2Error;
  } catch (...) {
    inst->set_phase(Phase::fatal);
    try {
      inst->log_fatal(std::string(fn) + ": unknown exception");
    } catch (...) {
    }
    return fmi2Fatal;
  }
}

// Decodes an fmuResourceLocation file URI to a directory path without trailing slash; "" if
// the URI is not a local file URI.
std::string resource_path(const char* uri) {
  if (uri == nullptr) return "";
  std::string s(uri);
  if (s.size() < 5) return "";
  std::string scheme = s.substr(0, 5);
  std::transform(scheme.begin(), scheme.end(), scheme.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  if (scheme != "file:") return "";
  std::string rest = s.substr(5);
  if (rest.rfind("//", 0) == 0) {  // authority: empty or localhost
    const auto slash = rest.find('/', 2);
    const std::string host = rest.substr(2, slash == std::string::npos ? std::string::npos : slash - 2);
    if (!host.empty() && host != "localhost") return "";
    rest = slash == std::string::npos ? std::string("/") : rest.substr(slash);
  }
  if (rest.empty() || rest[0] != '/') return "";
  std::string path;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size() && std::isxdigit(static_cast<unsigned char>(rest[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(rest[i + 2]))) {
      path += static_cast<char>(std::stoi(rest.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      path += rest[i];
    }
  }
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

void log_without_instance(const fmi2CallbackFunctions* cb, fmi2String name, const std::string& m) noexcept {
  if (cb != nullptr && cb->logger != nullptr)
    cb->logger(cb->componentEnvironment, name == nullptr ? "" : name, fmi2Error, "logStatusError", "%s",
               m.c_str());
}

}  // namespace

// ------------------------------------------------------------------ common functions (25)

SSCM_FMI2_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
SSCM_FMI2_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

SSCM_FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                                const fmi2String categories[]) {
  return guarded(c, "fmi2SetDebugLogging", [&](Instance& inst) {
    inst.require(any_live, "fmi2SetDebugLogging");
    inst.set_debug_logging(loggingOn != fmi2False, nCategories, categories);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                               fmi2String fmuResourceLocation,
                                               const fmi2CallbackFunctions* functions, fmi2Boolean visible,
                                               fmi2Boolean loggingOn) {
  (void)visible;  // no user interface
  try {
    if (functions == nullptr) return nullptr;
    if (instanceName == nullptr) {
      log_without_instance(functions, "", "fmi2Instantiate: instanceName is NULL");
      return nullptr;
    }
    if (fmuType != fmi2CoSimulation) {
      log_without_instance(
          functions, instanceName,
          "fmi2Instantiate: this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
      return nullptr;
    }
    const std::string guid = sscm::fmi::model_guid(sscm_fmu_model_info());
    if (fmuGUID == nullptr || guid != fmuGUID) {
      log_without_instance(functions, instanceName,
                           std::string("fmi2Instantiate: guid ") + (fmuGUID == nullptr ? "NULL" : fmuGUID) +
                               " does not match this FMU's " + guid);
      return nullptr;
    }
    const std::string dir = resource_path(fmuResourceLocation);
    auto inst = std::make_unique<Instance>(instanceName, *functions, loggingOn != fmi2False, dir);
    if (dir.empty())
      inst->log_warning(std::string("fmi2Instantiate: fmuResourceLocation ") +
                        (fmuResourceLocation == nullptr ? "NULL" : fmuResourceLocation) +
                        " is not a local file URI; no resource directory");
    inst->log_info("instantiated (resources: \"" + dir + "\")");
    return inst.release();
  } catch (const std::exception& e) {
    log_without_instance(functions, instanceName, std::string("fmi2Instantiate: ") + e.what());
  } catch (...) {
    log_without_instance(functions, instanceName, "fmi2Instantiate: unknown exception");
  }
  return nullptr;
}

SSCM_FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
  Instance* inst = as_instance(c);
  if (inst == nullptr) return;
  inst->magic = 0;  // a second free of the same pointer is then ignored if the memory survives
  try {
    delete inst;
  } catch (...) {
  }
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                                fmi2Real tolerance, fmi2Real startTime,
                                                fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  return guarded(c, "fmi2SetupExperiment", [&](Instance& inst) {
    inst.setup_experiment(toleranceDefined != fmi2False, tolerance, startTime, stopTimeDefined != fmi2False,
                          stopTime);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", [&](Instance& inst) {
    inst.enter_initialization_mode();
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", [&](Instance& inst) {
    inst.exit_initialization_mode();
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", [&](Instance& inst) {
    inst.terminate();
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", [&](Instance& inst) {
    inst.reset();
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        fmi2Real value[]) {
  return guarded(c, "fmi2GetReal", [&](Instance& inst) {
    inst.get(vr, nvr, value, Type::real, "fmi2GetReal");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                           fmi2Integer value[]) {
  return guarded(c, "fmi2GetInteger", [&](Instance& inst) {
    inst.get(vr, nvr, value, Type::integer, "fmi2GetInteger");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                           fmi2Boolean value[]) {
  return guarded(c, "fmi2GetBoolean", [&](Instance& inst) {
    inst.get(vr, nvr, value, Type::boolean, "fmi2GetBoolean");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                          fmi2String value[]) {
  return guarded(c, "fmi2GetString", [&](Instance& inst) {
    inst.require(can_get, "fmi2GetString");
    (void)value;
    if (nvr == 0) return fmi2OK;
    throw Misuse("fmi2GetString: this FMU has no String variables (value reference " +
                 (vr == nullptr ? std::string("?") : std::to_string(vr[0])) + ")");
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Real value[]) {
  return guarded(c, "fmi2SetReal", [&](Instance& inst) {
    inst.set(vr, nvr, value, Type::real, "fmi2SetReal");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                           const fmi2Integer value[]) {
  return guarded(c, "fmi2SetInteger", [&](Instance& inst) {
    inst.set(vr, nvr, value, Type::integer, "fmi2SetInteger");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                           const fmi2Boolean value[]) {
  return guarded(c, "fmi2SetBoolean", [&](Instance& inst) {
    inst.set(vr, nvr, value, Type::boolean, "fmi2SetBoolean");
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                          const fmi2String value[]) {
  return guarded(c, "fmi2SetString", [&](Instance& inst) {
    inst.require(can_set, "fmi2SetString");
    (void)value;
    if (nvr == 0) return fmi2OK;
    throw Misuse("fmi2SetString: this FMU has no String variables (value reference " +
                 (vr == nullptr ? std::string("?") : std::to_string(vr[0])) + ")");
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2GetFMUstate", [&](Instance& inst) {
    inst.get_state(FMUstate);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
  return guarded(c, "fmi2SetFMUstate", [&](Instance& inst) {
    inst.set_state(FMUstate);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2FreeFMUstate", [&](Instance& inst) {
    inst.free_state(FMUstate);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t* size) {
  return guarded(c, "fmi2SerializedFMUstateSize", [&](Instance& inst) {
    if (size == nullptr) throw Misuse("fmi2SerializedFMUstateSize: size is NULL");
    *size = inst.serialize(FMUstate, "fmi2SerializedFMUstateSize").size();
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                                  fmi2Byte serializedState[], size_t size) {
  return guarded(c, "fmi2SerializeFMUstate", [&](Instance& inst) {
    const auto bytes = inst.serialize(FMUstate, "fmi2SerializeFMUstate");
    if (serializedState == nullptr || size < bytes.size())
      throw Misuse("fmi2SerializeFMUstate: buffer of " + std::to_string(size) + " bytes, the state needs " +
                   std::to_string(bytes.size()));
    std::memcpy(serializedState, bytes.data(), bytes.size());
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                                    size_t size, fmi2FMUstate* FMUstate) {
  return guarded(c, "fmi2DeSerializeFMUstate", [&](Instance& inst) {
    inst.deserialize(serializedState, size, FMUstate);
    return fmi2OK;
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                         const fmi2ValueReference vUnknown_ref[],
                                                         size_t nUnknown,
                                                         const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                                         const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
  (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
  return guarded(c, "fmi2GetDirectionalDerivative", [&](Instance&) -> fmi2Status {
    throw Misuse(
        "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=\"false\"); read the "
        "tangent "
        "output or finite-difference with fmi2GetFMUstate/fmi2SetFMUstate");
  });
}

// ------------------------------------------------------------------ co-simulation functions (9)

SSCM_FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                        size_t nvr, const fmi2Integer order[],
                                                        const fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return guarded(c, "fmi2SetRealInputDerivatives", [&](Instance&) -> fmi2Status {
    throw Misuse("fmi2SetRealInputDerivatives: inputs are not interpolated (canInterpolateInputs=\"false\")");
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                         size_t nvr, const fmi2Integer order[],
                                                         fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return guarded(c, "fmi2GetRealOutputDerivatives", [&](Instance&) -> fmi2Status {
    throw Misuse("fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder=\"0\")");
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                       fmi2Real communicationStepSize,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
  (void)noSetFMUStatePriorToCurrentPoint;  // saved states stay valid until freed
  return guarded(c, "fmi2DoStep", [&](Instance& inst) {
    return inst.do_step(currentCommunicationPoint, communicationStepSize);
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
  return guarded(c, "fmi2CancelStep", [&](Instance&) -> fmi2Status {
    throw Misuse(
        "fmi2CancelStep: fmi2DoStep is synchronous (canRunAsynchronuously=\"false\"); nothing to cancel");
  });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value) {
  return guarded(c, "fmi2GetStatus", [&](Instance& inst) { return inst.status(s, value); });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  return guarded(c, "fmi2GetRealStatus", [&](Instance& inst) { return inst.real_status(s, value); });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                                 fmi2Integer* value) {
  return guarded(c, "fmi2GetIntegerStatus",
                 [&](Instance& inst) { return inst.other_status("fmi2GetIntegerStatus", s, value); });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                                 fmi2Boolean* value) {
  return guarded(c, "fmi2GetBooleanStatus", [&](Instance& inst) { return inst.boolean_status(s, value); });
}

SSCM_FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String* value) {
  return guarded(c, "fmi2GetStringStatus",
                 [&](Instance& inst) { return inst.other_status("fmi2GetStringStatus", s, value); });
}

// The exported functions have exactly the standard's types.
#define SSCM_CHECK_TYPE(f) \
  static_assert(std::is_same_v<decltype(&f), f##TYPE*>, #f " has the wrong signature")
#define SSCM_CHECK_ONE(name) SSCM_CHECK_TYPE(fmi2##name);
SSCM_FMI2_FUNCTIONS(SSCM_CHECK_ONE)
#undef SSCM_CHECK_ONE
#undef SSCM_CHECK_TYPE
