#include "dem/rve/rve.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "dem/io/binary.hpp"
#include "dem/packing/sample.hpp"

namespace dem::rve {

const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::not_quasi_static: return "not_quasi_static";
    case Status::breakdown: return "breakdown";
    case Status::unstable_time_step: return "unstable_time_step";
    case Status::no_equilibrium: return "no_equilibrium";
  }
  return "unknown";
}

namespace {
constexpr double pi = 3.14159265358979323846;

// Elastic normal stiffness of the stiffest contact a sphere of radius r can have on the linear
// branch (eq. 1, partner at least as large): A_ini E_g / L with A_ini = pi (R_r r)^2, L >= 2 r.
double linear_stiffness_bound(const SscmParams& p, double r) {
  return pi * (p.R_r * r) * (p.R_r * r) * p.E_g / (2.0 * r);
}
}  // namespace

Rve::Rve(const RunCase& rc) : rc_(rc) {
  packing::PackingSpec ps = packing::packing_spec(rc.sample);
  packing::Packing pk = packing::generate(ps);
  const double r_min = *std::min_element(pk.particles.radius.begin(), pk.particles.radius.end());
  double r_sum = 0.0;
  for (double r : pk.particles.radius) r_sum += r;
  mean_diameter_ = 2.0 * r_sum / static_cast<double>(pk.particles.size());
  density_ = rc.sample.density_kg_m3 * rc.numerics.density_scaling;

  EngineSettings es;
  es.skin = std::max(rc.numerics.skin_fraction * r_min, rc.history_retention);  // retention: engine.hpp
  es.local_damping = rc.numerics.local_damping;
  es.threads = rc.numerics.threads;
  es.density_scaling = rc.numerics.density_scaling;
  es.seed = rc.sample.seed;
  es.history_retention = rc.history_retention;  // parse_run_case made the skin at least this
  // Before any contact is loaded: twelve linear-branch contacts on the lightest sphere.
  const double m_min = density_ * 4.0 / 3.0 * pi * r_min * r_min * r_min;
  const double k0 = 12.0 * linear_stiffness_bound(rc.particle_law, r_min) * (1.0 + 3.5 / rc.particle_law.k_r);
  initial_critical_estimate_ = std::sqrt(2.0 * m_min / k0);
  es.time_step = rc.numerics.time_step ? *rc.numerics.time_step
                                       : rc.numerics.time_step_safety * initial_critical_estimate_;
  initial_grains_ = static_cast<std::int64_t>(pk.particles.size());
  engine_ = std::make_unique<SscmEngine>(std::move(pk.particles), pk.box, rc.particle_law, rc.wall_law, es);
  engine_->set_reference_overlaps();
  for (int k = 0; k < 3; ++k) length0_[k] = engine_->box().length(k);
  volume0_ = engine_->box().volume();

  for (const char* c : {"step", "time_s", "stage", "sigma_x_MPa", "sigma_y_MPa", "sigma_z_MPa", "mean_stress_MPa",
                        "differential_stress_MPa", "eps_x", "eps_y", "eps_z", "eps_vol", "porosity", "coordination",
                        "unbalanced_force_ratio", "inertial_number", "broken_grains", "pair_contacts", "time_step_s",
                        "equilibrium"}) {
    const std::string name = c;
    // Ternary, not assignment of literals: GCC 12 flags `unit = "MPa"` with a false -Wrestrict.
    const std::string unit = name.ends_with("_MPa") ? std::string("MPa") : name.ends_with("_s") ? std::string("s") : std::string("1");
    curves_.add_column(name, unit);
  }
}

double Rve::strain_rate_now() const {
  double rate = 0.0;
  for (int k = 0; k < 3; ++k)
    rate = std::max(rate, std::abs(engine_->wall_velocity(2 * k) + engine_->wall_velocity(2 * k + 1)) /
                              engine_->box().length(k));
  return rate;
}

RveState Rve::state() const { return blown_up_ ? last_good_ : measure(); }

