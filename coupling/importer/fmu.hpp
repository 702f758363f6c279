// Loading and driving an FMI 2.0 Co-Simulation FMU from C++ (FMI 2.0.5 standard, chapters 2 and
// 4). `Fmu` is the unpacked archive, its parsed modelDescription.xml and the loaded shared
// object with its 34 functions; `Instance` is one fmi2Component with RAII lifetime, typed
// get/set by variable name, stepping, status queries and FMU states (rollback and
// serialisation). FMI status codes become exceptions (FmuError, carrying the instance's last
// log lines); fmi2Discard from fmi2DoStep is an ordinary result (StepStatus::discard), since a
// master reacts to it by restoring a state and retrying with a smaller step.
//
// Lifetimes: an Instance holds a shared_ptr to its Fmu, and a State holds the instance's
// component alive, so the shared object stays loaded, and the component allocated, while
// anything uses them. One Instance must be used from one thread at a time.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "coupling/importer/error.hpp"
#include "coupling/importer/model_description.hpp"

namespace sscm::importer {

/// An FMU on disk: unpacked, described and loaded. Create with Fmu::open.
class Fmu {
 public:
  /// Opens `fmu_or_directory`: an .fmu archive (unpacked into a fresh directory from mkdtemp,
  /// removed with all its content when the Fmu is destroyed) or an already unpacked folder
  /// (left alone). Requires FMI 2.0 with a CoSimulation element,
  /// binaries/linux64/<modelIdentifier>.so exporting all 34 Co-Simulation functions,
  /// fmi2GetVersion() == "2.0" and fmi2GetTypesPlatform() == "default". Throws FmuError
  /// (ZipError, ModelDescriptionError) otherwise.
  static std::shared_ptr<Fmu> open(const std::filesystem::path& fmu_or_directory);
  ~Fmu();
  Fmu(const Fmu&) = delete;
  Fmu& operator=(const Fmu&) = delete;

  const ModelDescription& model_description() const noexcept { return model_description_; }
  /// The CoSimulation capabilities (present: open() requires the element).
  const CoSimulationCapabilities& co_simulation() const noexcept { return *model_description_.co_simulation; }
  /// The unpacked root (holds modelDescription.xml).
  const std::filesystem::path& directory() const noexcept { return directory_; }
  /// binaries/linux64/<modelIdentifier>.so
  const std::filesystem::path& library_path() const noexcept { return library_path_; }
  /// "file://" + the absolute path of the root, %-escaped, + "/resources/", as passed to
  /// fmi2Instantiate (e.g. file:///tmp/sscm-fmu-a1b2c3/resources/).
  std::string resource_uri() const;

  /// The loaded FMI functions (defined in fmu.cpp; the C boundary stays there).
  struct Api;
  const Api& api() const noexcept { return *api_; }

 private:
  explicit Fmu(const std::filesystem::path& fmu_or_directory);
  struct TempDir;
  struct Library;
  // Declared first so that it is destroyed last: the shared object is unloaded before its
  // directory is removed.
  std::unique_ptr<TempDir> temp_dir_;
  std::filesystem::path directory_;
  ModelDescription model_description_;
  std::filesystem::path library_path_;
  std::unique_ptr<Library> library_;
  std::unique_ptr<Api> api_;
};

/// Result of a communication step that did not raise an error.
enum class StepStatus {
  ok,       // fmi2OK or fmi2Warning: the step was taken
  discard,  // fmi2Discard: the step was refused; restore a state (or terminate) before going on
};

struct InstanceOptions {
  bool logging_on = true;            // fmi2Instantiate's loggingOn: the FMU logs; lines are collected
  bool verbose = false;              // also print each log line to stderr
  bool visible = false;              // fmi2Instantiate's visible
  std::size_t max_log_lines = 1000;  // the log keeps the newest lines only
};

/// One FMU instance (fmi2Component), freed with fmi2FreeInstance when the last of the Instance
/// and its States is gone. Movable, not copyable. Methods throw FmuError when the FMU returns
/// fmi2Error, fmi2Fatal (after which the instance refuses every call), or fmi2Discard outside
/// do_step; std::logic_error when used after being moved from.
class Instance {
 public:
  /// A saved FMU state (fmi2FMUstate), freed with fmi2FreeFMUstate. Move-only; only the
  /// instance it came from can restore it (move it between instances through serialize /
  /// deserialize).
  class State {
   public:
    State(State&&) noexcept;
    State& operator=(State&&) noexcept;
    ~State();
    State(const State&) = delete;
    State& operator=(const State&) = delete;

