#include "coupling/rve_fmu/rve_point.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <limits>
#include <stdexcept>

#include "coupling/rve_fmu/point_fields.hpp"
#include "dem/common/binary.hpp"
#include "dem/common/hash.hpp"
#include "dem/config/run_case.hpp"
#include "dem/contact/correlations.hpp"
#include "dem/io/h5.hpp"
#include "dem/rve/consolidation_cache.hpp"
#include "dem/rve/microstate.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace sscm::rve_fmu {
namespace {

constexpr double kProbeStrain = 1e-4;
// What the consolidation cache file holds for a point: the probe's secant and the RVE state.
constexpr std::uint64_t kCacheStateTag = dem::common::blob_tag("SCSMPCS1");
// A refused strain step reports how far its wall-pair stresses moved over its last this many
// time steps with the walls on target (creep at fixed strain; see cases/study/point).
constexpr std::int64_t kDriftWindowSteps = 1000;
// Version 2: sealed (checksum), fields one by one, the RVE state without curve records.
constexpr std::uint64_t kPointTag = dem::common::blob_tag("SCSMPTN2");
// Without the affine flow the walls alone strain the sample, and a strain step faster than this
// reads the wall speed (cases/study/point: a 2e-4 step of the full sample 1.3 % low at 3e-4, 0.7 %
// at 1e-4, ramped; the Zeerijp column's 0.6 samples ran at 2e-5).
constexpr double kWallsOnlyStepInertialNumber = 2e-5;

const char kDefaultCase[] = {
#include "default_case.inc"
};

// The folder rule of every RVE cache (sscm-rve run's too): dem/rve/consolidation_cache.hpp.
std::filesystem::path cache_root() { return dem::rve::cache_directory("rve_fmu"); }

void put_outputs(dem::common::ByteWriter& w, const PointOutputs& o) {
  w.put(o.sigma_Pa);
  w.put(o.eps);
  w.put(o.eps_vol);
  w.put(o.porosity);
  w.put(o.broken_grains);
  w.put(o.contacts);
  w.put(o.grains);
  w.put(o.unbalanced_ratio);
  w.put(o.inertial_number);
  w.put(o.secant_zz_MPa);
  w.put(o.particle_steps);
  w.put(o.status);
}

PointOutputs get_outputs(dem::common::ByteReader& r) {
  PointOutputs o;
  o.sigma_Pa = r.get<std::array<double, 3>>();
  o.eps = r.get<std::array<double, 3>>();
  o.eps_vol = r.get<double>();
  o.porosity = r.get<double>();
  o.broken_grains = r.get<std::int64_t>();
  o.contacts = r.get<std::int64_t>();
  o.grains = r.get<std::int64_t>();
  o.unbalanced_ratio = r.get<double>();
  o.inertial_number = r.get<double>();
  o.secant_zz_MPa = r.get<double>();
  o.particle_steps = r.get<double>();
  o.status = r.get<std::int64_t>();
  return o;
}

// The sentinels of the derived defaults (point_fields.hpp).
constexpr double kDerivedRetention = parameter::history_retention_um.default_value;
constexpr double kDerivedStressFloor = parameter::auto_rate_stress_floor_MPa.default_value;

// A setting out of its range, or a cross-key condition, as a case reader words it.
[[noreturn]] void bad_setting(std::string_view key, const std::string& message) {
  throw dem::config::CaseError("RVE point", std::string(key), message);
}

// The sample's box: default_case.toml's [sample] box_mm (read once), each side times size_factor.
const dem::rve::RunCase& default_case() {
  static const dem::rve::RunCase rc =
      dem::config::parse_run_case_text(default_case_text(), "default_case.toml");
  return rc;
}

// Every setting in its range, and the cross-key conditions of the case readers (the sample
// files' d_min <= d_max and box >= 2 d_max). With correlated material the Table 1 values are
// not used, and not checked. A derived default's sentinel (point_fields.hpp) is accepted.
void validate(const PointSettings& s) {
  for (const PointField& f : kPointFields) {
    const dem::Parameter& p = *f.field.parameter;
    if (f.field.type() == dem::ValueType::boolean) continue;
    if (s.correlated_material && f.role == PointRole::material && p.name != std::string_view("shear_form") &&
        p.name != std::string_view("clay_reference_stress_MPa") && &p != &parameter::history_retention_um)
      continue;
    if (is_derived(f, f.field.get(s))) continue;
    if (const auto bad = dem::check(p, f.field.get(s))) bad_setting(p.name, dem::requirement(*bad, false));
  }
  if (s.d_min_um > s.d_max_um)
    bad_setting("d_min_um", fmt::format("must not exceed d_max_um; got d_min_um = {} > d_max_um = {}",
                                        dem::format_number(s.d_min_um), dem::format_number(s.d_max_um)));
  const dem::packing::SampleSpec& base = default_case().sample;
  for (int k = 0; k < 3; ++k)
    if (base.box_m[k] * s.size_factor < 2.0 * s.d_max_um * 1e-6)
      bad_setting(
          "size_factor",
          fmt::format("each side of the box ({:g} mm x size_factor) must be at least 2 d_max_um = {} mm; "
                      "got size_factor = {}",
                      base.box_m[k] * 1e3, dem::format_number(2.0 * s.d_max_um / 1000.0),
                      dem::format_number(s.size_factor)));
}

// The consolidation's settings as text, one `key = value` a line (the cache key, RunCase::text):
// the default case and every setting that reaches the consolidation, save those at their derived
// default's sentinel (so that a default point's key is that of the settings without them).
std::string case_text(const PointSettings& s) {
  std::string text = "# sscm_rve material point: default_case.toml with these settings\n";
  for (const PointField& f : kPointFields) {
    if (f.role == PointRole::step || f.role == PointRole::point) continue;
    if (s.correlated_material && f.role == PointRole::material &&
        f.field.parameter != &parameter::correlated_material &&
        f.field.parameter != &dem::contact::sscm_parameter::shear_form &&
        f.field.parameter != &dem::contact::sscm_parameter::clay_reference_stress_MPa &&
        f.field.parameter != &parameter::history_retention_um)
      continue;
    if (is_derived(f, f.field.get(s))) continue;
    text += fmt::format("{} = {}\n", f.field.parameter->name, dem::format_number(f.field.get(s)));
  }
  return text + "# default_case.toml\n" + default_case_text();
}

}  // namespace