RveState Rve::measure() const {
  const SscmEngine& e = *engine_;
  RveState s;
  s.time = e.time();
  s.steps = e.steps();
  const Box& b = e.box();
  for (int k = 0; k < 3; ++k) {
    s.stress[k] = 0.5 * (e.wall_stress(2 * k) + e.wall_stress(2 * k + 1));
    s.strain[k] = strain(k);
  }
  s.volumetric_strain = (volume0_ - b.volume()) / volume0_;
  s.mean_stress = (s.stress[0] + s.stress[1] + s.stress[2]) / 3.0;
  s.differential_stress = s.stress[2] - 0.5 * (s.stress[0] + s.stress[1]);
  s.porosity = 1.0 - e.particles().total_volume() / b.volume();
  s.grains = static_cast<std::int64_t>(e.particles().size());
  s.coordination = s.grains > 0 ? (2.0 * e.touching_pairs() + e.touching_wall_contacts()) / s.grains : 0.0;
  s.unbalanced_force_ratio = e.unbalanced_force_ratio();
  const double p = std::max(s.mean_stress, 1e-30);
  s.inertial_number = strain_rate_now() * mean_diameter_ * std::sqrt(density_ / p);
  s.broken_grains = static_cast<std::int64_t>(failed_.size());
  s.pair_contacts = e.touching_pairs();
  s.time_step = e.time_step();
  s.film_resets = e.film_resets();
  return s;
}

void Rve::record(bool equilibrium) {
  const RveState s = state();
  const double row[] = {static_cast<double>(s.steps), s.time, static_cast<double>(stage_index_),
                        s.stress[0] * 1e-6, s.stress[1] * 1e-6, s.stress[2] * 1e-6, s.mean_stress * 1e-6,
                        s.differential_stress * 1e-6, s.strain[0], s.strain[1], s.strain[2], s.volumetric_strain,
                        s.porosity, s.coordination, s.unbalanced_force_ratio, s.inertial_number,
                        static_cast<double>(s.broken_grains), static_cast<double>(s.pair_contacts), s.time_step,
                        equilibrium ? 1.0 : 0.0};
  curves_.append_row(row);
}

// Critical time step with the stiffness a contact has on unloading (elastic k_el, never the
// softer series value) and its shear spring: per sphere K_i = sum_c k_el (1 + 3.5 / k_r), the
// 3.5 = 1 + 2.5 adding the rotational response of a solid sphere (k_t r^2 / I = 2.5 k_t / m);
// dt_crit = min_i sqrt(2 m_i / K_i) (Gershgorin bound on the largest frequency).
double Rve::critical_time_step() const {
  const Particles& p = engine_->particles();
  const SscmParams& law = rc_.particle_law;
  const double shear_factor = 1.0 + 3.5 / law.k_r;
  const double wall_shear_factor = 1.0 + 3.5 / rc_.wall_law.k_r;
  return engine_->critical_time_step(
      [&](const PairContact<SscmHistory>& c) {
        const double dist = norm(p.position[c.i] - p.position[c.j]);
        const double overlap = p.radius[c.i] + p.radius[c.j] - dist - c.reference_overlap;
        const double area = SscmLaw::contact_area(law, p.radius[c.i], p.radius[c.j]);
        const double length = SscmLaw::contact_length(p.radius[c.i], p.radius[c.j]);
        const double d_el = std::max(0.0, overlap - c.history.clay_thickness_change);
        return SscmLaw::elastic_stiffness(law, area, length, d_el) * shear_factor;
      },
      [&](int, const WallContact<SscmHistory>& c) { return c.stiffness * wall_shear_factor; });
}

void Rve::adapt_time_step(Status& status) {
  const double crit = critical_time_step();
  if (!std::isfinite(crit)) return;
  const double dt = engine_->time_step();
  if (rc_.numerics.time_step) {
    if (dt > crit) status = Status::unstable_time_step;
    return;
  }
  // Follow safety * critical: shrink at once, grow by at most 5 % per check.
  const double target = rc_.numerics.time_step_safety * crit;
  engine_->set_time_step(target < dt ? target : std::min(target, 1.05 * dt));
}

