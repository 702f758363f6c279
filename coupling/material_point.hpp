// The material point a reservoir column solver (PETSc SNES) talks to: one point of the column
// whose constitutive response is a grain-scale RVE or a continuum law, driven by the total
// vertical strain under uniaxial-strain (oedometric) conditions. Shaped for a Newton solver, in
// the pattern of OpenSees' UniaxialMaterial (setTrialStrain / commitState) and deal.II's
// quadrature-point history: a trial never touches the committed state, so the solver holds no
// rollback logic; the rollback (FMI save/restore, a copy of the committed DEM sample, a copy of
// plain state) lives inside each implementation.
//
// Units are SI: stresses in Pa (effective, compression positive), strains from the in-situ
// state (shortening positive), time in s.
//
// Call sequence of a Newton master:
//
//   auto& mp = *points[k];                       // committed at the in-situ state, time 0
//   for (each load step dt) {
//     for (each Newton iteration) {
//       const Trial& r = mp.trial(eps_k, dt);    // from the committed state; memoised
//       if (r.refusal == Refusal::cut_increment) ... cut the step (nothing to roll back)
//       if (r.refusal == Refusal::material_failure) ... stop, naming the point
//       ... r.response.sigma_v_Pa, r.response.tangent_Pa ...
//     }
//     mp.commit(eps_converged, dt);              // reuses the memo when it is that trial
//   }
//
// Equal arguments give a bitwise-equal answer: trial(e, dt) twice costs one evaluation, and
// trial(e1, dt), trial(e2, dt), trial(e1, dt) gives the first answer again.
//
// Continued trials (set_continue_trials, for laws that allow it: can_continue()). A quasi-static
// rate-independent law may take a trial that goes on in the direction of the trial before it
// (|e2 - c| > |e1 - c| on the same side of the committed strain c, the same dt) from that trial's
// end state instead of from the committed state: the step to e2 is then taken in two parts, c to
// e1 and e1 to e2, which a path-independent law answers as one, and a corrective trial of a few
// tenths of a per cent of the step costs a few per cent of one (the DEM point: 22 time steps
// against 314). Its answer depends on the trial it continued, so each trial keeps its chain (the
// strains of its parts from the committed state), and a commit that has to run a trial again
// runs its chain. The memo's answers stay those of the trials as they ran. A continued part reads
// a stiffer response than a step from the committed state to the same strain, so a master that
// brackets its root with both kinds can cycle (a fresh trial short, its continuation past the
// target, the next fresh one short again); once a trial turns back from a continued one, the
// step's later trials (same dt) all start from the committed state, until the next commit.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "coupling/schema/point_variables.hpp"

namespace sscm::coupling {

using schema::Refusal;

/// The constitutive response of a point at the end of a (trial) step. SI units.
struct Response {
  double sigma_v_Pa = 0.0;     // effective vertical stress, compression positive
  double sigma_h_Pa = 0.0;     // effective horizontal stress (mean of x and y), compression positive
  double tangent_Pa = 0.0;     // d sigma_v / d eps_v (constrained modulus) of the step
  bool tangent_exact = false;  // true: the exact derivative of the end stress; false: a secant
  double porosity = 0.0;       // current porosity (fraction)
  double eps_vol = 0.0;        // volumetric strain from the in-situ state, shortening positive
};

/// Figures only a DEM sample has (absent for the continuum laws, instead of fake zeros).
struct DemDiagnostics {
  std::int64_t broken_grains = 0;  // grains removed after failure (cumulative)
  std::int64_t contacts = 0;       // grain-grain contacts carrying force
  double unbalanced_ratio = 0.0;   // mean unbalanced over mean contact force (-)
  double inertial_number = 0.0;    // of the loading (-)
  double particle_steps = 0.0;     // cumulative cost
};

/// The outcome of a trial (or of the committed state: refusal none).
struct Trial {
  Refusal refusal = Refusal::none;
  std::string reason;  // why it was refused; empty when accepted
  Response response;
  std::optional<DemDiagnostics> dem;
  bool ok() const { return refusal == Refusal::none; }
};

/// commit() of a trial that was refused.
struct CommitRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class MaterialPoint {
 public:
  virtual ~MaterialPoint() = default;
  MaterialPoint(const MaterialPoint&) = delete;
  MaterialPoint& operator=(const MaterialPoint&) = delete;

  /// The response from the committed state to total vertical strain `eps` at committed_time() +
  /// dt_s (dt_s >= 0, finite, else std::invalid_argument; eps finite). The committed state is
  /// untouched. The last few trials are memoised: equal arguments return the stored answer.
  /// dt_s = 0 with eps = committed_eps() is the committed state itself.
  const Trial& trial(double eps, double dt_s);
  /// Makes the trial (eps, dt_s) the committed state: reuses the memo when that trial was the
  /// last one computed, re-runs it otherwise. Throws CommitRefused when the trial is refused.
  void commit(double eps, double dt_s);

  const Trial& committed() const { return committed_; }
  double committed_eps() const { return committed_eps_; }
  double committed_time() const { return committed_time_; }

