// RTiCM (Pruiksma et al. 2015) integrated with SUNDIALS CVODE; see rticm.hpp for the equations.
//
// Per step the ODE system is, with tau the local time in years (0 <= tau <= h),
// w = tau / h and eps(tau) = eps_0 + (eps_end - eps_0) w:
//
//   y0 = eps_i:            dy0/dtau = f(eps, y0) = sigmadot_ref (c_m - c_md) (c_m/c_mref)^(-1/b)
//   y1 = d eps_i/d eps_end: dy1/dtau = f_y y1 + f_eps w          (forward sensitivity)
//
// with sigma = sigma_ref + (eps - y0)/c_md and c_m - c_md = (y0 + (c_mref - c_md) sigma_ref)/sigma
// (the definition c_m = (eps + c_mref sigma_ref)/sigma rearranged with eps = eps_e + eps_i; this
// form has no cancellation in c_m - c_md). With g(c) = (c - c_md)(c/c_mref)^(-1/b):
//   f_y   = sigmadot_ref g'(c_m) dc_m/dy0,   dc_m/dy0 = c_m / (sigma c_md),
//   f_eps = sigmadot_ref g'(c_m) dc_m/deps = -f_y (c_m - c_md)/c_m,
//   g'(c) = (c/c_mref)^(-1/b) (1 - (c - c_md)/(b c)).
// The model's domain is sigma > 0 (compressive effective stress) and c_m > c_md. The second
// holds automatically on the first: c_m - c_md = (eps_i + (c_mref - c_md) sigma_ref)/sigma, which
// is positive at the reference state and eps_i never decreases (f >= 0 there).
#include "coupling/surrogates/rticm/rticm.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <type_traits>
#include <utility>

#include "coupling/surrogates/parameters.hpp"

namespace sscm::rticm {

namespace {

std::string range_message(const char* name, const char* range, double value) {
  std::ostringstream os;
  os.precision(17);
  os << "RTiCM parameter " << name << " must be in " << range << "; got " << value;
  return os.str();
}

void check_range(const char* name, double v, double lo, bool lo_open, double hi, bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    throw InvalidParameter(range_message(name, range.str().c_str(), v));
  }
}

/// Everything the right-hand side needs for one step (constant during the step).
struct StepData {
  double c_md = 0, c_mref = 0, sigma_ref = 0, rate_ref_per_yr = 0, inv_b = 0, b = 0;
  double eps_start = 0, eps_end = 0, h_yr = 1;
  // Set by the right-hand side when an evaluation left the domain (CVODE then retries smaller).
  bool left_domain = false;
  double last_bad_sigma = 0;
};

/// The rate and its derivative at one point; ok = false outside the domain.
struct Rate {
  bool ok = false;
  double sigma = 0;   // MPa
  double c_m = 0;     // 1/MPa
  double excess = 0;  // c_m - c_md (1/MPa)
  double f = 0;       // d eps_i/dtau (1/yr)
  double f_y = 0;     // d f / d eps_i (1/yr)
};

Rate evaluate(const StepData& d, double eps, double eps_i) {
  Rate r;
  r.sigma = d.sigma_ref + (eps - eps_i) / d.c_md;
  const double u = eps_i + (d.c_mref - d.c_md) * d.sigma_ref;  // (c_m - c_md) sigma
  if (!(r.sigma > 0.0) || !(u > 0.0)) return r;
  r.excess = u / r.sigma;
  r.c_m = d.c_md + r.excess;
  const double isotach_factor = std::pow(r.c_m / d.c_mref, -d.inv_b);
  if (!std::isfinite(isotach_factor)) return r;
  r.f = d.rate_ref_per_yr * r.excess * isotach_factor;
  const double g_prime = isotach_factor * (1.0 - r.excess / (d.b * r.c_m));
  r.f_y = d.rate_ref_per_yr * g_prime * r.c_m / (r.sigma * d.c_md);
  r.ok = std::isfinite(r.f) && std::isfinite(r.f_y);
  return r;
}

int rticm_rhs(sunrealtype tau, N_Vector y, N_Vector ydot, void* user_data) {
  auto& d = *static_cast<StepData*>(user_data);
  const double* yv = N_VGetArrayPointer(y);
  double* dv = N_VGetArrayPointer(ydot);
  const double w = std::min(1.0, std::max(0.0, tau / d.h_yr));
  const double eps = d.eps_start + (d.eps_end - d.eps_start) * w;
  const Rate r = evaluate(d, eps, yv[0]);
  if (!r.ok) {
    // Recoverable: a trial iterate overshot eps_i; CVODE retries with a smaller step. If the
    // true path leaves the domain CVODE gives up and step() reports it.
    d.left_domain = true;
    d.last_bad_sigma = r.sigma;
    return 1;
  }
  dv[0] = r.f;
  dv[1] = r.f_y * (yv[1] - w * r.excess / r.c_m);
  return 0;
}

void rticm_error_handler(int /*error_code*/, const char* module, const char* function, char* msg,
                         void* user_data) {
  try {
    auto& text = *static_cast<std::string*>(user_data);
    text = std::string(module ? module : "") + "::" + (function ? function : "") + ": " + (msg ? msg : "");
  } catch (...) {
  }
}

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

}  // namespace