void Rve::check_failures() {
  SscmEngine& e = *engine_;
  const Particles& p = e.particles();
  const SscmParams& law = rc_.particle_law;
  std::vector<char> remove;
  for (const auto& c : e.contacts()) {
    if (!c.closed) continue;
    const std::int32_t grain = c.history.i_is_indented ? c.i : c.j;
    const std::int32_t partner = c.history.i_is_indented ? c.j : c.i;
    if (!SscmLaw::crack_is_critical(law, c.history, p.radius[grain])) continue;
    auto& cracks = critical_cracks_[p.id[grain]];
    const bool known = std::any_of(cracks.begin(), cracks.end(),
                                   [&](const auto& x) { return x.first == p.id[partner]; });
    if (known) continue;
    const Vec3 d = p.position[partner] - p.position[grain];
    cracks.emplace_back(p.id[partner], (1.0 / norm(d)) * d);
    if (cracks.size() == 2) {
      if (remove.empty()) remove.assign(p.size(), 0);
      remove[grain] = 1;
      FailedGrain f;
      f.id = p.id[grain];
      f.radius = p.radius[grain];
      f.position = p.position[grain];
      f.crack_a = cracks[0].second;
      f.crack_b = cracks[1].second;
      f.time = e.time();
      f.axial_strain = strain(2);
      failed_.push_back(f);
    }
  }
  if (!remove.empty()) e.remove_particles(remove);
}

std::int64_t Rve::grains_with_one_critical_crack() const {
  // A grain with two critical cracks has failed and is gone; its record stays in the map.
  return std::count_if(critical_cracks_.begin(), critical_cracks_.end(),
                       [](const auto& entry) { return entry.second.size() == 1; });
}

void Rve::note_equilibrium(const TargetStage& targets, const RveState& s) {
  for (int k = 0; k < 3; ++k) {
    if (targets.axis[k].kind != AxisTarget::Kind::stress) continue;
    const double error = std::abs(s.stress[k] - targets.axis[k].value);
    largest_stress_error_ = std::max(largest_stress_error_, error);
    if (targets.axis[k].value != 0.0)
      largest_relative_stress_error_ = std::max(largest_relative_stress_error_, error / std::abs(targets.axis[k].value));
  }
}

