#include "dem/rve/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/core.h>

namespace dem::rve {
namespace {

TargetStage hydrostatic(double p) {
  TargetStage t;
  for (auto& a : t.axis) a = {AxisTarget::Kind::stress, p};
  return t;
}

struct Runner {
  Rve& rve;
  ProtocolResult out;
  bool ok = true;
  bool drive(const TargetStage& t, const std::string& stage, const Rve::StopFn& stop = {}) {
    if (!ok) return false;
    const Status s = rve.drive(t, stage, stop);
    if (s != Status::ok) {
      ok = false;
      out.status = s;
      out.failed_stage = stage;
    }
    return ok;
  }
};

void hydrostatic_cycles(Runner& r, const Protocol& p) {
  std::vector<double> peak_strain, permanent, total;
  if (!r.drive(hydrostatic(p.start), fmt::format("consolidate to {:g} MPa", p.start * 1e-6))) return;
  const double reference = r.rve.state().volumetric_strain;
  for (double peak : p.peaks) {
    if (!r.drive(hydrostatic(peak), fmt::format("load to {:g} MPa", peak * 1e-6))) break;
    const double at_peak = r.rve.state().volumetric_strain - reference;
    if (!r.drive(hydrostatic(p.unload_to), fmt::format("unload from {:g} MPa to {:g} MPa", peak * 1e-6, p.unload_to * 1e-6))) break;
    const double after = r.rve.state().volumetric_strain - reference;
    peak_strain.push_back(at_peak);
    permanent.push_back(after);
    total.push_back(at_peak);
  }
  std::vector<double> fraction;
  for (std::size_t k = 0; k < permanent.size(); ++k) fraction.push_back(total[k] > 0 ? permanent[k] / total[k] : 0.0);
  std::vector<double> peaks_mpa;
  for (std::size_t k = 0; k < permanent.size(); ++k) peaks_mpa.push_back(p.peaks[k] * 1e-6);
  r.out.results.add("peaks_MPa", peaks_mpa)
      .add("volumetric_strain_at_peak", peak_strain)
      .add("permanent_volumetric_strain", permanent)
      .add("irrecoverable_fraction", fraction)
      .add("reference_state_MPa", p.start * 1e-6);
}

// Grains that the consolidation left with one critical crack (one more fails them), and those it
// failed: what the later loading starts from.
void consolidation_damage(Runner& r) {
  r.out.results.add("grains_with_one_critical_crack_after_consolidation", r.rve.grains_with_one_critical_crack())
      .add("grains_failed_in_consolidation", static_cast<std::int64_t>(r.rve.failed_grains().size()));
}

void triaxial(Runner& r, const Protocol& p) {
  if (!r.drive(hydrostatic(p.confining), fmt::format("consolidate to {:g} MPa", p.confining * 1e-6))) return;
  consolidation_damage(r);
  const RveState start = r.rve.state();
  PeakWatch peak;
  peak.confining = p.confining;
  peak.drop_fraction = p.peak_drop_fraction;
  auto watch = [&](const RveState& s) { peak.observe(s.differential_stress, s.strain[2] - start.strain[2]); };
  auto loading = [&](double strain_limit) {
    TargetStage t;
    t.axis[0] = t.axis[1] = {AxisTarget::Kind::stress, p.confining};
    t.axis[2] = {AxisTarget::Kind::strain, strain_limit};
    return t;
  };
  const double strain_end = start.strain[2] + p.max_axial_strain;
  auto stop_rule = [&](const RveState& s) {
    watch(s);
    if (p.stop == Protocol::Stop::past_peak) return peak.past_peak;
    if (p.stop == Protocol::Stop::stress) return s.differential_stress >= p.stop_differential;
    return false;
  };
  if (!p.cyclic) {
    r.drive(loading(strain_end), "axial loading", stop_rule);
  } else {
    double next = p.cycle_increment;
    int cycle = 0;
    while (r.ok) {
      ++cycle;
      bool reached = false;
      r.drive(loading(strain_end), fmt::format("cycle {} loading to q = {:g} MPa", cycle, next * 1e-6),
              [&](const RveState& s) {
                const bool end = stop_rule(s);
                reached = s.differential_stress >= next;
                return end || reached;
              });
      if (!r.ok || peak.past_peak || !reached || r.rve.state().strain[2] >= strain_end) break;
      r.drive(loading(start.strain[2]), fmt::format("cycle {} unloading to q = {:g} MPa", cycle, p.cycle_unload_to * 1e-6),
              [&](const RveState& s) { return s.differential_stress <= p.cycle_unload_to; });
      next += p.cycle_increment;
    }
  }
  // A peak is a maximum that q has fallen past (the stop rule's past_peak); otherwise the largest
  // q is only where the loading ended. A run stopped by the removed-grain limit (breakdown)
  // reports q at breakdown under its own keys, whatever q was doing then.
  const RveState end = r.rve.state();
  r.out.results.add("confining_MPa", p.confining * 1e-6)
      .add("max_differential_stress_MPa", peak.q_max * 1e-6)
      .add("axial_strain_at_max", peak.strain_at_max)
      .add("past_peak", peak.past_peak)
      .add("final_differential_stress_MPa", end.differential_stress * 1e-6)
      .add("final_axial_strain", end.strain[2] - start.strain[2]);
  if (peak.past_peak)
    r.out.results.add("peak_differential_stress_MPa", peak.q_max * 1e-6).add("axial_strain_at_peak", peak.strain_at_max);
  if (r.out.status == Status::breakdown) {
    const double initial = static_cast<double>(r.rve.initial_grains());
    r.out.results.add("breakdown_differential_stress_MPa", end.differential_stress * 1e-6)
        .add("axial_strain_at_breakdown", end.strain[2] - start.strain[2])
        .add("removed_fraction_at_breakdown", static_cast<double>(r.rve.initial_grains() - end.grains) / initial)
        .add("breakdown_removed_fraction", r.rve.run_case().numerics.breakdown_removed_fraction);
  }
}

void uniaxial_depletion(Runner& r, const Protocol& p) {
  TargetStage in_situ;
  in_situ.axis[0] = in_situ.axis[1] = {AxisTarget::Kind::stress, p.initial_lateral};
  in_situ.axis[2] = {AxisTarget::Kind::stress, p.initial_axial};
  if (!r.drive(in_situ, fmt::format("consolidate to sigma1' = {:g}, sigma3' = {:g} MPa", p.initial_axial * 1e-6,
                                    p.initial_lateral * 1e-6)))
    return;
  consolidation_damage(r);
  // sigma: the measured axial stress of each equilibrium (within equilibrium_stress_tolerance of
  // its target, not equal to it); target: what the stage asked for.
  const RveState in_situ_state = r.rve.state();
  std::vector<double> sigma{in_situ_state.stress[2] * 1e-6}, target{p.initial_axial * 1e-6},
      eps{in_situ_state.strain[2]}, lateral{in_situ_state.stress[0] * 1e-6};
  const double eps0 = eps.front();
  for (double s = p.initial_axial; s < p.final_axial - 1e-9 * p.final_axial;) {
    s = std::min(s + p.increment, p.final_axial);
    TargetStage t;
    t.axis[0] = t.axis[1] = {AxisTarget::Kind::fixed, 0.0};
    t.axis[2] = {AxisTarget::Kind::stress, s};
    if (!r.drive(t, fmt::format("deplete: sigma1' = {:g} MPa", s * 1e-6))) break;
    const RveState st = r.rve.state();
    sigma.push_back(st.stress[2] * 1e-6);
    target.push_back(s * 1e-6);
    eps.push_back(st.strain[2]);
    lateral.push_back(0.5 * (st.stress[0] + st.stress[1]) * 1e-6);
  }
  std::vector<double> axial_strain;
  for (double e : eps) axial_strain.push_back(e - eps0);
  const std::size_t n = sigma.size();
  double largest_error = 0.0;
  for (std::size_t k = 0; k < n; ++k) largest_error = std::max(largest_error, std::abs(sigma[k] - target[k]));
  r.out.results.add("sigma1_MPa", sigma)
      .add("sigma1_target_MPa", target)
      .add("axial_strain_from_in_situ", axial_strain)
      .add("sigma3_MPa", lateral)
      .add("largest_axial_stress_error_MPa", largest_error);
  if (n >= 2 && r.ok) {
    // Rates per bar (0.1 MPa) of the measured effective-stress change; the target-stress form
    // (what was reported before issue 10) beside it, for comparison. The two differ by the
    // stress errors at the ends, each within equilibrium_stress_tolerance of its target.
    r.out.results.add("compaction_rate_per_bar", axial_strain.back() / ((sigma.back() - sigma.front()) * 10.0))
        .add("compaction_rate_per_bar_target_stress", axial_strain.back() / ((target.back() - target.front()) * 10.0));
    // Tangent at the final stress: slope over the last two increments (or one if only one).
    const std::size_t back = std::min<std::size_t>(2, n - 1);
    const double tangent = (axial_strain[n - 1] - axial_strain[n - 1 - back]) / ((sigma[n - 1] - sigma[n - 1 - back]) * 10.0);
    r.out.results.add("compaction_rate_per_bar_tangent", tangent);
    r.out.results.add("lateral_stress_ratio_final", lateral.back() / sigma.back());
  }
  r.out.results.add("depletion_reached_MPa", target.back());
}

void targets(Runner& r, const Protocol& p) {
  int k = 0;
  for (const TargetStage& t : p.stages)
    if (!r.drive(t, fmt::format("stage {}", ++k))) break;
  r.out.results.add("stages_completed", static_cast<std::int64_t>(r.rve.stage_names().size()));
}

}  // namespace

ProtocolResult run_protocol(Rve& rve) {
  Runner r{rve, {}};
  const Protocol& p = rve.run_case().protocol;
  switch (p.type) {
    case ProtocolType::hydrostatic_cycles: hydrostatic_cycles(r, p); break;
    case ProtocolType::triaxial: triaxial(r, p); break;
    case ProtocolType::uniaxial_depletion: uniaxial_depletion(r, p); break;
    case ProtocolType::targets: targets(r, p); break;
  }
  r.out.results.add("broken_grains", static_cast<std::int64_t>(rve.failed_grains().size()));
  return std::move(r.out);
}

}  // namespace dem::rve
