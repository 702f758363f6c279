#include "dem/rve/rve.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <optional>
#include <type_traits>

#include "dem/common/binary.hpp"
#include "dem/packing/sample.hpp"

namespace dem::rve {

const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::not_quasi_static:
      return "not_quasi_static";
    case Status::breakdown:
      return "breakdown";
    case Status::unstable_time_step:
      return "unstable_time_step";
    case Status::no_equilibrium:
      return "no_equilibrium";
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

// What a contact's shear spring (k_s = k_el / k_r) adds to the stiffness a sphere's largest
// frequency sees, as a factor on k_el: 1 + 3.5 / k_r, the 3.5 = 1 + 2.5 adding the rotational
// response of a solid sphere (k_t r^2 / I = 2.5 k_t / m).
double with_shear_spring(double k_r) { return 1.0 + 3.5 / k_r; }

// The named numbers of quasi-static control (Rve::drive).
// Stress servo (AxisControl::servo_relaxation, PFC's alpha): the fraction of a wall pair's stress
// error its speed removes in one step with the estimated wall stiffness; a half leaves a factor
// two for an underestimated stiffness before the servo overshoots its target.
constexpr double kServoRelaxation = 0.5;
// auto_rate: the wall speed cap keeps the inertial number at this fraction of
// max_inertial_number (a margin for the mean stress changing within a control block), ...
constexpr double kAutoRateInertialFraction = 0.8;
// ... evaluated at the mean stress, or at Numerics::auto_rate_stress_floor below it: the rate
// that keeps I = rate d sqrt(rho / p) fixed goes to zero with p, and an unloaded sample must still
// move.
// The inertial number is checked against max_inertial_number once the mean stress exceeds both
// kQuasiStaticCheckFromStress (Pa) and the floor: p is in I's denominator, so a nearly unloaded
// sample has a large I whatever its rate; below the floor the sample counts as unloaded (above
// it the rule holds I at 0.8 of the threshold).
constexpr double kQuasiStaticCheckFromStress = 1e6;
double quasi_static_check_from(const Numerics& num) {
  return std::max(kQuasiStaticCheckFromStress, num.auto_rate_stress_floor);
}
// Steps between adaptations of a free time step to safety * critical: the critical step is a
// sweep over every contact, too costly for each control check, and contacts stiffen slowly.
constexpr std::int64_t kTimeStepAdaptEvery = 50;
// Largest growth of a free time step per adaptation (it shrinks at once).
constexpr double kTimeStepGrowth = 1.05;
// Steps between calls of the progress callback, counted across drives (a depletion stage takes a
// few hundred steps, so a count per drive never reached it and the stages ran without progress).
constexpr std::int64_t kProgressEvery = 2000;

// The speed of a strain-controlled wall on the trapezoidal profile of wall_ramp_steps = n (m/s):
// it accelerates from rest at a = v_max / (n dt) and brakes at the same rate so as to come to
// rest on its target. Its speed is held for a block of B control steps (T = B dt), so braking is
// that of a staircase: speeds v, v - aT, v - 2aT, ... cover v^2 / 2a + vT / 2, and the speed with
// d left to go is sqrt(2 a d + (aT/2)^2) - aT/2. v = min(v_max, a t, that) for a wall that has
// moved for a time t; at least a dt, so that it arrives. v_max in m/s, dt and t in s, d in m.
double ramped_wall_speed(double v_max, double ramp_steps, double dt, double block_steps, double distance_left,
                         double moving_time) {
  const double a = v_max / (ramp_steps * dt);
  const double half_block = 0.5 * a * block_steps * dt;
  const double braking = std::sqrt(2.0 * a * distance_left + half_block * half_block) - half_block;
  return std::max(std::min({v_max, a * (moving_time + dt), braking}), a * dt);
}

// The curves: one column per entry, its name (unit suffix included), its unit, and its value in
// a row recorded at state `s` in stage `stage` (equilibrium: the row is an equilibrium).
struct CurveRow {
  const RveState& s;
  int stage;
  bool equilibrium;
};
struct CurveColumn {
  const char* name;
  const char* unit;
  double (*value)(const CurveRow&);
};
constexpr CurveColumn kCurveColumns[] = {
    {"step", "1", [](const CurveRow& r) { return static_cast<double>(r.s.steps); }},
    {"time_s", "s", [](const CurveRow& r) { return r.s.time; }},
    {"stage", "1", [](const CurveRow& r) { return static_cast<double>(r.stage); }},
    {"sigma_x_MPa", "MPa", [](const CurveRow& r) { return r.s.stress[0] * 1e-6; }},
    {"sigma_y_MPa", "MPa", [](const CurveRow& r) { return r.s.stress[1] * 1e-6; }},
    {"sigma_z_MPa", "MPa", [](const CurveRow& r) { return r.s.stress[2] * 1e-6; }},
    {"mean_stress_MPa", "MPa", [](const CurveRow& r) { return r.s.mean_stress * 1e-6; }},
    {"differential_stress_MPa", "MPa", [](const CurveRow& r) { return r.s.differential_stress * 1e-6; }},
    {"eps_x", "1", [](const CurveRow& r) { return r.s.strain[0]; }},
    {"eps_y", "1", [](const CurveRow& r) { return r.s.strain[1]; }},
    {"eps_z", "1", [](const CurveRow& r) { return r.s.strain[2]; }},
    {"eps_vol", "1", [](const CurveRow& r) { return r.s.volumetric_strain; }},
    {"porosity", "1", [](const CurveRow& r) { return r.s.porosity; }},
    {"coordination", "1", [](const CurveRow& r) { return r.s.coordination; }},
    {"unbalanced_force_ratio", "1", [](const CurveRow& r) { return r.s.unbalanced_force_ratio; }},
    {"inertial_number", "1", [](const CurveRow& r) { return r.s.inertial_number; }},
    {"broken_grains", "1", [](const CurveRow& r) { return static_cast<double>(r.s.broken_grains); }},
    {"pair_contacts", "1", [](const CurveRow& r) { return static_cast<double>(r.s.pair_contacts); }},
    {"time_step_s", "s", [](const CurveRow& r) { return r.s.time_step; }},
    {"equilibrium", "1", [](const CurveRow& r) { return r.equilibrium ? 1.0 : 0.0; }},
};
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
  es.affine_flow = rc.numerics.affine_flow;
  // Before any contact is loaded: twelve linear-branch contacts on the lightest sphere.
  const double m_min = density_ * 4.0 / 3.0 * pi * r_min * r_min * r_min;
  const double k0 =
      12.0 * linear_stiffness_bound(rc.particle_law, r_min) * with_shear_spring(rc.particle_law.k_r);
  initial_critical_estimate_ = std::sqrt(2.0 * m_min / k0);
  es.time_step = rc.numerics.time_step ? *rc.numerics.time_step
                                       : rc.numerics.time_step_safety * initial_critical_estimate_;
  initial_grains_ = static_cast<std::int64_t>(pk.particles.size());
  engine_ = std::make_unique<SscmEngine>(std::move(pk.particles), pk.box, rc.particle_law, rc.wall_law, es);
  engine_->set_reference_overlaps();
  for (int k = 0; k < 3; ++k) length0_[k] = engine_->box().length(k);
  volume0_ = engine_->box().volume();