Status Rve::drive(const TargetStage& targets, const std::string& stage, const StopFn& stop) {
  stage_names_.push_back(stage);
  ++stage_index_;
  SscmEngine& e = *engine_;
  const Numerics& num = rc_.numerics;
  bool strain_done[3] = {false, false, false};
  // Direction of each strain-controlled wall pair (+1 compresses, -1 extends, 0 done or not
  // strain-controlled) and the time it has moved in this drive (the ramp's clock).
  std::array<double, 3> direction{};
  std::array<double, 3> moving_time{};
  for (int k = 0; k < 3; ++k) {
    const AxisTarget& t = targets.axis[k];
    AxisControl c;
    c.max_velocity = 0.5 * num.strain_rate * length0_[k];
    if (t.kind == AxisTarget::Kind::stress) {
      c.mode = WallControl::stress;
      c.target_stress = t.value;
      c.servo_relaxation = 0.5;
    } else if (t.kind == AxisTarget::Kind::strain) {
      c.mode = WallControl::velocity;
      const double now = strain(k);
      direction[k] = t.value > now ? 1.0 : -1.0;
      c.inward_velocity = direction[k] * c.max_velocity;
      if (std::abs(t.value - now) < 1e-12) c.inward_velocity = 0.0, strain_done[k] = true, direction[k] = 0.0;
    } else {
      c.mode = WallControl::velocity;
      c.inward_velocity = 0.0;
    }
    e.set_axis_control(k, c);
  }
  // Prospective check of a fixed time step against the linear-branch stiffness bound of the
  // lightest grain (the same estimate that gives the default initial step).
  if (num.time_step) {
    const double crit = std::min(critical_time_step(), initial_critical_estimate_);
    if (*num.time_step > crit) {
      record(false);
      return Status::unstable_time_step;
    }
  }
  // Wall speed cap: the case's strain rate, lowered (auto_rate) so that the inertial number
  // I = rate d sqrt(rho / p) stays at 80 % of the threshold for the current mean stress.
  // A moving strain-controlled wall runs at that cap, or, with a ramp (wall_ramp_steps = n), on a
  // trapezoidal profile: it accelerates from rest at a = v_max / (n dt) and brakes at the same
  // rate so as to come to rest on its target. Its speed is held for a block of B control steps
  // (T = B dt), so braking is that of a staircase: speeds v, v - aT, v - 2aT, ... cover
  // v^2 / 2a + vT / 2, and the speed with d left to go is sqrt(2 a d + (aT/2)^2) - aT/2.
  // v = min(v_max, a t, that) for a wall that has moved for a time t; at least a dt, so that it
  // arrives.
  bool holding = false;
  const std::int64_t block = std::max<std::int64_t>(1, num.failure_check_every);
  auto apply_rate = [&](double mean_stress) {
    double rate = num.strain_rate;
    if (num.auto_rate) {
      const double p_eff = std::max(mean_stress, 0.5e6);
      rate = std::min(rate, 0.8 * num.max_inertial_number / (mean_diameter_ * std::sqrt(density_ / p_eff)));
    }
    for (int k = 0; k < 3; ++k) {
      AxisControl c = e.axis_control(k);
      const double v_max = 0.5 * rate * length0_[k];
      c.max_velocity = v_max;
      if (c.mode == WallControl::velocity && direction[k] != 0.0 && !strain_done[k]) {
        double v = holding ? 0.0 : v_max;
        if (num.wall_ramp_steps > 0 && !holding) {
          const double a = v_max / (static_cast<double>(num.wall_ramp_steps) * e.time_step());
          const double left = 0.5 * std::abs(targets.axis[k].value - strain(k)) * length0_[k];  // per wall
          const double half_block = 0.5 * a * static_cast<double>(block) * e.time_step();
          const double braking = std::sqrt(2.0 * a * left + half_block * half_block) - half_block;
          v = std::max(std::min({v_max, a * (moving_time[k] + e.time_step()), braking}), a * e.time_step());
        }
        c.inward_velocity = direction[k] * v;
      }
      e.set_axis_control(k, c);
    }
  };
  apply_rate(measure().mean_stress);
  std::int64_t done = 0, since_record = 0, since_dt = 0, since_progress = 0;
  Status status = Status::ok;
  bool equilibrium = false;
  // Removal hold (num.hold_after_removal): the strain-controlled walls stand still (apply_rate
  // gives them no speed while `holding`) until the state is an equilibrium again; then they
  // load on, from rest again on a ramp.
  std::int64_t hold_steps = 0;
  // Stress-controlled axes at their targets and the forces balanced: an equilibrium, whatever
  // the strain-controlled axes are doing.
  auto balanced = [&](const RveState& s) {
    if (!(s.unbalanced_force_ratio < num.equilibrium_unbalanced_ratio)) return false;
    for (int k = 0; k < 3; ++k) {
      const AxisTarget& t = targets.axis[k];
      if (t.kind == AxisTarget::Kind::stress &&
          std::abs(s.stress[k] - t.value) > num.equilibrium_stress_tolerance * std::abs(t.value))
        return false;
    }
    return true;
  };
  while (true) {
    // Strain-controlled axes: never overshoot the target by more than one step.
    std::int64_t n = block;
    for (int k = 0; k < 3 && !holding; ++k) {
      if (targets.axis[k].kind != AxisTarget::Kind::strain || strain_done[k]) continue;
      const double v = e.axis_control(k).inward_velocity;
      const double now = strain(k);
      const double rate = 2.0 * std::abs(v) / length0_[k];  // strain per second
      const double left = std::abs(targets.axis[k].value - now);
      if (left <= rate * e.time_step()) {
        // Within one step of the target: land on it (the wall speed of this one step is the
        // distance left; the next control check stops the wall).
        AxisControl c = e.axis_control(k);
        c.inward_velocity = (targets.axis[k].value - now) * length0_[k] / (2.0 * e.time_step());
        e.set_axis_control(k, c);
        n = 1;
        continue;
      }
      n = std::min<std::int64_t>(n, std::max<std::int64_t>(1, static_cast<std::int64_t>(left / (rate * e.time_step()))));
    }
    e.run(n);
    if (!holding)
      for (int k = 0; k < 3; ++k) moving_time[k] += static_cast<double>(n) * e.time_step();
    if (holding) {
      hold_steps += n;
      removal_hold_steps_ += n;
    } else {
      done += n;
    }
    since_record += n;
    since_dt += n;
    since_progress += n;
    particle_steps_ += n * static_cast<std::int64_t>(e.particles().size());
    for (int k = 0; k < 3 && !holding; ++k) {
      if (targets.axis[k].kind != AxisTarget::Kind::strain || strain_done[k]) continue;
      const double now = strain(k);
      const double v = e.axis_control(k).inward_velocity;
      if ((v > 0.0 && now >= targets.axis[k].value) || (v < 0.0 && now <= targets.axis[k].value) ||
          std::abs(targets.axis[k].value - now) <= 1e-12 * std::max(1.0, std::abs(targets.axis[k].value))) {
        AxisControl c = e.axis_control(k);
        c.inward_velocity = 0.0;
        e.set_axis_control(k, c);
        strain_done[k] = true;
        direction[k] = 0.0;
      }
    }
    const std::size_t failed_before = failed_.size();
    check_failures();
    if (num.hold_after_removal && failed_.size() > failed_before && !holding) {
      for (int k = 0; k < 3; ++k) {
        if (targets.axis[k].kind != AxisTarget::Kind::strain || strain_done[k]) continue;
        AxisControl c = e.axis_control(k);
        c.inward_velocity = 0.0;
        e.set_axis_control(k, c);
        holding = true;
      }
      if (holding) ++removal_holds_, hold_steps = 0;
    }
    const RveState s = measure();
    if (!std::isfinite(s.mean_stress) || !std::isfinite(e.kinetic_energy()) ||
        !std::isfinite(s.volumetric_strain)) {
      // The integration blew up: report it with the last finite state, never garbage.
      blown_up_ = true;
      status = Status::unstable_time_step;
      break;
    }
    last_good_ = s;
    apply_rate(s.mean_stress);
    // A fixed time step is checked every block (it may be wrong from the first loaded contact);
    // an adaptive one follows the critical step every 50 steps.
    if (rc_.numerics.time_step || since_dt >= 50) {
      since_dt = 0;
      adapt_time_step(status);
      if (status != Status::ok) break;
    }
    if (since_record >= num.output_every) {
      since_record = 0;
      record(false);
    }
    if (progress_ && since_progress >= 2000) {
      since_progress = 0;
      progress_(s);
    }
    if (static_cast<double>(initial_grains_ - s.grains) > num.breakdown_removed_fraction * initial_grains_) {
      status = Status::breakdown;
      break;
    }
    if (s.mean_stress > 1e6 && s.inertial_number > num.max_inertial_number) {
      status = Status::not_quasi_static;
      break;
    }
    if (stop && stop(s)) break;
    if (holding) {
      if (balanced(s)) {
        // Equilibrium after the removal: record it and load on.
        note_equilibrium(targets, s);
        record(true);
        since_record = 0;
        holding = false;
        moving_time = {};
        apply_rate(s.mean_stress);
      } else if (hold_steps >= num.max_steps_per_stage) {
        status = Status::no_equilibrium;
        break;
      }
      continue;
    }
    bool at_target = balanced(s);
    for (int k = 0; k < 3 && at_target; ++k)
      if (targets.axis[k].kind == AxisTarget::Kind::strain) at_target = strain_done[k];
    if (at_target) {
      equilibrium = true;
      note_equilibrium(targets, s);
      break;
    }
    if (done >= num.max_steps_per_stage) {
      status = Status::no_equilibrium;
      break;
    }
  }
  record(equilibrium);
  return status;
}