dem::rve::RunCase consolidation_case(const PointSettings& s) {
  validate(s);
  dem::rve::RunCase rc;
  rc.file = "sscm_rve_fmu.toml";
  rc.name = "sscm_rve_fmu";
  rc.text = case_text(s);
  // [sample]: the default case's box and generation numerics, the settings' sample.
  rc.sample = default_case().sample;
  rc.sample.porosity = s.porosity;
  rc.sample.d_min_m = s.d_min_um * 1e-6;
  rc.sample.d_max_m = s.d_max_um * 1e-6;
  for (int k = 0; k < 3; ++k) rc.sample.box_m[k] *= s.size_factor;
  rc.sample.seed = static_cast<std::uint64_t>(s.seed);
  rc.sample.density_kg_m3 = s.density_kg_m3;
  // [material]: Table 1's values, or the porosity correlations'; the walls are the case reader's
  // defaults (frictionless, no clay film, no cracks).
  dem::contact::PaperParams paper = s.material;
  if (s.correlated_material) {
    dem::contact::PaperParams correlated;
    try {
      correlated = dem::contact::correlated_params(s.porosity);
    } catch (const std::invalid_argument& e) {
      bad_setting("correlated_material",
                  fmt::format("{} (porosity = {})", e.what(), dem::format_number(s.porosity)));
    }
    for (const auto& entry : dem::contact::kSscmParameters)
      if (entry.table1) paper.*entry.field = correlated.*entry.field;
  }
  try {
    rc.particle_law = dem::SscmParams::from_paper_units(paper);
  } catch (const dem::ParameterError& e) {
    bad_setting(e.violation().parameter, dem::requirement(e.violation(), false));
  }
  rc.particle_law.shear_form = static_cast<dem::ShearForm>(s.shear_form);
  rc.correlated_material = s.correlated_material;
  // The retention: the given one, else the film thickness T_c (the case reader's default).
  rc.history_retention =
      (s.history_retention_um == kDerivedRetention ? std::max(0.0, paper.T_c_um) : s.history_retention_um) *
      1e-6;
  rc.wall_law = rc.particle_law;
  rc.wall_law.mu = 0.0;
  rc.wall_law.T_c = 0.0;
  rc.wall_law.K_IC = std::numeric_limits<double>::infinity();
  // [protocol]: the in-situ state; the depletion's end is not used, and kept valid above it.
  rc.protocol.type = dem::rve::ProtocolType::uniaxial_depletion;
  rc.protocol.initial_axial = s.sigma_v0_MPa * 1e6;
  rc.protocol.initial_lateral = s.sigma_h0_MPa * 1e6;
  rc.protocol.final_axial = (s.sigma_v0_MPa + 32.0) * 1e6;
  rc.protocol.increment = 1.0 * 1e6;
  // [numerics]: every setting of the same name (time_step_s at its sentinel: none); the
  // wall-speed rule's stress floor at its sentinel follows the protocol
  // (dem::rve::default_auto_rate_stress_floor), as in a case that does not set it.
  for (const PointField& f : kPointFields) {
    if (f.role != PointRole::numerics || is_derived(f, f.field.get(s))) continue;
    for (const auto& numerics_field : dem::rve::kNumericsFields)
      if (std::string_view(numerics_field.parameter->name) == f.field.parameter->name)
        numerics_field.set(rc.numerics, f.field.get(s));
  }
  if (s.auto_rate_stress_floor_MPa == kDerivedStressFloor)
    rc.numerics.auto_rate_stress_floor =
        dem::rve::default_auto_rate_stress_floor(rc.protocol, rc.numerics.affine_flow);
  // A skin_fraction that differs from the default must hold the retention distance (the case
  // reader's rule for a given skin_fraction; the RVE raises the default one itself).
  if (s.skin_fraction != dem::rve::parameter::skin_fraction.default_value &&
      s.skin_fraction * 0.5 * rc.sample.d_min_m < rc.history_retention)
    bad_setting(
        "skin_fraction",
        fmt::format("the Verlet skin skin_fraction x d_min / 2 = {} um must be at least the history "
                    "retention (history_retention_um, default T_c_um) = {} um; got skin_fraction = {}",
                    dem::format_number(s.skin_fraction * 0.5 * s.d_min_um),
                    dem::format_number(rc.history_retention * 1e6), dem::format_number(s.skin_fraction)));
  return rc;
}