  for (const CurveColumn& column : kCurveColumns) curves_.add_column(column.name, column.unit);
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
  const CurveRow r{s, stage_index_, equilibrium};
  std::array<double, std::size(kCurveColumns)> row;
  for (std::size_t c = 0; c < row.size(); ++c) row[c] = kCurveColumns[c].value(r);
  curves_.append_row(row);
}

// Critical time step with the stiffness a contact has on unloading (elastic k_el, never the
// softer series value) and its shear spring: per sphere K_i = sum_c k_el (1 + 3.5 / k_r)
// (with_shear_spring); dt_crit = min_i sqrt(2 m_i s_i / K_i) (Gershgorin bound on the largest
// frequency), s_i the sphere's mass scale (scale_masses).
std::vector<double> Rve::contact_stiffness_sums() const {
  const Particles& p = engine_->particles();
  const SscmParams& law = rc_.particle_law;
  const double shear_factor = with_shear_spring(law.k_r);
  const double wall_shear_factor = with_shear_spring(rc_.wall_law.k_r);
  return engine_->contact_stiffness_sums(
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

double Rve::critical_time_step() const { return engine_->critical_time_step(contact_stiffness_sums()); }

// The cap scale_masses uses: mass_scaling_max, at most 1 / time_step_safety^2 (so that the step,
// safety * sqrt(c) min t, stays within the lightest grain's own bound), and 1 (none) with a fixed
// time step.
static double mass_scaling_used(const Numerics& n) {
  if (n.time_step) return 1.0;
  return std::min(n.mass_scaling_max, 1.0 / (n.time_step_safety * n.time_step_safety));
}

// Per-grain mass scaling (Numerics::mass_scaling_max = c > 1): with t_a = sqrt(2 m_a / K_a) each
// grain's own critical step (K_a as in critical_time_step), every grain with t_a < sqrt(c) min t
// moves with its mass and inertia times min(c, (sqrt(c) min t / t_a)^2), so that the critical
// step of the whole sample becomes sqrt(c) min t. Re-evaluated with the time step, as contacts
// stiffen; a grain without contacts moves unscaled. With c = 1 or a fixed time step no grain is
// scaled, also in a state restored from a run that scaled them.
void Rve::scale_masses(const std::vector<double>& k) {
  const double c = mass_scaling_used(rc_.numerics);
  if (!(c > 1.0)) {
    unscale_masses();
    return;
  }
  const Particles& p = engine_->particles();
  std::vector<double> own(p.size(), INFINITY);
  double shortest = INFINITY;
  for (std::size_t a = 0; a < p.size(); ++a)
    if (k[a] > 0.0) {
      own[a] = std::sqrt(2.0 * p.mass[a] / k[a]);
      shortest = std::min(shortest, own[a]);
    }
  const double target = std::sqrt(c) * shortest;
  std::vector<double> scale(p.size(), 1.0);
  for (std::size_t a = 0; a < p.size(); ++a)
    if (own[a] < target) scale[a] = std::min(c, (target / own[a]) * (target / own[a]));
  engine_->set_mass_scale(scale);
}

void Rve::unscale_masses() {
  if (mass_scaled_grains() > 0)
    engine_->set_mass_scale(std::vector<double>(engine_->particles().size(), 1.0));
}

std::int64_t Rve::mass_scaled_grains() const {
  const std::vector<double>& s = engine_->particles().mass_scale;
  return std::count_if(s.begin(), s.end(), [](double x) { return x > 1.0; });
}

void Rve::adapt_time_step(Status& status) {
  const std::vector<double> k = contact_stiffness_sums();
  scale_masses(k);
  const double crit = engine_->critical_time_step(k);
  if (!std::isfinite(crit)) return;
  const double dt = engine_->time_step();
  if (rc_.numerics.time_step) {
    if (dt > crit) status = Status::unstable_time_step;
    return;
  }
  // Follow safety * critical: shrink at once, grow by at most kTimeStepGrowth per check.
  const double target = rc_.numerics.time_step_safety * crit;
  engine_->set_time_step(target < dt ? target : std::min(target, kTimeStepGrowth * dt));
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
    const bool known =
        std::any_of(cracks.begin(), cracks.end(), [&](const auto& x) { return x.first == p.id[partner]; });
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
      largest_relative_stress_error_ =
          std::max(largest_relative_stress_error_, error / std::abs(targets.axis[k].value));
  }
}

// The state of one drive(): its targets, each axis's progress, the step counters, the outcome.
struct Rve::Drive {
  struct Axis {
    bool strain_done = false;  // a strain-controlled axis at its target
    double direction = 0.0;    // +1 compresses, -1 extends, 0 done or not strain-controlled
    double moving_time = 0.0;  // s its walls have moved in this drive (the wall ramp's clock)
  };
  // Steps counted since the drive began or since an event, each against its own limit.
  struct Counters {
    std::int64_t loading = 0;          // outside removal holds; against max_steps_per_stage
    std::int64_t hold = 0;             // of the current removal hold; against max_steps_per_stage
    std::int64_t since_record = 0;     // against output_every
    std::int64_t since_time_step = 0;  // against kTimeStepAdaptEvery
  };
  const TargetStage& targets;
  std::int64_t block;  // steps between control checks (failure_check_every, at least 1)
  std::array<Axis, 3> axis{};
  Counters steps{};
  // Removal hold (hold_after_removal): the strain-controlled walls stand still (apply_rate gives
  // them no speed) until the state is an equilibrium again; then they load on, from rest again
  // on a ramp.
  bool holding = false;
  Status status = Status::ok;
  bool equilibrium = false;

  bool strain_controlled(int k) const { return targets.axis[k].kind == AxisTarget::Kind::strain; }
  // A strain-controlled axis still on its way to the target.
  bool straining(int k) const { return strain_controlled(k) && !axis[k].strain_done; }
};

Status Rve::drive(const TargetStage& targets, const std::string& stage, const StopFn& stop) {
  stage_names_.push_back(stage);
  ++stage_index_;
  Drive d{targets, std::max<std::int64_t>(1, rc_.numerics.failure_check_every)};
  set_axis_controls(d);
  if (fixed_time_step_too_large()) {
    record(false);
    return Status::unstable_time_step;
  }
  apply_rate(d, measure().mean_stress);
  do {
    run_block(d, land_strain_axes(d));
    stop_arrived_axes(d);
  } while (control_check(d, stop) == Next::go_on);
  record(d.equilibrium);
  return d.status;
}

// Each axis's wall control for the targets: the stress servo, walls moving toward a strain target
// (done at once when the axis is there already), or walls held.
void Rve::set_axis_controls(Drive& d) {
  const Numerics& num = rc_.numerics;
  for (int k = 0; k < 3; ++k) {
    const AxisTarget& t = d.targets.axis[k];
    Drive::Axis& axis = d.axis[k];
    AxisControl c;
    c.max_velocity = 0.5 * num.strain_rate * length0_[k];  // per wall: each takes half the axis's strain
    if (t.kind == AxisTarget::Kind::stress) {
      c.mode = WallControl::stress;
      c.target_stress = t.value;
      c.servo_relaxation = kServoRelaxation;
    } else if (t.kind == AxisTarget::Kind::strain) {
      c.mode = WallControl::velocity;
      const double now = strain(k);
      axis.direction = t.value > now ? 1.0 : -1.0;
      c.inward_velocity = axis.direction * c.max_velocity;
      if (std::abs(t.value - now) < kLandingTolerance) {
        c.inward_velocity = 0.0;
        axis.strain_done = true;
        axis.direction = 0.0;
      }
    } else {
      c.mode = WallControl::velocity;
      c.inward_velocity = 0.0;
    }
    engine_->set_axis_control(k, c);
  }
}

// Prospective check of a fixed time step against the linear-branch stiffness bound of the
// lightest grain (the same estimate that gives the default initial step).
bool Rve::fixed_time_step_too_large() const {
  const std::optional<double>& dt = rc_.numerics.time_step;
  return dt && *dt > std::min(critical_time_step(), initial_critical_estimate_);
}

// The wall-speed rule. The cap is the case's strain rate, lowered (auto_rate) so that the
// inertial number I = rate d sqrt(rho / p) stays at kAutoRateInertialFraction of the threshold
// for the mean stress `mean_stress` (Pa). A moving strain-controlled wall runs at that cap, or,
// with wall_ramp_steps, on the trapezoidal profile of ramped_wall_speed; none moves in a hold.
void Rve::apply_rate(Drive& d, double mean_stress) {
  SscmEngine& e = *engine_;
  const Numerics& num = rc_.numerics;
  double rate = num.strain_rate;
  if (num.auto_rate) {
    const double p_eff = std::max(mean_stress, num.auto_rate_stress_floor);
    rate = std::min(rate, kAutoRateInertialFraction * num.max_inertial_number /
                              (mean_diameter_ * std::sqrt(density_ / p_eff)));
  }
  for (int k = 0; k < 3; ++k) {
    AxisControl c = e.axis_control(k);
    const double v_max = 0.5 * rate * length0_[k];  // per wall: each takes half the axis's strain
    c.max_velocity = v_max;
    const Drive::Axis& axis = d.axis[k];
    if (c.mode == WallControl::velocity && axis.direction != 0.0 && !axis.strain_done) {
      double v = d.holding ? 0.0 : v_max;
      if (num.wall_ramp_steps > 0 && !d.holding) {
        const double left = 0.5 * std::abs(d.targets.axis[k].value - strain(k)) * length0_[k];  // per wall
        v = ramped_wall_speed(v_max, static_cast<double>(num.wall_ramp_steps), e.time_step(),
                              static_cast<double>(d.block), left, axis.moving_time);
      }
      c.inward_velocity = axis.direction * v;
    }
    e.set_axis_control(k, c);
  }
}

// The strain-axis landing: the steps to the next control check, a block or fewer, so that no
// strain-controlled axis overshoots its target by more than one step. An axis within one step
// of its target lands on it (the wall speed of this one step is the distance left; the next
// control check stops the wall).
std::int64_t Rve::land_strain_axes(Drive& d) {
  SscmEngine& e = *engine_;
  std::int64_t n = d.block;
  if (d.holding) return n;
  for (int k = 0; k < 3; ++k) {
    if (!d.straining(k)) continue;
    const double target = d.targets.axis[k].value;
    const double v = e.axis_control(k).inward_velocity;
    const double now = strain(k);
    const double rate = 2.0 * std::abs(v) / length0_[k];  // strain per second (two walls)
    const double left = std::abs(target - now);
    if (left <= rate * e.time_step()) {
      AxisControl c = e.axis_control(k);
      c.inward_velocity = (target - now) * length0_[k] / (2.0 * e.time_step());
      e.set_axis_control(k, c);
      n = 1;
      continue;
    }
    n = std::min<std::int64_t>(
        n, std::max<std::int64_t>(1, static_cast<std::int64_t>(left / (rate * e.time_step()))));
  }
  return n;
}

// Integrates `steps` steps and counts them.
void Rve::run_block(Drive& d, std::int64_t steps) {
  SscmEngine& e = *engine_;
  e.run(steps);
  if (d.holding) {
    d.steps.hold += steps;
    removal_hold_steps_ += steps;
  } else {
    for (auto& axis : d.axis) axis.moving_time += static_cast<double>(steps) * e.time_step();
    d.steps.loading += steps;
  }
  d.steps.since_record += steps;
  d.steps.since_time_step += steps;
  steps_since_progress_ += steps;
  particle_steps_ += steps * static_cast<std::int64_t>(e.particles().size());
}

bool Rve::strain_axes_on_target(const TargetStage& t, const RveState& s) {
  for (int k = 0; k < 3; ++k) {
    const AxisTarget& a = t.axis[k];
    if (a.kind == AxisTarget::Kind::strain && !strain_on_target(s.strain[k], a.value)) return false;
  }
  return true;
}

// Stops the walls of each strain-controlled axis that has reached (or passed) its target.
void Rve::stop_arrived_axes(Drive& d) {
  if (d.holding) return;
  SscmEngine& e = *engine_;
  for (int k = 0; k < 3; ++k) {
    if (!d.straining(k)) continue;
    const double target = d.targets.axis[k].value;
    const double now = strain(k);
    const double v = e.axis_control(k).inward_velocity;
    if ((v > 0.0 && now >= target) || (v < 0.0 && now <= target) || strain_on_target(now, target)) {
      AxisControl c = e.axis_control(k);
      c.inward_velocity = 0.0;
      e.set_axis_control(k, c);
      d.axis[k].strain_done = true;
      d.axis[k].direction = 0.0;
    }
  }
}

// The control check after each block, in order: grain failures (and the start of a removal
// hold), blow-up, the wall speeds for the new state, time-step adaptation, a curve record,
// progress, breakdown, the quasi-static check, a stop request, then the end of a removal hold
// or the equilibrium test.
Rve::Next Rve::control_check(Drive& d, const StopFn& stop) {
  const Numerics& num = rc_.numerics;
  const std::size_t failed_before = failed_.size();
  check_failures();
  if (num.hold_after_removal && failed_.size() > failed_before && !d.holding) start_removal_hold(d);
  const RveState s = measure();
  if (!std::isfinite(s.mean_stress) || !std::isfinite(engine_->kinetic_energy()) ||
      !std::isfinite(s.volumetric_strain)) {
    // The integration blew up: report it with the last finite state, never garbage.
    blown_up_ = true;
    d.status = Status::unstable_time_step;
    return Next::end;
  }
  last_good_ = s;
  apply_rate(d, s.mean_stress);
  // A fixed time step is checked every block (it may be wrong from the first loaded contact);
  // a free one follows the critical step every kTimeStepAdaptEvery steps.
  if (num.time_step || d.steps.since_time_step >= kTimeStepAdaptEvery) {
    d.steps.since_time_step = 0;
    adapt_time_step(d.status);
    if (d.status != Status::ok) return Next::end;
  }
  if (d.steps.since_record >= num.output_every) {
    d.steps.since_record = 0;
    record(false);
  }
  if (progress_ && steps_since_progress_ >= kProgressEvery) {
    steps_since_progress_ = 0;
    progress_(s);
  }
  if (static_cast<double>(initial_grains_ - s.grains) > num.breakdown_removed_fraction * initial_grains_) {
    d.status = Status::breakdown;
    return Next::end;
  }
  if (s.mean_stress > quasi_static_check_from(num) && s.inertial_number > num.max_inertial_number) {
    d.status = Status::not_quasi_static;
    return Next::end;
  }
  if (stop && stop(s)) return Next::end;
  return d.holding ? removal_hold_check(d, s) : equilibrium_test(d, s);
}

// Grains were removed: the strain-controlled walls still moving stop until the state is an
// equilibrium again (removal_hold_check); the stress servos go on.
void Rve::start_removal_hold(Drive& d) {
  for (int k = 0; k < 3; ++k) {
    if (!d.straining(k)) continue;
    AxisControl c = engine_->axis_control(k);
    c.inward_velocity = 0.0;
    engine_->set_axis_control(k, c);
    d.holding = true;
  }
  if (d.holding) {
    ++removal_holds_;
    d.steps.hold = 0;
  }
}

// In a removal hold: an equilibrium ends it (recorded; the walls load on, from rest), or its
// step limit ends the drive.
Rve::Next Rve::removal_hold_check(Drive& d, const RveState& s) {
  if (balanced(d, s)) {
    note_equilibrium(d.targets, s);
    record(true);
    d.steps.since_record = 0;
    d.holding = false;
    for (auto& axis : d.axis) axis.moving_time = 0.0;
    apply_rate(d, s.mean_stress);
  } else if (d.steps.hold >= rc_.numerics.max_steps_per_stage) {
    d.status = Status::no_equilibrium;
    return Next::end;
  }
  return Next::go_on;
}

// The equilibrium test: balanced with every strain-controlled axis at its target ends the drive
// (ok), as does the stage's step limit (no_equilibrium).
Rve::Next Rve::equilibrium_test(Drive& d, const RveState& s) {
  bool at_target = balanced(d, s);
  for (int k = 0; k < 3 && at_target; ++k)
    if (d.strain_controlled(k)) at_target = d.axis[k].strain_done;
  if (at_target) {
    d.equilibrium = true;
    note_equilibrium(d.targets, s);
    return Next::end;
  }
  if (d.steps.loading >= rc_.numerics.max_steps_per_stage) {
    d.status = Status::no_equilibrium;
    return Next::end;
  }
  return Next::go_on;
}

// Stress-controlled axes at their targets and the forces balanced: an equilibrium, whatever the
// strain-controlled axes are doing.
bool Rve::balanced(const Drive& d, const RveState& s) const {
  const Numerics& num = rc_.numerics;
  if (!(s.unbalanced_force_ratio < num.equilibrium_unbalanced_ratio)) return false;
  for (int k = 0; k < 3; ++k) {
    const AxisTarget& t = d.targets.axis[k];
    if (t.kind == AxisTarget::Kind::stress &&
        std::abs(s.stress[k] - t.value) > num.equilibrium_stress_tolerance * std::abs(t.value))
      return false;
  }
  return true;
}

namespace {
// Version 4: sealed (checksum), fields written one by one, curve records optional.
constexpr std::uint64_t rve_tag = common::blob_tag("SCSMRVE4");

// A law's parameters in SscmLaw::for_each_param's order (the engine's checkpoint's too): each
// number as a double, the shear form as an int64.
void put_law(common::ByteWriter& w, const SscmParams& p) {
  SscmLaw::for_each_param(p, [&](const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<T>) {
      w.put(static_cast<std::int64_t>(field));
    } else {
      static_assert(std::is_same_v<T, double>);
      w.put(field);
    }
  });
}

// Field by field, as put_law wrote them; bitwise (a NaN-free law compares equal to itself).
bool same_law(common::ByteReader& r, const SscmParams& p) {
  bool same = true;
  SscmLaw::for_each_param(p, [&](const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<T>)
      same = (r.get<std::int64_t>() == static_cast<std::int64_t>(field)) && same;
    else
      same = (std::bit_cast<std::uint64_t>(r.get<double>()) == std::bit_cast<std::uint64_t>(field)) && same;
  });
  return same;
}

