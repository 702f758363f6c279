// Rate-type isotach compaction model (RTiCM) of Pruiksma, Bakker, Breunese, Kroon & Fokker
// (2015, IJRMMS 78, "Isotach formulation of the rate type compaction model for sandstone"), in
// the one-dimensional (uniaxial-strain) form NAM (2021) and TNO use for Groningen:
//
//   eps     = eps_e + eps_i                                   (total vertical strain)
//   eps_e   = c_md (sigma - sigma_ref)                        (direct, elastic part)
//   deps_i/dt = sigmadot_ref (c_m - c_md) (c_m / c_mref)^(-1/b)   (secular, inelastic part)
//   c_m     = (eps_e + eps_i + c_mref sigma_ref) / sigma      (the isotach the state lies on)
//
// sigma is the effective vertical stress (MPa, compression positive); strains are shortening
// positive and measured from the reference (in-situ) state, where sigma = sigma_ref and
// eps = eps_i = 0, so that c_m = c_mref (the reference isotach). NAM 2021 values:
// c_md = 0.4 C_m, c_mref = 0.8 C_m, b = 0.021, sigmadot_ref = 3.16e-5 MPa/yr.
//
// The model is strain driven (as the DEM material point is): `step(eps_end, h)` takes the total
// strain at the end of a step of h seconds, interpolates eps(t) linearly from the value at the
// step start, and integrates eps_i with SUNDIALS CVODE (BDF, dense direct solver; the equation is
// stiff, 1/b = 47.6). CVODE is re-initialised at the start of every step from the plain state
// (eps, eps_i, sigma, time): none of CVODE's multistep history is carried across steps, by
// design, so a restored state continues bitwise like the original (exact rollback) at the cost
// of a fresh order-1 start per step. The state is plain doubles (`State`).
//
// Alongside eps_i CVODE integrates its sensitivity s = d eps_i(t) / d eps_end (one more linear
// ODE), which gives the consistent tangent of the step, d sigma_end / d eps_end = (1 - s)/c_md:
// 1/c_md for a step short against the creep time, the slope of the relaxed response for a long
// one. That is what a strain-driven Newton iteration of the column solver needs.
//
// No FMI here: coupling/surrogates/rticm/rticm_model.cpp maps the FMU
// variables to this class.
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "coupling/surrogates/parameters.hpp"

namespace sscm::rticm {

/// Seconds in the year the rate parameter is given in (Julian year).
inline constexpr double seconds_per_year = 365.25 * 86400.0;

/// A parameter outside its range; the message names the parameter, the range and the value.
struct InvalidParameter : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
/// A step that could not be completed: it leaves the model's domain (tensile effective stress)
/// or CVODE failed (the message names its return flag). The model's state is left unchanged.
/// `cause` tells the two apart, so the FMU can report which one (a master may treat them alike,
/// but a log reader wants to know whether the law or the integrator gave up).
struct StepFailure : std::runtime_error {
  enum class Cause { outside_domain, solver };
  StepFailure(Cause c, const std::string& what) : std::runtime_error(what), cause(c) {}
  Cause cause;
};

/// Constant for a run. Defaults and ranges: coupling/surrogates/parameters.hpp (checked by
/// `validate` and the constructor; cmref_factor also above cmd_factor).
struct Parameters {
  double compressibility_per_MPa = surrogates::parameter::C_m_per_MPa.default_value;  // C_m (1/MPa)
  double cmd_factor = surrogates::parameter::cmd_factor.default_value;                // c_md / C_m
  double cmref_factor = surrogates::parameter::cmref_factor.default_value;            // c_mref / C_m
  double b = surrogates::parameter::b.default_value;                                  // rate exponent (-)
  double sigma_ref_rate_MPa_per_yr =
      surrogates::parameter::sigma_ref_rate_MPa_per_yr.default_value;  // MPa/yr
  double sigma_ref_MPa = 35.0;  // reference (in-situ) effective stress (MPa), in (0, 1e3]
  double rtol = surrogates::parameter::rtol.default_value;                // CVODE relative tolerance
  double atol_strain = surrogates::parameter::atol_strain.default_value;  // CVODE absolute tolerance on eps_i

  double c_md() const { return cmd_factor * compressibility_per_MPa; }      // 1/MPa
  double c_mref() const { return cmref_factor * compressibility_per_MPa; }  // 1/MPa
};

/// Throws InvalidParameter naming the first parameter out of range.
void validate(const Parameters& p);

/// The whole dynamic state: plain doubles, bitwise copyable.
struct State {
  double time_s = 0.0;         // model time (s)
  double eps = 0.0;            // total vertical strain (-), shortening positive
  double eps_inelastic = 0.0;  // eps_i (-)
  double sigma_MPa = 0.0;      // effective vertical stress (MPa), = sigma_ref + (eps - eps_i)/c_md
  double tangent_MPa = 0.0;    // d sigma / d eps of the last step (MPa); 1/c_md before any step
};

/// Counters of the last step (diagnostics, not state).
struct StepStats {
  long internal_steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;
};

class Rticm {
 public:
  /// Validates `p` (throws InvalidParameter) and starts in the reference state at time 0.
  explicit Rticm(const Parameters& p);
  ~Rticm();
  Rticm(Rticm&&) noexcept;
  Rticm& operator=(Rticm&&) noexcept;
  Rticm(const Rticm&) = delete;
  Rticm& operator=(const Rticm&) = delete;

  /// Advances by `h_seconds` (> 0, finite) with the total strain going linearly from its
  /// current value to `eps_end` (finite). Throws StepFailure, with the state unchanged, when
  /// the effective stress would become tensile or CVODE fails; std::invalid_argument for a
  /// non-finite eps_end or a non-positive h.
  void step(double eps_end, double h_seconds);

  /// Applies a total strain instantaneously (the h -> 0 limit: purely elastic, eps_i fixed).
  /// For a start from an imposed initial strain. Same failure rule as step().
  void impose_instantaneous_strain(double eps);

  const State& state() const { return state_; }
  /// Replaces the state (a saved one). Throws std::invalid_argument for non-finite values or a
  /// state outside the domain (sigma <= 0 or c_m <= c_md).
  void set_state(const State& s);

  const Parameters& parameters() const { return params_; }
  const StepStats& last_step_stats() const { return stats_; }

  double sigma_MPa() const { return state_.sigma_MPa; }
  double eps() const { return state_.eps; }
  double eps_inelastic() const { return state_.eps_inelastic; }
  double tangent_MPa() const { return state_.tangent_MPa; }
  double time_s() const { return state_.time_s; }
  /// The isotach of the current state, c_m = (eps + c_mref sigma_ref) / sigma (1/MPa).
  double c_m() const;
  /// The inelastic strain rate of the current state (1/s).
  double inelastic_rate_per_s() const;

 private:
  struct Solver;  // CVODE objects (RAII), in rticm.cpp
  Parameters params_;
  State state_;
  StepStats stats_;
  std::unique_ptr<Solver> solver_;
};

}  // namespace sscm::rticm