const std::string& default_case_text() {
  static const std::string text(kDefaultCase);
  return text;
}

RvePoint::RvePoint(const PointSettings& s, PointLog log) : settings_(s), log_(std::move(log)) {
  rc_ = consolidation_case(s);
  // The strain steps' control is not part of the case: checked here, against the same ranges.
  for (const auto& [p, value] :
       {std::pair{&parameter::step_max_inertial_number, s.step_max_inertial_number},
        std::pair{&parameter::step_strain_rate_per_s, s.step_strain_rate_per_s},
        std::pair{&parameter::step_equilibrium_unbalanced_ratio, s.step_equilibrium_unbalanced_ratio},
        std::pair{&dem::rve::parameter::wall_ramp_steps, static_cast<double>(s.wall_ramp_steps)}})
    if (const auto bad = dem::check(*p, value)) throw dem::ParameterError(*bad, "RVE point");
  step_rc_ = rc_;
  step_rc_.numerics.max_inertial_number = s.step_max_inertial_number;
  step_rc_.numerics.strain_rate = s.step_strain_rate_per_s;
  step_rc_.numerics.equilibrium_unbalanced_ratio = s.step_equilibrium_unbalanced_ratio;
  step_rc_.numerics.wall_ramp_steps = s.wall_ramp_steps;
  step_rc_.numerics.affine_flow = s.step_affine_flow;
  if (!s.step_affine_flow && s.step_max_inertial_number > kWallsOnlyStepInertialNumber)
    log_.warning(fmt::format(
        "step_affine_flow is off and step_max_inertial_number = {:g}: the walls alone strain the "
        "sample, and its strain steps then come out too soft (a 2e-4 step of the full-size sample "
        "1.3 % low at 3e-4, cases/study/point); give step_max_inertial_number {:g} or less, or "
        "turn step_affine_flow on",
        s.step_max_inertial_number, kWallsOnlyStepInertialNumber));
}