  /// The committed state as bytes, restorable in another process by the implementation's
  /// restore function (coupling/points/factory.hpp restores any kind).
  std::vector<std::byte> checkpoint() const;
  /// "linear", "rticm", "rve", "fmu", "mock".
  virtual std::string_view kind() const = 0;
  /// Trials actually computed (memo misses), commits that had to re-run. Not state.
  std::int64_t trials_computed() const { return trials_computed_; }
  /// Of those, the ones that continued the trial before (file comment). Not state.
  std::int64_t trials_continued() const { return trials_continued_; }
  /// The DEM work of the computed trials: time steps x grains (0 for a continuum law). Not state.
  double trial_particle_steps() const { return trial_particle_steps_; }
  /// Lets a trial continue the one before it when the law allows it (file comment); off by
  /// default. Not state: a restored point takes it again from its owner.
  void set_continue_trials(bool on) { continue_trials_ = on; }
  /// Whether trials may continue one another: set_continue_trials and the law's can_continue().
  bool continues_trials() const { return continue_trials_ && can_continue(); }
  /// Whether trial(eps, dt_s), if the memo does not hold it, would continue the live trial.
  bool would_continue(double eps, double dt_s) const;
  /// Wall seconds spent computing trials (not state).
  double trial_seconds() const { return trial_seconds_; }

 protected:
  MaterialPoint() = default;
  /// Sets the committed state (construction, restore from a checkpoint).
  void set_committed(const Trial& committed, double eps, double time_s);

  /// Computes the response from the committed state to `eps` at `t_end_s` (dt_s = t_end_s -
  /// committed_time() > 0, or == 0 only with a different eps). May leave the implementation's
  /// live state at the trial's end, but must not change what accept()/save_committed() see as
  /// committed until accept() is called. Refusals are returned, not thrown; exceptions are for
  /// programming errors and bad input.
  virtual Trial run_trial(double eps, double t_end_s, double dt_s) = 0;
  /// Whether continue_trial may be called (a quasi-static, rate-independent law). Default: no.
  virtual bool can_continue() const { return false; }
  /// Computes the response at `eps` from the end state of the last run_trial or continue_trial,
  /// which was accepted and lies between the committed strain and `eps` (file comment); the
  /// response's tangent is the secant from the committed state. Called only when can_continue().
  virtual Trial continue_trial(double eps, double t_end_s, double dt_s);
  /// Called right after run_trial(eps, t_end_s) (or continue_trial) returned an accepted trial:
  /// make its end state the committed one.
  virtual void accept(double eps, double t_end_s) = 0;
  /// The implementation's committed state as bytes (no pointers).
  virtual std::vector<std::byte> save_committed() const = 0;

 private:
  struct Memo {
    double eps, dt;
    Trial trial;
    std::vector<double> chain;  // the strains of its parts, from the committed state (empty: none ran)
  };
  const Memo& memo_entry(double eps, double dt_s);
  bool may_continue(double dt_s) const;
  void count_work(const Trial& t, bool continued);
  Trial run_chain(const std::vector<double>& chain, double dt_s);
  static constexpr std::size_t memo_size = 4;
  std::vector<Memo> memo_;         // most recent last
  bool last_run_is_live_ = false;  // the implementation's live state is the last computed trial's
  bool last_run_ok_ = false;       // ... and that trial was accepted
  double last_run_eps_ = 0.0, last_run_dt_ = 0.0;
  std::vector<double> live_chain_;  // the chain of the live state
  bool continue_trials_ = false;
  bool turned_back_ = false;  // a trial of dt turned_back_dt_ turned back from a continued one
  double turned_back_dt_ = 0.0;
  std::int64_t trials_continued_ = 0;
  double trial_particle_steps_ = 0.0, live_particle_steps_ = 0.0;
  Trial committed_;
  double committed_eps_ = 0.0;
  double committed_time_ = 0.0;
  std::int64_t trials_computed_ = 0;
  double trial_seconds_ = 0.0;
};

/// The framing of checkpoint() bytes, a sealed blob (dem/common/binary.hpp, tag "SSCMMPT3"):
/// kind, committed eps/time/trial, the implementation's bytes, the checksum. Parsed by
/// coupling/points/factory.hpp.
struct CheckpointHeader {
  std::string kind;
  double committed_eps = 0.0;
  double committed_time = 0.0;
  Trial committed;
  std::span<const std::byte> body;  // the implementation's bytes (a view into the input)
};
/// Throws std::runtime_error with a one-line reason for bytes that are not a material-point
/// checkpoint: damaged (checksum mismatch), an older format, truncated, another kind of blob.
CheckpointHeader parse_checkpoint(std::span<const std::byte> bytes);

/// A material point defined by a function, for testing masters (libcosim's mock_slave). The law
/// maps (target eps, time at the end of the step, committed eps, committed response) to a
/// trial: plain values, so the mock's committed state is the last committed trial. With a
/// `continuation` law the mock continues trials (can_continue()): it maps (eps, t_end_s, the live
/// trial's eps, the live trial) to the continued trial.
class MockMaterialPoint final : public MaterialPoint {
 public:
  using Law = std::function<Trial(double eps, double t_end_s, double committed_eps, const Trial& committed)>;
  MockMaterialPoint(Law law, Response in_situ, Law continuation = {});
  std::string_view kind() const override { return "mock"; }
  /// Calls of the law so far (refused ones included); not part of the state.
  std::int64_t law_calls() const { return law_calls_; }

 private:
  Trial run_trial(double eps, double t_end_s, double dt_s) override;
  bool can_continue() const override { return static_cast<bool>(continuation_); }
  Trial continue_trial(double eps, double t_end_s, double dt_s) override;
  void accept(double, double) override {}
  std::vector<std::byte> save_committed() const override { return {}; }
  Law law_, continuation_;
  std::int64_t law_calls_ = 0;
  Trial live_;  // the last trial the laws computed, at live_eps_
  double live_eps_ = 0.0;
};

}  // namespace sscm::coupling