void put_state(common::ByteWriter& w, const RveState& s) {
  w.put(s.time);
  w.put(s.steps);
  w.put(s.stress);
  w.put(s.strain);
  for (double v : {s.volumetric_strain, s.mean_stress, s.differential_stress, s.porosity, s.coordination,
                   s.unbalanced_force_ratio, s.inertial_number})
    w.put(v);
  w.put(s.broken_grains);
  w.put(s.grains);
  w.put(s.pair_contacts);
  w.put(s.time_step);
  w.put(s.film_resets);
}

RveState get_state(common::ByteReader& r) {
  RveState s;
  s.time = r.get<double>();
  s.steps = r.get<std::int64_t>();
  s.stress = r.get<std::array<double, 3>>();
  s.strain = r.get<std::array<double, 3>>();
  for (double* v : {&s.volumetric_strain, &s.mean_stress, &s.differential_stress, &s.porosity,
                    &s.coordination, &s.unbalanced_force_ratio, &s.inertial_number})
    *v = r.get<double>();
  s.broken_grains = r.get<std::int64_t>();
  s.grains = r.get<std::int64_t>();
  s.pair_contacts = r.get<std::int64_t>();
  s.time_step = r.get<double>();
  s.film_resets = r.get<std::int64_t>();
  return s;
}
}  // namespace

