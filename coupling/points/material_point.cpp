// The MaterialPoint base (memo of trials, commit, checkpoint framing) and MockMaterialPoint; the
// contract is documented in coupling/material_point.hpp.
#include "coupling/material_point.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <string>

#include "dem/common/binary.hpp"

namespace sscm::coupling {
namespace {

// Version 3: sealed (checksum). Version 2's tag was written in the other byte order.
constexpr std::uint64_t kCheckpointTag = dem::common::blob_tag("SSCMMPT3");
constexpr std::uint64_t kCheckpointTag2 = 0x3254504d4d435353ull;

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void check_arguments(double eps, double dt_s) {
  if (!std::isfinite(eps))
    throw std::invalid_argument("MaterialPoint::trial: eps must be finite; got " + std::to_string(eps));
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s))
    throw std::invalid_argument("MaterialPoint::trial: dt_s must be finite and >= 0; got " +
                                std::to_string(dt_s));
}

// Plain fields of a Trial; the reason is written separately (a string).
struct TrialFields {
  std::uint8_t refusal;
  std::uint8_t has_dem;
  std::uint8_t tangent_exact;
  double sigma_v_Pa, sigma_h_Pa, tangent_Pa, porosity, eps_vol;
  DemDiagnostics dem;
};

void put_trial(dem::common::ByteWriter& w, const Trial& t) {
  TrialFields f{};
  f.refusal = static_cast<std::uint8_t>(t.refusal);
  f.has_dem = t.dem.has_value();
  f.tangent_exact = t.response.tangent_exact;
  f.sigma_v_Pa = t.response.sigma_v_Pa;
  f.sigma_h_Pa = t.response.sigma_h_Pa;
  f.tangent_Pa = t.response.tangent_Pa;
  f.porosity = t.response.porosity;
  f.eps_vol = t.response.eps_vol;
  if (t.dem) f.dem = *t.dem;
  // Field by field: the struct's padding is indeterminate, and checkpoints are compared as bytes.
  w.put(f.refusal);
  w.put(f.has_dem);
  w.put(f.tangent_exact);
  w.put(f.sigma_v_Pa);
  w.put(f.sigma_h_Pa);
  w.put(f.tangent_Pa);
  w.put(f.porosity);
  w.put(f.eps_vol);
  w.put(f.dem.broken_grains);
  w.put(f.dem.contacts);
  w.put(f.dem.unbalanced_ratio);
  w.put(f.dem.inertial_number);
  w.put(f.dem.particle_steps);
  w.put_string(t.reason);
}

Trial get_trial(dem::common::ByteReader& r) {
  Trial t;
  const auto refusal = r.get<std::uint8_t>();
  if (refusal > 2) throw std::runtime_error("material-point checkpoint: bad refusal code");
  t.refusal = static_cast<Refusal>(refusal);
  const bool has_dem = r.get<std::uint8_t>() != 0;
  t.response.tangent_exact = r.get<std::uint8_t>() != 0;
  t.response.sigma_v_Pa = r.get<double>();
  t.response.sigma_h_Pa = r.get<double>();
  t.response.tangent_Pa = r.get<double>();
  t.response.porosity = r.get<double>();
  t.response.eps_vol = r.get<double>();
  DemDiagnostics d;
  d.broken_grains = r.get<std::int64_t>();
  d.contacts = r.get<std::int64_t>();
  d.unbalanced_ratio = r.get<double>();
  d.inertial_number = r.get<double>();
  d.particle_steps = r.get<double>();
  if (has_dem) t.dem = d;
  t.reason = r.get_string();
  return t;
}

}  // namespace

const Trial& MaterialPoint::trial(double eps, double dt_s) { return memo_entry(eps, dt_s).trial; }

Trial MaterialPoint::continue_trial(double, double, double) {
  throw std::logic_error("MaterialPoint::continue_trial: this law does not continue trials");
}

// A trial of dt_s may go on from the live one: an accepted trial of the same step, and no trial
// of this step has turned back from a continued one (material_point.hpp).
bool MaterialPoint::may_continue(double dt_s) const {
  return continues_trials() && last_run_is_live_ && last_run_ok_ && same_bits(last_run_dt_, dt_s) &&
         !(turned_back_ && same_bits(turned_back_dt_, dt_s));
}

// ... and trial(eps, dt_s) does: further from the committed strain on the live trial's side.
bool MaterialPoint::would_continue(double eps, double dt_s) const {
  return may_continue(dt_s) && (eps - last_run_eps_) * (last_run_eps_ - committed_eps_) > 0.0;
}

const MaterialPoint::Memo& MaterialPoint::memo_entry(double eps, double dt_s) {
  check_arguments(eps, dt_s);
  for (auto it = memo_.rbegin(); it != memo_.rend(); ++it)
    if (same_bits(it->eps, eps) && same_bits(it->dt, dt_s)) return *it;
  Memo m{eps, dt_s, {}, {}};
  if (dt_s == 0.0 && same_bits(eps, committed_eps_)) {
    m.trial = committed_;  // no step at all: the committed state; the live state is not moved
  } else {
    const bool could = may_continue(dt_s);
    const bool go_on = would_continue(eps, dt_s);
    if (could && !go_on && live_chain_.size() > 1) {
      turned_back_ = true;
      turned_back_dt_ = dt_s;
    }
    if (go_on) m.chain = live_chain_;
    m.chain.push_back(eps);
    // The live state moves as soon as the law starts: if it throws, no memo entry is live.
    last_run_is_live_ = false;
    const auto t0 = std::chrono::steady_clock::now();
    m.trial = go_on ? continue_trial(eps, committed_time_ + dt_s, dt_s)
                    : run_trial(eps, committed_time_ + dt_s, dt_s);
    trial_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++trials_computed_;
    if (go_on) ++trials_continued_;
    count_work(m.trial, go_on);
    last_run_is_live_ = true;
    last_run_ok_ = m.trial.ok();
    last_run_eps_ = eps;
    last_run_dt_ = dt_s;
    live_chain_ = m.chain;
  }
  if (memo_.size() == memo_size) memo_.erase(memo_.begin());
  memo_.push_back(std::move(m));
  return memo_.back();
}

