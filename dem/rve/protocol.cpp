#include "dem/rve/protocol.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem::rve {
namespace {

TargetStage hydrostatic(double p) {
  TargetStage t;
  for (auto& a : t.axis) a = {AxisTarget::Kind::stress, p};
  return t;
}

TargetStage in_situ_stage(const Protocol& p) {
  TargetStage t;
  t.axis[0] = t.axis[1] = {AxisTarget::Kind::stress, p.initial_lateral};
  t.axis[2] = {AxisTarget::Kind::stress, p.initial_axial};
  return t;
}

struct Runner {
  Rve& rve;
  const ConsolidationHooks& hooks;
  ProtocolResult out;
  bool ok = true;
  // The protocol's first stage (consolidation_stage): skipped when the RVE was restored after it,
  // followed by the hook that saves the state otherwise.
  bool consolidate(const ConsolidationStage& c) {
    if (hooks.already_consolidated) {
      if (rve.stage_names().empty() || rve.stage_names().back() != c.name)
        throw std::logic_error("run_protocol: the restored RVE did not end with the stage '" + c.name + "'");
      return true;
    }
    if (!drive(c.target, c.name)) return false;
    if (hooks.after_consolidation) hooks.after_consolidation(rve);
    return true;
  }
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
  if (!r.consolidate(*consolidation_stage(p))) return;
  const double reference = r.rve.state().volumetric_strain;
  for (double peak : p.peaks) {
    if (!r.drive(hydrostatic(peak), fmt::format("load to {:g} MPa", peak * 1e-6))) break;
    const double at_peak = r.rve.state().volumetric_strain - reference;
    if (!r.drive(hydrostatic(p.unload_to),
                 fmt::format("unload from {:g} MPa to {:g} MPa", peak * 1e-6, p.unload_to * 1e-6)))
      break;
    const double after = r.rve.state().volumetric_strain - reference;
    peak_strain.push_back(at_peak);
    permanent.push_back(after);
    total.push_back(at_peak);
  }
  CyclesResult out;
  for (std::size_t k = 0; k < permanent.size(); ++k) {
    out.irrecoverable_fraction.push_back(total[k] > 0 ? permanent[k] / total[k] : 0.0);
    out.peaks_MPa.push_back(p.peaks[k] * 1e-6);
  }
  out.volumetric_strain_at_peak = std::move(peak_strain);
  out.permanent_volumetric_strain = std::move(permanent);
  out.reference_state_MPa = p.start * 1e-6;
  r.out.results = std::move(out);
}

ConsolidationDamage consolidation_damage(const Rve& rve) {
  return {rve.grains_with_one_critical_crack(), static_cast<std::int64_t>(rve.failed_grains().size())};
}

void triaxial(Runner& r, const Protocol& p) {
  TriaxialResult out;
  if (!r.consolidate(*consolidation_stage(p))) return;
  out.consolidation = consolidation_damage(r.rve);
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
      r.drive(loading(start.strain[2]),
              fmt::format("cycle {} unloading to q = {:g} MPa", cycle, p.cycle_unload_to * 1e-6),
              [&](const RveState& s) { return s.differential_stress <= p.cycle_unload_to; });
      next += p.cycle_increment;
    }
  }
  // A peak is a maximum that q has fallen past (the stop rule's past_peak); otherwise the largest
  // q is only where the loading ended. A run stopped by the removed-grain limit (breakdown)
  // reports q at breakdown under its own keys, whatever q was doing then.
  const RveState end = r.rve.state();
  out.confining_MPa = p.confining * 1e-6;
  out.max_differential_stress_MPa = peak.q_max * 1e-6;
  out.axial_strain_at_max = peak.strain_at_max;
  out.past_peak = peak.past_peak;
  out.final_differential_stress_MPa = end.differential_stress * 1e-6;
  out.final_axial_strain = end.strain[2] - start.strain[2];
  if (peak.past_peak) out.peak = TriaxialResult::Peak{peak.q_max * 1e-6, peak.strain_at_max};
  if (r.out.status == Status::breakdown) {
    const double initial = static_cast<double>(r.rve.initial_grains());
    out.breakdown =
        TriaxialResult::Breakdown{end.differential_stress * 1e-6, end.strain[2] - start.strain[2],
                                  static_cast<double>(r.rve.initial_grains() - end.grains) / initial,
                                  r.rve.run_case().numerics.breakdown_removed_fraction};
  }
  r.out.results = std::move(out);
}