Rve::Rve(const Rve& other)
    : rc_(other.rc_),
      engine_(other.engine_ ? std::make_unique<SscmEngine>(*other.engine_) : nullptr),
      length0_(other.length0_),
      volume0_(other.volume0_),
      mean_diameter_(other.mean_diameter_),
      density_(other.density_),
      initial_grains_(other.initial_grains_),
      particle_steps_(other.particle_steps_),
      curves_(other.curves_),
      stage_names_(other.stage_names_),
      stage_index_(other.stage_index_),
      failed_(other.failed_),
      critical_cracks_(other.critical_cracks_),
      progress_(other.progress_),
      steps_since_progress_(other.steps_since_progress_),
      last_good_(other.last_good_),
      blown_up_(other.blown_up_),
      initial_critical_estimate_(other.initial_critical_estimate_),
      largest_stress_error_(other.largest_stress_error_),
      largest_relative_stress_error_(other.largest_relative_stress_error_),
      removal_holds_(other.removal_holds_),
      removal_hold_steps_(other.removal_hold_steps_) {}

Rve& Rve::operator=(const Rve& other) {
  if (this == &other) return *this;
  rc_ = other.rc_;
  // Assigning into the engine that is there reuses its buffers (the point's rollback).
  if (!other.engine_)
    engine_.reset();
  else if (engine_)
    *engine_ = *other.engine_;
  else
    engine_ = std::make_unique<SscmEngine>(*other.engine_);
  length0_ = other.length0_;
  volume0_ = other.volume0_;
  mean_diameter_ = other.mean_diameter_;
  density_ = other.density_;
  initial_grains_ = other.initial_grains_;
  particle_steps_ = other.particle_steps_;
  curves_ = other.curves_;
  stage_names_ = other.stage_names_;
  stage_index_ = other.stage_index_;
  failed_ = other.failed_;
  critical_cracks_ = other.critical_cracks_;
  progress_ = other.progress_;
  steps_since_progress_ = other.steps_since_progress_;
  last_good_ = other.last_good_;
  blown_up_ = other.blown_up_;
  initial_critical_estimate_ = other.initial_critical_estimate_;
  largest_stress_error_ = other.largest_stress_error_;
  largest_relative_stress_error_ = other.largest_relative_stress_error_;
  removal_holds_ = other.removal_holds_;
  removal_hold_steps_ = other.removal_hold_steps_;
  return *this;
}