std::string RvePoint::cache_key() const {
  // The strain steps' control (step_rc_) is part of it through the conditioning step, which runs
  // with it; without a conditioning the consolidation and the probe do not depend on it.
  std::string key =
      fmt::format("sscm_rve point consolidated state\n{}\nversion {}\nprobe {:.17g}\nlateral {}\n", rc_.text,
                  SSCM_VERSION, kProbeStrain, static_cast<int>(settings_.lateral));
  if (settings_.condition_strain > 0.0)
    key += fmt::format(
        "conditioning {:.17g}: step_max_inertial_number {:.17g}, step_strain_rate_per_s {:.17g}, "
        "step_equilibrium_unbalanced_ratio {:.17g}, wall_ramp_steps {}, step_affine_flow {}\n",
        settings_.condition_strain, settings_.step_max_inertial_number, settings_.step_strain_rate_per_s,
        settings_.step_equilibrium_unbalanced_ratio, settings_.wall_ramp_steps,
        settings_.step_affine_flow ? 1 : 0);
  return key;
}

std::filesystem::path RvePoint::cache_file() const {
  return cache_root() / fmt::format("consolidated_{:016x}.bin", dem::common::fnv1a(cache_key()));
}

// The RVE's strain (from the generated length L0) of a strain from the in-situ length L_is:
// (L0 - L) / L0 = e_is + e (1 - e_is), with e_is = (L0 - L_is) / L0.
double RvePoint::rve_strain(int k, double eps_from_in_situ) const {
  return eps_in_situ_[k] + eps_from_in_situ * (1.0 - eps_in_situ_[k]);
}

dem::rve::TargetStage RvePoint::stage_for(const PointTargets& t) const {
  using dem::rve::AxisTarget;
  dem::rve::TargetStage st;
  for (int k = 0; k < 2; ++k)
    st.axis[k] = settings_.lateral == Lateral::fixed_strain
                     ? AxisTarget{AxisTarget::Kind::strain, rve_strain(k, t.eps[k])}
                     : AxisTarget{AxisTarget::Kind::stress, t.lateral_Pa[k]};
  st.axis[2] = {AxisTarget::Kind::strain, rve_strain(2, t.eps[2])};
  return st;
}

void RvePoint::measure(double secant_MPa) {
  const dem::rve::RveState s = rve_->state();
  for (int k = 0; k < 3; ++k) {
    out_.sigma_Pa[k] = s.stress[k];
    out_.eps[k] = (s.strain[k] - eps_in_situ_[k]) / (1.0 - eps_in_situ_[k]);
  }
  // Volumetric strain from the in-situ state: (V_is - V) / V_is = 1 - (1 - ev) / (1 - ev_is).
  out_.eps_vol = 1.0 - (1.0 - s.volumetric_strain) / (1.0 - volume_strain_in_situ_);
  out_.porosity = s.porosity;
  out_.broken_grains = s.broken_grains;
  out_.contacts = s.pair_contacts;
  out_.grains = s.grains;
  out_.unbalanced_ratio = s.unbalanced_force_ratio;
  out_.inertial_number = s.inertial_number;
  out_.secant_zz_MPa = secant_MPa;
  out_.particle_steps = static_cast<double>(rve_->particle_steps());
}