// Adds a computed trial's DEM work (its cumulative particle-steps less those of the state it
// started from: the committed one, or the live trial's when it continued that one).
void MaterialPoint::count_work(const Trial& t, bool continued) {
  if (!t.dem) return;
  const double from =
      continued ? live_particle_steps_ : (committed_.dem ? committed_.dem->particle_steps : 0.0);
  trial_particle_steps_ += t.dem->particle_steps - from;
  live_particle_steps_ = t.dem->particle_steps;
}

// Runs `chain` from the committed state (its first part from it, each next one continuing) and
// leaves the live state at its end. Every part was accepted when it first ran.
Trial MaterialPoint::run_chain(const std::vector<double>& chain, double dt_s) {
  last_run_is_live_ = false;
  Trial t;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < chain.size(); ++i) {
    t = i == 0 ? run_trial(chain[i], committed_time_ + dt_s, dt_s)
               : continue_trial(chain[i], committed_time_ + dt_s, dt_s);
    ++trials_computed_;
    if (i > 0) ++trials_continued_;
    count_work(t, i > 0);
    if (!t.ok()) break;
  }
  trial_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

void MaterialPoint::commit(double eps, double dt_s) {
  const Memo m = memo_entry(eps, dt_s);  // a copy: the memo is cleared below
  const Trial& t = m.trial;
  if (!t.ok())
    throw CommitRefused("MaterialPoint::commit: the trial to eps = " + std::to_string(eps) + " is refused (" +
                        std::string(schema::to_string(t.refusal)) + "): " + t.reason);
  if (dt_s == 0.0 && same_bits(eps, committed_eps_)) return;  // nothing moves
  if (!(last_run_is_live_ && same_bits(last_run_eps_, eps) && same_bits(last_run_dt_, dt_s))) {
    // The memo answered, but the live state is another trial's: run this one again, part by part.
    const Trial again = run_chain(m.chain, dt_s);
    if (!again.ok())
      throw std::logic_error(
          "MaterialPoint::commit: a re-run of an accepted trial was refused (not reproducible): " +
          again.reason);
    last_run_is_live_ = true;
    last_run_ok_ = true;
    last_run_eps_ = eps;
    last_run_dt_ = dt_s;
    live_chain_ = m.chain;
  }
  accept(eps, committed_time_ + dt_s);
  committed_ = t;
  committed_eps_ = eps;
  committed_time_ += dt_s;
  memo_.clear();
  last_run_is_live_ = false;
  live_chain_.clear();
  turned_back_ = false;
}

void MaterialPoint::set_committed(const Trial& committed, double eps, double time_s) {
  committed_ = committed;
  committed_eps_ = eps;
  committed_time_ = time_s;
  memo_.clear();
  last_run_is_live_ = false;
  live_chain_.clear();
  turned_back_ = false;
}

std::vector<std::byte> MaterialPoint::checkpoint() const {
  dem::common::ByteWriter w;
  w.tag(kCheckpointTag);
  w.put_string(std::string(kind()));
  w.put(committed_eps_);
  w.put(committed_time_);
  put_trial(w, committed_);
  w.put_bytes(save_committed());
  return w.take_sealed();
}

CheckpointHeader parse_checkpoint(std::span<const std::byte> bytes) {
  dem::common::ByteReader r =
      dem::common::open_sealed(bytes, kCheckpointTag, "material-point checkpoint", {kCheckpointTag2});
  CheckpointHeader h;
  h.kind = r.get_string();
  h.committed_eps = r.get<double>();
  h.committed_time = r.get<double>();
  h.committed = get_trial(r);
  h.body = r.get_bytes();
  if (!r.at_end()) throw std::runtime_error("material-point checkpoint: trailing bytes");
  return h;
}

// ---------------------------------------------------------------------------------------------
// MockMaterialPoint

MockMaterialPoint::MockMaterialPoint(Law law, Response in_situ, Law continuation)
    : law_(std::move(law)), continuation_(std::move(continuation)) {
  if (!law_) throw std::invalid_argument("MockMaterialPoint: empty law");
  Trial t;
  t.response = in_situ;
  set_committed(t, 0.0, 0.0);
}

Trial MockMaterialPoint::run_trial(double eps, double t_end_s, double) {
  ++law_calls_;
  live_ = law_(eps, t_end_s, committed_eps(), committed());
  live_eps_ = eps;
  return live_;
}

Trial MockMaterialPoint::continue_trial(double eps, double t_end_s, double) {
  ++law_calls_;
  live_ = continuation_(eps, t_end_s, live_eps_, live_);
  live_eps_ = eps;
  return live_;
}

}  // namespace sscm::coupling