void uniaxial_depletion(Runner& r, const Protocol& p) {
  DepletionResult out;
  if (!r.consolidate(*consolidation_stage(p))) return;
  out.consolidation = consolidation_damage(r.rve);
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
  out.largest_axial_stress_error_MPa = largest_error;
  if (n >= 2 && r.ok) {
    // Rates per bar (0.1 MPa) of the measured effective-stress change; the target-stress form
    // (the strain over the change of the targets) beside it, for comparison. The two differ by the
    // stress errors at the ends, each within equilibrium_stress_tolerance of its target.
    // Tangent at the final stress: slope over the last two increments (or one if only one).
    const std::size_t back = std::min<std::size_t>(2, n - 1);
    out.rates = DepletionResult::Rates{
        axial_strain.back() / ((sigma.back() - sigma.front()) * 10.0),
        axial_strain.back() / ((target.back() - target.front()) * 10.0),
        (axial_strain[n - 1] - axial_strain[n - 1 - back]) / ((sigma[n - 1] - sigma[n - 1 - back]) * 10.0),
        lateral.back() / sigma.back()};
  }
  out.depletion_reached_MPa = target.back();
  out.sigma1_MPa = std::move(sigma);
  out.sigma1_target_MPa = std::move(target);
  out.axial_strain_from_in_situ = std::move(axial_strain);
  out.sigma3_MPa = std::move(lateral);
  r.out.results = std::move(out);
}

void targets(Runner& r, const Protocol& p) {
  int k = 0;
  for (const TargetStage& t : p.stages)
    if (!r.drive(t, fmt::format("stage {}", ++k))) break;
  r.out.results = TargetsResult{static_cast<std::int64_t>(r.rve.stage_names().size())};
}

}  // namespace

std::optional<ConsolidationStage> consolidation_stage(const Protocol& p) {
  switch (p.type) {
    case ProtocolType::hydrostatic_cycles:
      return ConsolidationStage{hydrostatic(p.start), fmt::format("consolidate to {:g} MPa", p.start * 1e-6)};
    case ProtocolType::triaxial:
      return ConsolidationStage{hydrostatic(p.confining),
                                fmt::format("consolidate to {:g} MPa", p.confining * 1e-6)};
    case ProtocolType::uniaxial_depletion:
      return ConsolidationStage{in_situ_stage(p),
                                fmt::format("consolidate to sigma1' = {:g}, sigma3' = {:g} MPa",
                                            p.initial_axial * 1e-6, p.initial_lateral * 1e-6)};
    case ProtocolType::targets:
      return std::nullopt;
  }
  return std::nullopt;
}

ProtocolResult run_protocol(Rve& rve, const ConsolidationHooks& hooks) {
  if (hooks.already_consolidated && !consolidation_stage(rve.run_case().protocol))
    throw std::logic_error("run_protocol: a targets protocol has no consolidation stage to skip");
  Runner r{rve, hooks, {}};
  const Protocol& p = rve.run_case().protocol;
  switch (p.type) {
    case ProtocolType::hydrostatic_cycles:
      hydrostatic_cycles(r, p);
      break;
    case ProtocolType::triaxial:
      triaxial(r, p);
      break;
    case ProtocolType::uniaxial_depletion:
      uniaxial_depletion(r, p);
      break;
    case ProtocolType::targets:
      targets(r, p);
      break;
  }
  r.out.broken_grains = static_cast<std::int64_t>(rve.failed_grains().size());
  return std::move(r.out);
}

}  // namespace dem::rve