bool RvePoint::initialize() {
  using dem::rve::AxisTarget;
  const std::filesystem::path cache = cache_file();
  std::vector<std::byte> bytes;
  from_cache_ = false;
  if (settings_.use_cache) {
    // The file (dem/rve/consolidation_cache.hpp: sealed, under its key) holds a sealed blob of its
    // own: the probe's secant and the RVE state. Damage, another format or a state this build
    // cannot read is said and the sample consolidated again.
    try {
      if (const auto stored = dem::rve::load_consolidated(cache, cache_key())) {
        dem::common::ByteReader r = dem::common::open_sealed(
            *stored, kCacheStateTag, "sscm_rve consolidated state in " + cache.string());
        probe_tangent_MPa_ = r.get<double>();
        rve_ = dem::rve::Rve::restore(step_rc_, r.get_bytes());
        if (!r.at_end()) throw std::runtime_error("trailing bytes in " + cache.string());
        from_cache_ = true;
        log_.info(fmt::format("consolidated state loaded from {}", cache.string()));
      } else if (std::filesystem::exists(cache)) {
        log_.warning(
            fmt::format("cache file {} is for another case or version; consolidating again", cache.string()));
      }
    } catch (const std::exception& e) {
      log_.warning(
          fmt::format("cache file {} unreadable ({}); consolidating again", cache.string(), e.what()));
      rve_.reset();
    }
  }
  if (!from_cache_) {
    const auto t0 = std::chrono::steady_clock::now();
    rve_ = std::make_unique<dem::rve::Rve>(rc_);
    log_.info(fmt::format(
        "sample generated: {} grains, porosity {:.4f}; consolidating to sigma_v' = {:g}, "
        "sigma_h' = {:g} MPa",
        rve_->initial_grains(), rve_->state().porosity, settings_.sigma_v0_MPa, settings_.sigma_h0_MPa));
    auto last = std::chrono::steady_clock::now();
    rve_->set_progress([&](const dem::rve::RveState& s) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::seconds(10)) return;
      last = now;
      log_.info(fmt::format("consolidating: sigma = ({:.2f}, {:.2f}, {:.2f}) MPa, unbalanced {:.2e}",
                            s.stress[0] * 1e-6, s.stress[1] * 1e-6, s.stress[2] * 1e-6,
                            s.unbalanced_force_ratio));
    });
    dem::rve::TargetStage in_situ;
    in_situ.axis[0] = in_situ.axis[1] = {AxisTarget::Kind::stress, settings_.sigma_h0_MPa * 1e6};
    in_situ.axis[2] = {AxisTarget::Kind::stress, settings_.sigma_v0_MPa * 1e6};
    const dem::rve::Status st = rve_->drive(in_situ, "consolidate to the in-situ state");
    rve_->set_progress({});
    if (st != dem::rve::Status::ok) {
      reason_ = fmt::format("consolidation to sigma_v' = {:g}, sigma_h' = {:g} MPa failed: {}",
                            settings_.sigma_v0_MPa, settings_.sigma_h0_MPa, dem::rve::to_string(st));
      out_.status = static_cast<int>(st);
      return false;
    }
    bytes = rve_->save_state(dem::rve::Rve::Records::dropped);
    for (int k = 0; k < 3; ++k) eps_in_situ_[k] = rve_->state().strain[k];
    // Conditioning (parameter::condition_strain): a uniaxial shortening with the strain steps'
    // control puts the contacts the servo left below their largest force back on their loading
    // curve; its end is the in-situ state.
    if (settings_.condition_strain > 0.0) {
      const double sigma_before = rve_->state().stress[2];
      rve_ = dem::rve::Rve::restore(step_rc_, bytes);
      PointTargets condition;
      condition.eps[2] = settings_.condition_strain;
      condition.lateral_Pa = {settings_.sigma_h0_MPa * 1e6, settings_.sigma_h0_MPa * 1e6};
      const dem::rve::Status sc = rve_->drive(stage_for(condition), "condition the in-situ state");
      if (sc != dem::rve::Status::ok) {
        reason_ = fmt::format("the conditioning step of {:g} after the consolidation failed: {}",
                              settings_.condition_strain, dem::rve::to_string(sc));
        out_.status = static_cast<int>(sc);
        return false;
      }
      bytes = rve_->save_state(dem::rve::Rve::Records::dropped);
      log_.info(fmt::format("conditioned by a shortening of {:g}: sigma_v' {:+.1f} kPa",
                            settings_.condition_strain, (rve_->state().stress[2] - sigma_before) * 1e-3));
      rve_ = dem::rve::Rve::restore(rc_, bytes);
    }
    // Probe (the first tangent, an estimate): a small axial shortening under the chosen lateral
    // condition with the consolidation's control, then rolled back to the strain steps' control.
    const dem::rve::RveState s0 = rve_->state();
    for (int k = 0; k < 3; ++k) eps_in_situ_[k] = s0.strain[k];
    PointTargets probe;
    probe.eps[2] = kProbeStrain;
    probe.lateral_Pa = {settings_.sigma_h0_MPa * 1e6, settings_.sigma_h0_MPa * 1e6};
    const dem::rve::Status sp = rve_->drive(stage_for(probe), "tangent probe");
    const dem::rve::RveState s1 = rve_->state();
    probe_tangent_MPa_ = sp == dem::rve::Status::ok
                             ? (s1.stress[2] - s0.stress[2]) * 1e-6 / (s1.strain[2] - s0.strain[2])
                             : std::nan("");
    rve_ = dem::rve::Rve::restore(step_rc_, bytes);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log_.info(fmt::format("consolidated in {:.1f} s; probe tangent {:.1f} MPa", secs, probe_tangent_MPa_));
    if (settings_.use_cache) {
      try {
        dem::common::ByteWriter w;
        w.tag(kCacheStateTag);
        w.put(probe_tangent_MPa_);
        w.put_bytes(bytes);
        dem::rve::store_consolidated(cache, cache_key(), w.take_sealed());
        log_.info(fmt::format("consolidated state cached in {}", cache.string()));
      } catch (const std::exception& e) {
        log_.warning(fmt::format("could not write the cache file {}: {}", cache.string(), e.what()));
      }
    }
  }
  const dem::rve::RveState s = rve_->state();
  for (int k = 0; k < 3; ++k) eps_in_situ_[k] = s.strain[k];
  volume_strain_in_situ_ = s.volumetric_strain;
  out_.status = 0;
  measure(probe_tangent_MPa_);
  reason_.clear();
  committed_rve_ = std::make_unique<dem::rve::Rve>(*rve_);
  committed_out_ = out_;
  live_is_committed_ = true;
  set_committed(trial_of(out_), 0.0, 0.0);
  return true;
}

