// The material point a reservoir column solver (PETSc) talks to: one point of the column whose
// constitutive response is a grain-scale RVE or a continuum surrogate, driven by the vertical
// strain under uniaxial-strain (oedometric) conditions. Stresses are effective, compression
// positive, in MPa; strains are from the in-situ state, shortening positive; time in s.
//
// Call sequence of a master (STYLE.md item 8; the FMI rollback rules in shared/FMI_NOTES.md):
//
//   FmuMaterialPoint mp(fmu, "z=1200m", {{"C_m_per_MPa", 2e-4}});  // initialised, in-situ state
//   for (each load increment e, time step dt) {
//     auto saved = mp.save();            // exact snapshot: the rollback point
//     mp.set_eps_zz(e);                  // target total vertical strain at the end of the step
//     StepResult r = mp.step(dt);        // advance time by dt > 0, reaching the target
//     if (!r.ok) {                       // refused (r.reason says why): nothing was advanced
//       mp.restore(*saved);              // mandatory before the next step
//       ... retry with a smaller increment (e.g. two half steps) ...
//     }
//     PointOutputs out = mp.outputs();   // stresses, tangent, porosity at the new time
//   }
//
// A Newton master for the column uses outputs().tangent_zz_MPa (d sigma_zz / d eps_zz over the
// last step), or finite differences through save / step / restore, which are bitwise
// reproducible: restore() followed by the same set_eps_zz and step gives identical outputs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sscm::importer {
class Fmu;
class Instance;
}  // namespace sscm::importer

namespace sscm::coupling {

/// What a material point reports after a step.
struct PointOutputs {
  double sigma_xx_MPa = 0.0;    // effective horizontal stress, compression positive
  double sigma_yy_MPa = 0.0;    // effective horizontal stress, compression positive
  double sigma_zz_MPa = 0.0;    // effective vertical stress, compression positive
  double tangent_zz_MPa = 0.0;  // d sigma_zz / d eps_zz over the last step (constrained modulus)
  double eps_vol = 0.0;         // volumetric strain from the in-situ state, compaction positive
  double porosity = 0.0;        // current porosity (-)
  std::int64_t broken_grains = 0;

  friend bool operator==(const PointOutputs&, const PointOutputs&) = default;
};

struct StepResult {
  bool ok = true;
  std::string reason;  // why the step was refused; empty when ok
};

class MaterialPoint {
 public:
  /// Opaque saved state; only the material point that made it can restore it.
  class State {
   public:
    virtual ~State() = default;
  };

  virtual ~MaterialPoint() = default;
  /// An exact snapshot of the point (the rollback point). Not allowed after a failed step
  /// until restore() (std::logic_error).
  virtual std::unique_ptr<State> save() const = 0;
  /// Back to the snapshot, bitwise; also the way out of a failed step.
  virtual void restore(const State& state) = 0;
  /// The target total vertical strain (from the in-situ state, shortening positive) that the
  /// next step() reaches at its end.
  virtual void set_eps_zz(double eps_zz) = 0;
  /// Advances time by dt_s (> 0, else std::invalid_argument) to the target. {false, reason}
  /// when the point refuses the step: time and outputs stay, and restore() must come before
  /// the next step (std::logic_error otherwise).
  virtual StepResult step(double dt_s) = 0;
  /// The outputs after the last successful step (or at the in-situ state).
  virtual PointOutputs outputs() const = 0;
  /// Time of the point, s (0 at the in-situ state).
  virtual double time() const = 0;
};

struct FmuMaterialPointOptions {
  bool verbose = false;  // print the FMU's log lines to stderr
};

/// A material point computed by an FMI 2.0 Co-Simulation FMU with the variables: input Real
/// eps_zz; outputs Real sigma_xx_MPa, sigma_yy_MPa, sigma_zz_MPa, tangent_zz_MPa, eps_vol,
/// porosity_current and Integer broken_grains. Requires canGetAndSetFMUstate (save/restore).
class FmuMaterialPoint final : public MaterialPoint {
 public:
  using Options = FmuMaterialPointOptions;
  using Parameters = std::vector<std::pair<std::string, double>>;

