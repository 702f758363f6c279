// In-process material points: the same laws as the FMUs without the packaging (no zip, no
// dlopen, no fmi2 calls, no state serialisation per trial). Each follows the MaterialPoint
// contract (coupling/material_point.hpp); the FMU path and these give the same numbers for the
// same parameters (tests/coupling/points/).
//
//   LinearPoint  eps = C_m (sigma_v' - sigma_v0')                 (closed form, no state)
//   RticmPoint   RTiCM of Pruiksma et al. (2015), SUNDIALS CVODE   (state: plain doubles)
//   RvePoint     the DEM digital sample (coupling/rve_fmu/rve_point.hpp: the committed sample and the
//                live one in memory, checkpoints as sealed blobs)
//
// The lateral stress of the one-dimensional laws is the elastic uniaxial-strain closed form
// sigma_h' = sigma_h0' + nu/(1 - nu)(sigma_v' - sigma_v0'), their porosity the solid-volume
// conserving 1 - (1 - phi0)/(1 - eps_vol) (coupling/surrogates/uniaxial.hpp), as in the FMUs.
// A trial outside the domain the FMUs share (uniaxial.hpp: eps finite, < 1 and <= phi0;
// sigma_v' > 0, sigma_h' >= 0) is refused as they refuse it: cut_increment, with their reason.
#pragma once
#include <memory>
#include <span>
#include <vector>

#include "coupling/material_point.hpp"
#include "coupling/rve_fmu/rve_point.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"

namespace sscm::coupling {

/// What the one-dimensional laws share (field units, as the FMUs' parameters).
struct SurrogateInSitu {
  double porosity = 0.215;     // in-situ porosity (fraction), in (0, 1)
  double sigma_v0_MPa = 35.0;  // in-situ vertical effective stress
  double sigma_h0_MPa = 22.0;  // in-situ horizontal effective stress
  double poisson_ratio = 0.2;  // drained, in [0, 0.5): lateral stress at zero lateral strain
};

class LinearPoint final : public MaterialPoint {
 public:
  /// C_m_per_MPa > 0; throws std::invalid_argument naming a bad value.
  LinearPoint(double C_m_per_MPa, SurrogateInSitu in_situ);
  /// A point at the committed state of checkpoint() bytes (same parameters).
  static std::unique_ptr<LinearPoint> from_checkpoint(double C_m_per_MPa, SurrogateInSitu in_situ,
                                                      std::span<const std::byte> bytes);
  std::string_view kind() const override { return "linear"; }

 private:
  Trial evaluate(double eps) const;
  Trial run_trial(double eps, double t_end_s, double dt_s) override;
  void accept(double, double) override {}
  std::vector<std::byte> save_committed() const override { return {}; }
  double C_m_per_MPa_;
  SurrogateInSitu in_situ_;
};

class RticmPoint final : public MaterialPoint {
 public:
  /// `p.sigma_ref_MPa` is the in-situ vertical stress (in_situ.sigma_v0_MPa is ignored).
  RticmPoint(const rticm::Parameters& p, SurrogateInSitu in_situ);
  static std::unique_ptr<RticmPoint> from_checkpoint(const rticm::Parameters& p, SurrogateInSitu in_situ,
                                                     std::span<const std::byte> bytes);
  std::string_view kind() const override { return "rticm"; }
  const rticm::State& committed_state() const { return committed_state_; }

 private:
  Trial response_of(const rticm::State& s) const;
  Trial run_trial(double eps, double t_end_s, double dt_s) override;
  void accept(double, double) override { committed_state_ = model_.state(); }
  std::vector<std::byte> save_committed() const override;
  rticm::Rticm model_;
  rticm::State committed_state_;
  SurrogateInSitu in_situ_;
};

// The DEM point is rve_fmu::RvePoint (coupling/rve_fmu/rve_point.hpp), a MaterialPoint itself; the
// factory makes it with RvePoint::uniaxial and restores it with RvePoint::from_checkpoint.

}  // namespace sscm::coupling