std::unique_ptr<RvePoint> RvePoint::uniaxial(PointSettings s, PointLog log) {
  s.lateral = Lateral::fixed_strain;
  auto p = std::make_unique<RvePoint>(s, std::move(log));
  if (!p->initialize()) throw std::runtime_error("RVE point: " + p->reason());
  return p;
}

std::unique_ptr<RvePoint> RvePoint::from_checkpoint(PointSettings s, std::span<const std::byte> bytes,
                                                    PointLog log) {
  const coupling::CheckpointHeader h = coupling::parse_checkpoint(bytes);
  if (h.kind != "rve") throw std::runtime_error("RVE point: a checkpoint of a '" + h.kind + "' point");
  s.lateral = Lateral::fixed_strain;
  auto p = std::make_unique<RvePoint>(s, std::move(log));
  p->restore(h.body);
  if (!p->rve_) throw std::runtime_error("RVE point: a checkpoint without a sample");
  p->committed_rve_ = std::make_unique<dem::rve::Rve>(*p->rve_);
  p->committed_out_ = p->out_;
  p->live_is_committed_ = true;
  p->set_committed(h.committed, h.committed_eps, h.committed_time);
  return p;
}

// The response as the FMU path reports it (file comment): stresses at the resolution of the FMU's
// MPa variables, the secant as the FMU publishes it.
coupling::Trial RvePoint::trial_of(const PointOutputs& o) const {
  coupling::Trial t;
  t.response.sigma_v_Pa = at_fmu_resolution(o.sigma_Pa[2]);
  t.response.sigma_h_Pa = 0.5 * (to_MPa(o.sigma_Pa[0]) + to_MPa(o.sigma_Pa[1])) * 1e6;
  t.response.tangent_Pa = o.tangent_zz_Pa();
  t.response.tangent_exact = false;  // the secant of the step (or of the probe)
  t.response.porosity = o.porosity;
  t.response.eps_vol = o.eps_vol;
  t.dem = coupling::DemDiagnostics{o.broken_grains, o.contacts, o.unbalanced_ratio, o.inertial_number,
                                   o.particle_steps};
  return t;
}