void validate(const Parameters& p) {
  namespace def = sscm::surrogates::parameter;
  auto check = [](const dem::Parameter& d, double value) {
    if (std::string problem = def::out_of_range(d, value); !problem.empty())
      throw InvalidParameter("RTiCM parameter " + problem);
  };
  check(def::C_m_per_MPa, p.compressibility_per_MPa);
  check(def::cmd_factor, p.cmd_factor);
  check(def::cmref_factor, p.cmref_factor);
  if (!(p.cmref_factor > p.cmd_factor)) {
    std::ostringstream range;
    range << "(cmd_factor = " << p.cmd_factor << ", 10] (c_mref > c_md, else the reference isotach "
          << "has no creep)";
    throw InvalidParameter(range_message("cmref_factor", range.str().c_str(), p.cmref_factor));
  }
  check(def::b, p.b);
  check(def::sigma_ref_rate_MPa_per_yr, p.sigma_ref_rate_MPa_per_yr);
  check_range("sigma_v0_MPa (the reference stress sigma_ref)", p.sigma_ref_MPa, def::kReferenceStressMPa.lo,
              def::kReferenceStressMPa.lo_open, def::kReferenceStressMPa.hi,
              def::kReferenceStressMPa.hi_open);
  check(def::rtol, p.rtol);
  check(def::atol_strain, p.atol_strain);
  // The largest isotach factor, at c_m -> c_md, must be a finite double.
  if (!std::isfinite(std::pow(p.cmd_factor / p.cmref_factor, -1.0 / p.b)))
    throw InvalidParameter(
        range_message("b", "a range where (cmd_factor/cmref_factor)^(-1/b) is finite", p.b));
}

// ---- CVODE objects, RAII -------------------------------------------------------------------

struct Rticm::Solver {
  struct ContextDeleter {
    void operator()(SUNContext c) const { SUNContext_Free(&c); }
  };
  struct VectorDeleter {
    void operator()(N_Vector v) const { N_VDestroy(v); }
  };
  struct MatrixDeleter {
    void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
  };
  struct LinSolDeleter {
    void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
  };
  struct CvodeDeleter {
    void operator()(void* m) const { CVodeFree(&m); }
  };
  // Declaration order = construction order; destruction runs in reverse (CVODE memory first,
  // the context last).
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> context;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> abstol;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> matrix;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter> linear_solver;
  std::unique_ptr<void, CvodeDeleter> cvode;
  StepData data;
  std::string last_error;

  static void check(int flag, const char* what) {
    if (flag < 0)
      throw std::runtime_error(std::string("RTiCM: CVODE setup failed in ") + what + " (" + flag_name(flag) +
                               ")");
  }
  template <class T>
  static T* non_null(T* p, const char* what) {
    if (!p) throw std::runtime_error(std::string("RTiCM: SUNDIALS could not create ") + what);
    return p;
  }

