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
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace sscm::rve_fmu {
namespace {

constexpr double kProbeStrain = 1e-4;
// A refused strain step reports how far its wall-pair stresses moved over its last this many
// time steps with the walls on target (creep at fixed strain; see cases/study/point).
constexpr std::int64_t kDriftWindowSteps = 1000;
constexpr std::uint64_t kPointTag = 0x5343534d50544e31ull;  // "SCSMPTN1"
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
  static_assert(std::is_trivially_copyable_v<PointOutputs>);
  w.put(o);
}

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
// not used, and not checked.
void validate(const PointSettings& s) {
  for (const PointField& f : kPointFields) {
    const dem::Parameter& p = *f.field.parameter;
    if (f.field.type() == dem::ValueType::boolean) continue;
    if (s.correlated_material && f.role == PointRole::material && p.name != std::string_view("shear_form") &&
        p.name != std::string_view("clay_reference_stress_MPa"))
      continue;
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
// the default case and every setting that reaches the consolidation.
std::string case_text(const PointSettings& s) {
  std::string text = "# sscm_rve material point: default_case.toml with these settings\n";
  for (const PointField& f : kPointFields) {
    if (f.role == PointRole::step || f.role == PointRole::point) continue;
    if (s.correlated_material && f.role == PointRole::material &&
        f.field.parameter != &parameter::correlated_material &&
        f.field.parameter != &dem::contact::sscm_parameter::shear_form &&
        f.field.parameter != &dem::contact::sscm_parameter::clay_reference_stress_MPa)
      continue;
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
  rc.history_retention = std::max(0.0, paper.T_c_um) * 1e-6;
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
  // [numerics]: every setting of the same name; the wall-speed rule's stress floor follows the
  // protocol (dem::rve::default_auto_rate_stress_floor), as in a case that does not set it.
  for (const PointField& f : kPointFields) {
    if (f.role != PointRole::numerics) continue;
    for (const auto& numerics_field : dem::rve::kNumericsFields)
      if (std::string_view(numerics_field.parameter->name) == f.field.parameter->name)
        numerics_field.set(rc.numerics, f.field.get(s));
  }
  rc.numerics.auto_rate_stress_floor =
      dem::rve::default_auto_rate_stress_floor(rc.protocol, rc.numerics.affine_flow);
  // A skin_fraction that differs from the default must hold the retention distance (the case
  // reader's rule for a given skin_fraction; the RVE raises the default one itself).
  if (s.skin_fraction != dem::rve::parameter::skin_fraction.default_value &&
      s.skin_fraction * 0.5 * rc.sample.d_min_m < rc.history_retention)
    bad_setting(
        "skin_fraction",
        fmt::format("the Verlet skin skin_fraction x d_min / 2 = {} um must be at least the history "
                    "retention (T_c_um) = {} um; got skin_fraction = {}",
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
        std::pair{&parameter::step_equilibrium_unbalanced_ratio, s.step_equilibrium_unbalanced_ratio},
        std::pair{&dem::rve::parameter::wall_ramp_steps, static_cast<double>(s.wall_ramp_steps)}})
    if (const auto bad = dem::check(*p, value)) throw dem::ParameterError(*bad, "RVE point");
  step_rc_ = rc_;
  step_rc_.numerics.max_inertial_number = s.step_max_inertial_number;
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

std::filesystem::path RvePoint::cache_file() const {
  // The strain steps' control (step_rc_) is not part of it: the consolidation and the probe
  // tangent do not depend on it.
  const std::string key = fmt::format("{}\nversion {}\nprobe {:.17g}\nlateral {}\n", rc_.text, SSCM_VERSION,
                                      kProbeStrain, static_cast<int>(settings_.lateral));
  return cache_root() / fmt::format("consolidated_{:016x}.h5", dem::common::fnv1a(key));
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
                     : AxisTarget{AxisTarget::Kind::stress, t.lateral_MPa[k] * 1e6};
  st.axis[2] = {AxisTarget::Kind::strain, rve_strain(2, t.eps[2])};
  return st;
}

void RvePoint::measure(double tangent) {
  const dem::rve::RveState s = rve_->state();
  for (int k = 0; k < 3; ++k) {
    out_.sigma_MPa[k] = s.stress[k] * 1e-6;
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
  out_.tangent_zz_MPa = tangent;
  out_.particle_steps = static_cast<double>(rve_->particle_steps());
}

bool RvePoint::initialize() {
  using dem::rve::AxisTarget;
  const std::filesystem::path cache = cache_file();
  std::vector<std::byte> bytes;
  from_cache_ = false;
  if (settings_.use_cache && std::filesystem::exists(cache)) {
    try {
      const auto f = dem::io::H5File::open_read(cache);
      if (f.read_string_attribute("/", "case_text") == rc_.text &&
          f.read_string_attribute("/", "version") == SSCM_VERSION) {
        bytes = f.read_bytes("/state");
        probe_tangent_MPa_ = f.read_double_attribute("/", "probe_tangent_MPa");
        rve_ = dem::rve::Rve::restore(step_rc_, bytes);
        from_cache_ = true;
        log_.info(fmt::format("consolidated state loaded from {}", cache.string()));
      } else {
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
    bytes = rve_->save_state();
    // Probe (the first tangent, an estimate): a small axial shortening under the chosen lateral
    // condition with the consolidation's control, then rolled back to the strain steps' control.
    const dem::rve::RveState s0 = rve_->state();
    for (int k = 0; k < 3; ++k) eps_in_situ_[k] = s0.strain[k];
    PointTargets probe;
    probe.eps[2] = kProbeStrain;
    probe.lateral_MPa = {settings_.sigma_h0_MPa, settings_.sigma_h0_MPa};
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
        std::filesystem::create_directories(cache.parent_path());
        const auto tmp =
            cache.parent_path() / (cache.filename().string() + fmt::format(".tmp{}", ::getpid()));
        {
          dem::io::H5File f(tmp);
          f.write_bytes("/", "state", bytes);
          f.write_attribute("/", "case_text", rc_.text);
          f.write_attribute("/", "version", std::string_view(SSCM_VERSION));
          f.write_attribute("/", "probe_tangent_MPa", probe_tangent_MPa_);
          f.write_attribute(
              "/", "description",
              std::string_view("sscm_rve FMU: RVE checkpoint (dem::rve::Rve::save_state) consolidated to "
                               "the in-situ state of case_text"));
          f.close();
        }
        std::filesystem::rename(tmp, cache);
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
  return true;
}

bool RvePoint::step(const PointTargets& t) {
  if (!rve_) throw std::logic_error("RvePoint::step before initialize");
  const double sz = out_.sigma_MPa[2], ez = out_.eps[2];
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
  out_.status = static_cast<int>(st);
  const double previous_tangent = out_.tangent_zz_MPa;
  measure(previous_tangent);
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
        t.eps[2], dem::rve::to_string(st), out_.sigma_MPa[2], out_.broken_grains, out_.unbalanced_ratio,
        moved * 1e-3, kDriftWindowSteps);
    return false;
  }
  if (std::abs(out_.eps[2] - ez) > 1e-9) out_.tangent_zz_MPa = (out_.sigma_MPa[2] - sz) / (out_.eps[2] - ez);
  return true;
}

std::vector<std::byte> RvePoint::save() const {
  dem::common::ByteWriter w;
  w.tag(kPointTag);
  w.put<std::uint8_t>(rve_ ? 1 : 0);
  if (rve_) w.put_bytes(rve_->save_state());
  w.put(eps_in_situ_);
  w.put(volume_strain_in_situ_);
  w.put(probe_tangent_MPa_);
  put_outputs(w, out_);
  w.put_string(reason_);
  w.tag(kPointTag);
  return w.take();
}

void RvePoint::restore(std::span<const std::byte> bytes) {
  dem::common::ByteReader r(bytes);
  r.expect_tag(kPointTag, "an sscm_rve material-point state");
  std::unique_ptr<dem::rve::Rve> rve;
  if (r.get<std::uint8_t>() != 0) rve = dem::rve::Rve::restore(step_rc_, r.get_bytes());
  const auto eps = r.get<std::array<double, 3>>();
  const auto ev = r.get<double>();
  const auto probe = r.get<double>();
  const auto out = r.get<PointOutputs>();
  std::string reason = r.get_string();
  r.expect_tag(kPointTag, "the end of an sscm_rve material-point state");
  rve_ = std::move(rve);
  eps_in_situ_ = eps;
  volume_strain_in_situ_ = ev;
  probe_tangent_MPa_ = probe;
  out_ = out;
  reason_ = std::move(reason);
}

}  // namespace sscm::rve_fmu