coupling::Trial RvePoint::run_trial(double eps, double, double) {
  if (!committed_rve_) throw std::logic_error("RvePoint::trial before initialize");
  if (!live_is_committed_) {
    *rve_ = *committed_rve_;  // in memory: continues as the committed sample would, bitwise
    out_ = committed_out_;
  }
  return trial_step(eps);
}

coupling::Trial RvePoint::continue_trial(double eps, double, double) {
  if (!live_is_trial_)
    throw std::logic_error(
        "RvePoint::continue_trial: the live sample is not the last trial's (committed, restored, or "
        "moved by step() or rve_for_study() since)");
  return trial_step(eps);
}

// The live sample driven on to eps; the secant from the committed state (step() takes that of
// its own drive, which for a continued trial is only the last part).
coupling::Trial RvePoint::trial_step(double eps) {
  live_is_committed_ = false;
  PointTargets targets;
  targets.eps = {0.0, 0.0, eps};
  if (!step(targets)) {
    coupling::Trial t = trial_of(out_);  // the diagnostics where it stopped
    t.response = committed().response;
    t.refusal = schema::refusal_of(static_cast<schema::PointStatus>(out_.status));
    if (t.refusal == coupling::Refusal::none) t.refusal = coupling::Refusal::cut_increment;
    t.reason = "RVE point: " + reason_;
    return t;
  }
  live_is_trial_ = true;
  const double de = out_.eps[2] - committed_out_.eps[2];
  out_.secant_zz_MPa = std::abs(de) > 1e-9
                           ? (to_MPa(out_.sigma_Pa[2]) - to_MPa(committed_out_.sigma_Pa[2])) / de
                           : committed_out_.secant_zz_MPa;
  return trial_of(out_);
}

void RvePoint::accept(double, double) {
  *committed_rve_ = *rve_;
  committed_out_ = out_;
  live_is_committed_ = true;
  live_is_trial_ = false;
}

std::vector<std::byte> RvePoint::save_committed() const {
  return state_bytes(committed_rve_.get(), committed_out_);
}