namespace {
constexpr std::uint64_t rve_tag = 0x5343534d52564532ull;  // "SCSMRVE2" (2: RveState::film_resets, SSCM shear form)
}

std::vector<std::byte> Rve::save_state() const {
  static_assert(std::is_trivially_copyable_v<FailedGrain> && std::is_trivially_copyable_v<RveState> &&
                std::is_trivially_copyable_v<SscmParams>);
  io::ByteWriter w;
  w.tag(rve_tag);
  w.put(rc_.particle_law);
  w.put(rc_.wall_law);
  engine_->save(w);
  w.put(length0_);
  w.put(volume0_);
  w.put(mean_diameter_);
  w.put(density_);
  w.put(initial_grains_);
  w.put(particle_steps_);
  w.put<std::uint64_t>(curves_.names.size());
  for (std::size_t c = 0; c < curves_.names.size(); ++c) {
    w.put_string(curves_.names[c]);
    w.put_string(curves_.units[c]);
    w.put_vector(curves_.columns[c]);
  }
  w.put<std::uint64_t>(stage_names_.size());
  for (const auto& n : stage_names_) w.put_string(n);
  w.put(stage_index_);
  w.put_vector(failed_);
  w.put<std::uint64_t>(critical_cracks_.size());
  for (const auto& [grain, cracks] : critical_cracks_) {
    w.put(grain);
    std::vector<std::int64_t> partner;
    std::vector<Vec3> direction;
    for (const auto& [id, d] : cracks) partner.push_back(id), direction.push_back(d);
    w.put_vector(partner);
    w.put_vector(direction);
  }
  w.put(last_good_);
  w.put(blown_up_);
  w.put(initial_critical_estimate_);
  w.put(largest_stress_error_);
  w.put(largest_relative_stress_error_);
  w.put(removal_holds_);
  w.put(removal_hold_steps_);
  w.tag(rve_tag);
  return w.take();
}