void Rve::clear_records() {
  for (auto& column : curves_.columns) column.clear();
  stage_names_.clear();
}

std::vector<std::byte> Rve::save_state(Records records) const {
  static_assert(std::is_trivially_copyable_v<FailedGrain>);
  common::ByteWriter w;
  w.tag(rve_tag);
  put_law(w, rc_.particle_law);
  put_law(w, rc_.wall_law);
  engine_->save(w);
  w.put(length0_);
  w.put(volume0_);
  w.put(mean_diameter_);
  w.put(density_);
  w.put(initial_grains_);
  w.put(particle_steps_);
  w.put<std::int32_t>(stage_index_);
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
  put_state(w, last_good_);
  w.put<std::uint8_t>(blown_up_ ? 1 : 0);
  w.put(initial_critical_estimate_);
  w.put(largest_stress_error_);
  w.put(largest_relative_stress_error_);
  w.put(removal_holds_);
  w.put(removal_hold_steps_);
  // The records last: what a lab run's outputs are made of, not what the next step depends on.
  w.put<std::uint8_t>(records == Records::kept ? 1 : 0);
  if (records == Records::kept) {
    w.put<std::uint64_t>(curves_.names.size());
    for (std::size_t c = 0; c < curves_.names.size(); ++c) {
      w.put_string(curves_.names[c]);
      w.put_string(curves_.units[c]);
      w.put_vector(curves_.columns[c]);
    }
    w.put<std::uint64_t>(stage_names_.size());
    for (const auto& n : stage_names_) w.put_string(n);
  }
  return w.take_sealed();
}