  explicit Solver(const Parameters& p) {
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx)
      throw std::runtime_error("RTiCM: SUNContext_Create failed");
    context.reset(ctx);
    y.reset(non_null(N_VNew_Serial(2, ctx), "N_Vector"));
    abstol.reset(non_null(N_VNew_Serial(2, ctx), "N_Vector"));
    matrix.reset(non_null(SUNDenseMatrix(2, 2, ctx), "dense SUNMatrix"));
    linear_solver.reset(non_null(SUNLinSol_Dense(y.get(), matrix.get(), ctx), "dense linear solver"));
    cvode.reset(non_null(CVodeCreate(CV_BDF, ctx), "CVODE memory"));
    void* mem = cvode.get();
    N_VConst(0.0, y.get());
    check(CVodeInit(mem, rticm_rhs, 0.0, y.get()), "CVodeInit");
    // eps_i in strain units (atol_strain); its sensitivity is dimensionless, O(0.01..1); 1e-10
    // absolute is far below what a tangent needs and adds only a few steps.
    double* at = N_VGetArrayPointer(abstol.get());
    at[0] = p.atol_strain;
    at[1] = 1e-10;
    check(CVodeSVtolerances(mem, p.rtol, abstol.get()), "CVodeSVtolerances");
    check(CVodeSetLinearSolver(mem, linear_solver.get(), matrix.get()), "CVodeSetLinearSolver");
    // No Jacobian function: CVODE's difference-quotient dense Jacobian (2 extra right-hand sides)
    // only steers the Newton iteration, never the accuracy.
    check(CVodeSetUserData(mem, &data), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(mem, rticm_error_handler, &last_error), "CVodeSetErrHandlerFn");
    check(CVodeSetMaxNumSteps(mem, 200000), "CVodeSetMaxNumSteps");
    data.c_md = p.c_md();
    data.c_mref = p.c_mref();
    data.sigma_ref = p.sigma_ref_MPa;
    data.rate_ref_per_yr = p.sigma_ref_rate_MPa_per_yr;
    data.b = p.b;
    data.inv_b = 1.0 / p.b;
  }
};

// ---- Rticm ---------------------------------------------------------------------------------

Rticm::Rticm(const Parameters& p) : params_(p) {
  validate(params_);
  solver_ = std::make_unique<Solver>(params_);
  state_.sigma_MPa = params_.sigma_ref_MPa;
  state_.tangent_MPa = 1.0 / params_.c_md();
}

Rticm::~Rticm() = default;
Rticm::Rticm(Rticm&&) noexcept = default;
Rticm& Rticm::operator=(Rticm&&) noexcept = default;

double Rticm::c_m() const {
  return params_.c_md() +
         (state_.eps_inelastic + (params_.c_mref() - params_.c_md()) * params_.sigma_ref_MPa) /
             state_.sigma_MPa;
}

double Rticm::inelastic_rate_per_s() const {
  const Rate r = evaluate(solver_->data, state_.eps, state_.eps_inelastic);
  return r.ok ? r.f / seconds_per_year : std::nan("");
}

void Rticm::set_state(const State& s) {
  for (double v : {s.time_s, s.eps, s.eps_inelastic, s.sigma_MPa, s.tangent_MPa})
    if (!std::isfinite(v)) throw std::invalid_argument("RTiCM: restored state has a non-finite value");
  const Rate r = evaluate(solver_->data, s.eps, s.eps_inelastic);
  if (!r.ok)
    throw std::invalid_argument(
        "RTiCM: restored state lies outside the model's domain "
        "(effective stress must be > 0 and c_m > c_md)");
  state_ = s;
}