std::unique_ptr<Rve> Rve::restore(const RunCase& rc, std::span<const std::byte> bytes) {
  io::ByteReader r(bytes);
  r.expect_tag(rve_tag, "an RVE checkpoint");
  const auto pl = r.get<SscmParams>();
  const auto wl = r.get<SscmParams>();
  if (std::memcmp(&pl, &rc.particle_law, sizeof pl) != 0 || std::memcmp(&wl, &rc.wall_law, sizeof wl) != 0)
    throw std::runtime_error("RVE checkpoint was written with other SSCM parameters than this case");
  std::unique_ptr<Rve> v(new Rve(rc, FromCheckpoint{}));
  v->engine_ = std::make_unique<SscmEngine>(SscmEngine::load(r));
  if (v->engine_->settings().history_retention != rc.history_retention)
    throw std::runtime_error("RVE checkpoint was written with another history retention distance than this case");
  v->length0_ = r.get<std::array<double, 3>>();
  v->volume0_ = r.get<double>();
  v->mean_diameter_ = r.get<double>();
  v->density_ = r.get<double>();
  v->initial_grains_ = r.get<std::int64_t>();
  v->particle_steps_ = r.get<std::int64_t>();
  const auto ncol = r.get<std::uint64_t>();
  if (ncol > 1000) throw std::runtime_error("RVE checkpoint: implausible curve column count");
  for (std::uint64_t c = 0; c < ncol; ++c) {
    v->curves_.names.push_back(r.get_string());
    v->curves_.units.push_back(r.get_string());
    v->curves_.columns.push_back(r.get_vector<double>());
  }
  const auto nstage = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nstage; ++k) v->stage_names_.push_back(r.get_string());
  v->stage_index_ = r.get<int>();
  v->failed_ = r.get_vector<FailedGrain>();
  const auto ncrack = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncrack; ++k) {
    const auto grain = r.get<std::int64_t>();
    const auto partner = r.get_vector<std::int64_t>();
    const auto direction = r.get_vector<Vec3>();
    if (partner.size() != direction.size()) throw std::runtime_error("RVE checkpoint: crack record mismatch");
    auto& cracks = v->critical_cracks_[grain];
    for (std::size_t c = 0; c < partner.size(); ++c) cracks.emplace_back(partner[c], direction[c]);
  }
  v->last_good_ = r.get<RveState>();
  v->blown_up_ = r.get<bool>();
  v->initial_critical_estimate_ = r.get<double>();
  v->largest_stress_error_ = r.get<double>();
  v->largest_relative_stress_error_ = r.get<double>();
  v->removal_holds_ = r.get<std::int64_t>();
  v->removal_hold_steps_ = r.get<std::int64_t>();
  r.expect_tag(rve_tag, "the end of an RVE checkpoint");
  if (!r.at_end()) throw std::runtime_error("RVE checkpoint: trailing bytes");
  return v;
}

}  // namespace dem::rve