std::unique_ptr<Rve> Rve::restore(const RunCase& rc, std::span<const std::byte> bytes) {
  common::ByteReader r = common::open_sealed(bytes, rve_tag, "RVE state");
  const bool same_particle_law = same_law(r, rc.particle_law);
  const bool same_wall_law = same_law(r, rc.wall_law);
  if (!same_particle_law || !same_wall_law)
    throw std::runtime_error("RVE state was written with other SSCM parameters than this case");
  std::unique_ptr<Rve> v(new Rve(rc, FromCheckpoint{}));
  v->engine_ = std::make_unique<SscmEngine>(SscmEngine::load(r));
  if (v->engine_->settings().history_retention != rc.history_retention)
    throw std::runtime_error("RVE state was written with another history retention distance than this case");
  v->length0_ = r.get<std::array<double, 3>>();
  v->volume0_ = r.get<double>();
  v->mean_diameter_ = r.get<double>();
  v->density_ = r.get<double>();
  v->initial_grains_ = r.get<std::int64_t>();
  v->particle_steps_ = r.get<std::int64_t>();
  v->stage_index_ = r.get<std::int32_t>();
  v->failed_ = r.get_vector<FailedGrain>();
  const auto ncrack = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncrack; ++k) {
    const auto grain = r.get<std::int64_t>();
    const auto partner = r.get_vector<std::int64_t>();
    const auto direction = r.get_vector<Vec3>();
    if (partner.size() != direction.size()) throw std::runtime_error("RVE state: crack record mismatch");
    auto& cracks = v->critical_cracks_[grain];
    for (std::size_t c = 0; c < partner.size(); ++c) cracks.emplace_back(partner[c], direction[c]);
  }
  v->last_good_ = get_state(r);
  v->blown_up_ = r.get<std::uint8_t>() != 0;
  v->initial_critical_estimate_ = r.get<double>();
  v->largest_stress_error_ = r.get<double>();
  v->largest_relative_stress_error_ = r.get<double>();
  v->removal_holds_ = r.get<std::int64_t>();
  v->removal_hold_steps_ = r.get<std::int64_t>();
  if (r.get<std::uint8_t>() != 0) {
    const auto ncol = r.get<std::uint64_t>();
    if (ncol > 1000) throw std::runtime_error("RVE state: implausible curve column count");
    for (std::uint64_t c = 0; c < ncol; ++c) {
      v->curves_.names.push_back(r.get_string());
      v->curves_.units.push_back(r.get_string());
      v->curves_.columns.push_back(r.get_vector<double>());
    }
    const auto nstage = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < nstage; ++k) v->stage_names_.push_back(r.get_string());
  } else {
    for (const CurveColumn& column : kCurveColumns) v->curves_.add_column(column.name, column.unit);
  }
  if (!r.at_end()) throw std::runtime_error("RVE state: trailing bytes");
  // A state saved with mass scaling, restored into a case without it (or with a fixed time step):
  // its grains move with their own masses from the first step, before any check of the step.
  if (!(mass_scaling_used(rc.numerics) > 1.0)) v->unscale_masses();
  // The affine flow is the restoring case's choice, as the other numerics are.
  v->engine_->set_affine_flow(rc.numerics.affine_flow);
  return v;
}

}  // namespace dem::rve
