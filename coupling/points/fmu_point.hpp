// A material point computed by an FMI 2.0 Co-Simulation FMU through the importer: any of the
// three sscm FMUs (sscm_rve, sscm_linear, sscm_rticm) or a third party's FMU with the variables
// of coupling/schema/point_variables.hpp (input eps_zz; outputs sigma_zz_MPa, sigma_xx_MPa,
// sigma_yy_MPa, tangent_zz_MPa, eps_vol, porosity_current; optional status, tangent_is_exact and
// the DEM diagnostics). Requires canGetAndSetFMUstate: a trial is fmi2SetFMUstate(committed) ->
// fmi2SetReal(eps_zz) -> fmi2DoStep, a commit is fmi2GetFMUstate.
#pragma once
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "coupling/importer/fmu.hpp"
#include "coupling/material_point.hpp"

namespace sscm::coupling {

struct FmuPointOptions {
  bool verbose = false;  // print the FMU's log lines to stderr
};

class FmuMaterialPoint final : public MaterialPoint {
 public:
  using Options = FmuPointOptions;
  using Parameters = std::vector<std::pair<std::string, double>>;

  /// Instantiates `fmu` as `instance_name`, sets `parameters` (name, value; an Integer
  /// parameter takes an integer in the 32-bit range, a Boolean one 0 or 1, exactly), then
  /// fmi2SetupExperiment(t = 0) and enter / exit initialisation mode: the committed state is
  /// the in-situ state at time 0. Throws importer::FmuError for an unknown parameter (the
  /// message lists the FMU's parameters), an Integer or Boolean parameter given another value
  /// (the message names it), a missing interface variable, no canGetAndSetFMUstate, or an FMU
  /// error.
  FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name,
                   const Parameters& parameters = {}, Options options = {});
  ~FmuMaterialPoint() override;

  /// A point continuing from checkpoint() bytes of an FmuMaterialPoint of the same FMU:
  /// fmi2Instantiate, fmi2DeSerializeFMUstate, fmi2SetFMUstate, no initialisation (a restored
  /// state replaces the initialisation). Needs canSerializeFMUstate.
  static std::unique_ptr<FmuMaterialPoint> from_checkpoint(std::shared_ptr<importer::Fmu> fmu,
                                                           std::string instance_name,
                                                           std::span<const std::byte> bytes,
                                                           Options options = {});

  std::string_view kind() const override { return "fmu"; }
  importer::Instance& instance() { return *instance_; }
  const importer::Fmu& fmu() const { return instance_->fmu(); }

 private:
  struct Uninitialised {};
  FmuMaterialPoint(std::shared_ptr<importer::Fmu> fmu, std::string instance_name, Options options,
                   Uninitialised);
  Trial read_trial();
  Trial run_trial(double eps, double t_end_s, double dt_s) override;
  void accept(double eps, double t_end_s) override;
  std::vector<std::byte> save_committed() const override;

  std::unique_ptr<importer::Instance> instance_;
  std::optional<importer::Instance::State> committed_state_;
  bool live_is_committed_ = true;  // the instance is at the committed state (no trial since)
  std::uint32_t eps_zz_vr_ = 0;
  std::vector<std::uint32_t>
      real_vrs_;  // sigma_zz, sigma_xx, sigma_yy, tangent_zz, eps_vol, porosity_current
  std::optional<std::uint32_t> status_vr_, tangent_exact_vr_;
  bool tangent_exact_is_boolean_ = false;
  bool has_dem_ = false;
  std::vector<std::uint32_t> dem_int_vrs_,
      dem_real_vrs_;  // broken_grains, contacts; unbalanced, inertial, steps
};

}  // namespace sscm::coupling