bool RvePoint::step(const PointTargets& t) {
  if (!rve_) throw std::logic_error("RvePoint::step before initialize");
  live_is_committed_ = false;
  live_is_trial_ = false;
  const double sz = to_MPa(out_.sigma_Pa[2]), ez = out_.eps[2];
  const dem::rve::TargetStage stage = stage_for(t);
  // The stresses (time step, stresses) sampled once every strain axis is on target, over the last
  // kDriftWindowSteps: how far they moved is what a refusal reports (computed only then).
  std::deque<std::pair<std::int64_t, std::array<double, 3>>> history;
  const auto watch_drift = [&](const dem::rve::RveState& s) {
    if (!dem::rve::Rve::strain_axes_on_target(stage, s)) return false;
    history.emplace_back(s.steps, s.stress);
    while (history.size() > 2 && history[1].first <= s.steps - kDriftWindowSteps) history.pop_front();
    return false;  // never ends the step: equilibrium does
  };
  const dem::rve::Status st = rve_->drive(stage, "fmu step", watch_drift);
  rve_->clear_records();  // a point keeps no curves: its state keeps its size
  out_.status = static_cast<int>(st);
  const double previous_secant = out_.secant_zz_MPa;
  measure(previous_secant);
  if (settings_.log_microstate) log_.info(dem::rve::to_line(dem::rve::microstate(*rve_)));
  if (st != dem::rve::Status::ok) {
    // Pa; NaN unless the walls stood on target for a whole window.
    double moved = std::nan("");
    if (!history.empty() && history.back().first - history.front().first >= kDriftWindowSteps) {
      moved = 0.0;
      for (const auto& [steps, stress] : history)
        for (int k = 0; k < 3; ++k) moved = std::max(moved, std::abs(stress[k] - history.back().second[k]));
    }
    reason_ = fmt::format(
        "step to eps_zz = {:.6g} failed: {} (sigma_zz' = {:.3f} MPa, {} grains broken, unbalanced "
        "ratio {:.2e}, stresses moved {:.3g} kPa over the last {} time steps)",
        t.eps[2], dem::rve::to_string(st), to_MPa(out_.sigma_Pa[2]), out_.broken_grains,
        out_.unbalanced_ratio, moved * 1e-3, kDriftWindowSteps);
    return false;
  }
  if (std::abs(out_.eps[2] - ez) > 1e-9)
    out_.secant_zz_MPa = (to_MPa(out_.sigma_Pa[2]) - sz) / (out_.eps[2] - ez);
  return true;
}

std::vector<std::byte> RvePoint::save() const { return state_bytes(rve_.get(), out_); }

std::vector<std::byte> RvePoint::state_bytes(const dem::rve::Rve* rve, const PointOutputs& out) const {
  dem::common::ByteWriter w;
  w.tag(kPointTag);
  w.put<std::uint8_t>(rve ? 1 : 0);
  if (rve) w.put_bytes(rve->save_state(dem::rve::Rve::Records::dropped));
  w.put(eps_in_situ_);
  w.put(volume_strain_in_situ_);
  w.put(probe_tangent_MPa_);
  put_outputs(w, out);
  return w.take_sealed();
}

void RvePoint::restore(std::span<const std::byte> bytes) {
  dem::common::ByteReader r = dem::common::open_sealed(bytes, kPointTag, "sscm_rve point state");
  std::unique_ptr<dem::rve::Rve> rve;
  if (r.get<std::uint8_t>() != 0) rve = dem::rve::Rve::restore(step_rc_, r.get_bytes());
  const auto eps = r.get<std::array<double, 3>>();
  const auto ev = r.get<double>();
  const auto probe = r.get<double>();
  const PointOutputs out = get_outputs(r);
  if (!r.at_end()) throw std::runtime_error("sscm_rve point state: trailing bytes");
  rve_ = std::move(rve);
  eps_in_situ_ = eps;
  volume_strain_in_situ_ = ev;
  probe_tangent_MPa_ = probe;
  out_ = out;
  reason_.clear();
  live_is_committed_ = false;
  live_is_trial_ = false;
}

}  // namespace sscm::rve_fmu