   private:
    friend class Instance;
    struct Handle;
    explicit State(std::unique_ptr<Handle> handle);
    std::unique_ptr<Handle> handle_;
  };

  /// fmi2Instantiate(name, fmi2CoSimulation, guid, resource URI, callbacks, ...). A NULL
  /// return (wrong guid, failed resource loading) throws FmuError with the FMU's log.
  Instance(std::shared_ptr<Fmu> fmu, std::string instance_name, InstanceOptions options = {});
  ~Instance();
  Instance(Instance&&) noexcept;
  Instance& operator=(Instance&&) noexcept;
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const std::string& name() const;
  const Fmu& fmu() const;
  const ModelDescription& model_description() const { return fmu().model_description(); }

  // Lifecycle (FMI 2.0 section 4.2.4).
  /// fmi2SetupExperiment; `stop_time` s, `tolerance` relative, both optional.
  void setup_experiment(double start_time, std::optional<double> stop_time = std::nullopt,
                        std::optional<double> tolerance = std::nullopt);
  void enter_initialization_mode();
  void exit_initialization_mode();
  void terminate();
  void reset();

  // Variables by name; throw FmuError for an unknown name or a different type.
  void set_real(std::string_view name, double value);
  double get_real(std::string_view name) const;
  void set_integer(std::string_view name, std::int32_t value);
  std::int32_t get_integer(std::string_view name) const;
  void set_boolean(std::string_view name, bool value);
  bool get_boolean(std::string_view name) const;
  void set_string(std::string_view name, const std::string& value);
  std::string get_string(std::string_view name) const;
  // Variables by value reference; the spans have equal lengths.
  void set_real(std::span<const std::uint32_t> value_references, std::span<const double> values);
  void get_real(std::span<const std::uint32_t> value_references, std::span<double> values) const;
  void set_integer(std::span<const std::uint32_t> value_references, std::span<const std::int32_t> values);
  void get_integer(std::span<const std::uint32_t> value_references, std::span<std::int32_t> values) const;
  /// The value reference of `name`, checking its type.
  std::uint32_t value_reference(std::string_view name, VariableType type) const;

  /// fmi2DoStep(current_time, step_size, noSetFMUStatePriorToCurrentPoint); times in s,
  /// step_size > 0. fmi2Error/Fatal/Pending throw FmuError with the log.
  StepStatus do_step(double current_time, double step_size, bool no_set_fmu_state_prior = false);
  /// fmi2GetRealStatus(fmi2LastSuccessfulTime), s.
  double last_successful_time() const;
  /// fmi2GetBooleanStatus(fmi2Terminated).
  bool terminated() const;

  // FMU states; FmuError when the FMU does not declare canGetAndSetFMUstate /
  // canSerializeFMUstate.
  State get_state();
  void set_state(const State& state);
  std::vector<std::byte> serialize(const State& state) const;
  State deserialize(std::span<const std::byte> bytes);

  // Log of this instance: "[status] [category] message" lines, oldest first.
  /// The newest `count` lines (all by default).
  std::vector<std::string> log(std::size_t count = std::numeric_limits<std::size_t>::max()) const;
  /// Lines logged so far, including those dropped from the bounded log.
  std::uint64_t log_count() const;
  /// The lines logged after log_count() returned `count` (those still kept).
  std::vector<std::string> log_since(std::uint64_t count) const;
  void set_verbose(bool verbose);

 private:
  struct Core;
  Core& core() const;
  std::shared_ptr<Core> core_;
};

}  // namespace sscm::importer