void Rticm::impose_instantaneous_strain(double eps) {
  if (!std::isfinite(eps)) throw std::invalid_argument("RTiCM: imposed strain is not finite");
  const Rate r = evaluate(solver_->data, eps, state_.eps_inelastic);
  if (!r.ok) {
    std::ostringstream os;
    os << "RTiCM: imposing eps_zz = " << eps << " gives effective stress " << r.sigma
       << " MPa: the model is defined for compressive (positive) effective stress only";
    throw StepFailure(StepFailure::Cause::outside_domain, os.str());
  }
  state_.eps = eps;
  state_.sigma_MPa = r.sigma;
  state_.tangent_MPa = 1.0 / params_.c_md();
}

void Rticm::step(double eps_end, double h_seconds) {
  if (!std::isfinite(eps_end)) throw std::invalid_argument("RTiCM: eps_zz at the step end is not finite");
  if (!(h_seconds > 0.0) || !std::isfinite(h_seconds))
    throw std::invalid_argument("RTiCM: step size must be positive and finite");
  const double c_md = params_.c_md();

  // eps_i never decreases, so sigma_end <= sigma_ref + (eps_end - eps_i(start))/c_md; and
  // sigma is linear in eps along the step up to that monotone eps_i, so it is least at an end.
  const double sigma_end_bound = params_.sigma_ref_MPa + (eps_end - state_.eps_inelastic) / c_md;
  if (!(sigma_end_bound > 0.0)) {
    std::ostringstream os;
    os.precision(10);
    os << "RTiCM: the step to eps_zz = " << eps_end
       << " makes the effective stress tensile (<= " << sigma_end_bound
       << " MPa at the step end): the model is defined for sigma > 0 only";
    throw StepFailure(StepFailure::Cause::outside_domain, os.str());
  }

  Solver& s = *solver_;
  StepData& d = s.data;
  d.eps_start = state_.eps;
  d.eps_end = eps_end;
  d.h_yr = h_seconds / seconds_per_year;
  d.left_domain = false;
  s.last_error.clear();

  // Fresh start from the plain state: no history of earlier steps enters this one.
  double* yv = N_VGetArrayPointer(s.y.get());
  yv[0] = state_.eps_inelastic;
  yv[1] = 0.0;
  void* mem = s.cvode.get();
  Solver::check(CVodeReInit(mem, 0.0, s.y.get()), "CVodeReInit");
  Solver::check(CVodeSetStopTime(mem, d.h_yr), "CVodeSetStopTime");
  sunrealtype t_reached = 0.0;
  const int flag = CVode(mem, d.h_yr, s.y.get(), &t_reached, CV_NORMAL);

  stats_ = {};
  CVodeGetNumSteps(mem, &stats_.internal_steps);
  CVodeGetNumRhsEvals(mem, &stats_.rhs_evaluations);
  CVodeGetNumJacEvals(mem, &stats_.jacobian_evaluations);
  CVodeGetNumErrTestFails(mem, &stats_.error_test_failures);
  CVodeGetNumNonlinSolvConvFails(mem, &stats_.nonlinear_convergence_failures);

  if (flag < 0) {
    std::ostringstream os;
    os.precision(10);
    os << "RTiCM: CVODE failed with " << flag_name(flag) << " (" << flag << ") at "
       << t_reached * seconds_per_year << " s of a " << h_seconds << " s step to eps_zz = " << eps_end;
    if (d.left_domain)
      os << "; the right-hand side was evaluated outside the domain (effective stress " << d.last_bad_sigma
         << " MPa)";
    if (!s.last_error.empty()) os << "; " << s.last_error;
    throw StepFailure(StepFailure::Cause::solver, os.str());
  }
  const Rate end = evaluate(d, eps_end, yv[0]);
  if (!end.ok) {
    std::ostringstream os;
    os << "RTiCM: the step to eps_zz = " << eps_end << " ends outside the domain (effective stress "
       << end.sigma << " MPa)";
    throw StepFailure(StepFailure::Cause::outside_domain, os.str());
  }
  // Commit.
  state_.time_s += h_seconds;
  state_.eps = eps_end;
  state_.eps_inelastic = yv[0];
  state_.sigma_MPa = end.sigma;
  state_.tangent_MPa = (1.0 - yv[1]) / c_md;
}

}  // namespace sscm::rticm