  /// Instantiates `fmu` as `instance_name`, sets `parameters` (name, value; Integer parameters
  /// take the value rounded, Boolean ones value != 0), then fmi2SetupExperiment(t = 0) and
  /// enter / exit initialisation mode. Throws importer::FmuError for an unknown parameter (the
  /// message lists the FMU's parameters), a missing interface variable, or an FMU error.
  FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name,
                   const Parameters& parameters = {}, Options options = {});
  ~FmuMaterialPoint() override;
  FmuMaterialPoint(const FmuMaterialPoint&) = delete;
  FmuMaterialPoint& operator=(const FmuMaterialPoint&) = delete;

  std::unique_ptr<State> save() const override;
  void restore(const State& state) override;
  void set_eps_zz(double eps_zz) override;
  StepResult step(double dt_s) override;
  PointOutputs outputs() const override { return outputs_; }
  double time() const override { return time_; }

  /// The current point as bytes (the FMU's serialized state plus time and target), for a
  /// checkpoint; requires canSerializeFMUstate.
  std::vector<std::byte> serialize() const;
  /// A new point continuing from serialize()'s bytes: fmi2Instantiate, fmi2DeSerializeFMUstate,
  /// fmi2SetFMUstate, no initialisation (the sequence of shared/FMI_NOTES.md).
  static std::unique_ptr<FmuMaterialPoint> from_serialized(std::shared_ptr<importer::Fmu> fmu,
                                                           std::string instance_name,
                                                           std::span<const std::byte> bytes,
                                                           Options options = {});

  importer::Instance& instance() { return *instance_; }
  const importer::Instance& instance() const { return *instance_; }

 private:
  class FmuState;
  struct Uninitialised {};
  FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name, Options options,
                   Uninitialised);
  void read_outputs();

  std::unique_ptr<importer::Instance> instance_;
  std::uint32_t eps_zz_vr_ = 0;
  std::vector<std::uint32_t> real_output_vrs_;  // sigma_xx, sigma_yy, sigma_zz, tangent_zz, eps_vol, porosity
  std::uint32_t broken_grains_vr_ = 0;
  double time_ = 0.0;    // s
  double target_ = 0.0;  // eps_zz for the next step
  bool failed_ = false;  // last step discarded, restore() pending
  PointOutputs outputs_;
};

/// A material point defined by a function, for testing masters (libcosim's mock_slave). The
/// law maps (target eps_zz, time at the end of the step, outputs before the step) to the
/// outputs after it, or nullopt to refuse the step (StepResult{false, "mock: step refused"}).
/// Its state is the time, the target and the last outputs; it enforces the same rules as
/// FmuMaterialPoint (restore after a refused step, dt > 0).
class MockMaterialPoint final : public MaterialPoint {
 public:
  using Law =
      std::function<std::optional<PointOutputs>(double eps_zz, double t_end, const PointOutputs& previous)>;

  explicit MockMaterialPoint(Law law, PointOutputs initial = {}, double start_time_s = 0.0);

  std::unique_ptr<State> save() const override;
  void restore(const State& state) override;
  void set_eps_zz(double eps_zz) override { target_ = eps_zz; }
  StepResult step(double dt_s) override;
  PointOutputs outputs() const override { return outputs_; }
  double time() const override { return time_; }
  /// Calls of the law so far (refused ones included); not part of the state.
  std::int64_t law_calls() const { return law_calls_; }

 private:
  class MockState;
  Law law_;
  double time_;
  double target_ = 0.0;
  PointOutputs outputs_;
  bool failed_ = false;
  std::int64_t law_calls_ = 0;
};

}  // namespace sscm::coupling
