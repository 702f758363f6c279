#include "dem/packing/sample.hpp"

#include <algorithm>
#include <cmath>

namespace dem::packing {

PackingSpec packing_spec(const SampleSpec& spec) {
  PackingSpec p;
  p.porosity = spec.porosity;
  p.d_min = spec.d_min_m;
  p.d_max = spec.d_max_m;
  p.box = spec.box_m;
  p.seed = spec.seed;
  p.density = spec.density_kg_m3;
  p.relax_tolerance = spec.relax_tolerance;
  p.relax_max_steps = spec.relax_max_steps;
  return p;
}

SampleStats sample_stats(const Packing& pk) {
  SampleStats s;
  const Particles& p = pk.particles;
  s.particles = static_cast<std::int64_t>(p.size());
  s.contacts = static_cast<std::int64_t>(pk.pairs.size());
  s.wall_contacts = static_cast<std::int64_t>(pk.wall_particle.size());
  if (s.particles > 0) {
    s.coordination = 2.0 * s.contacts / s.particles;
    s.coordination_with_walls = (2.0 * s.contacts + s.wall_contacts) / s.particles;
  }
  s.porosity = 1.0 - p.total_volume() / pk.box.volume();
  for (std::size_t k = 0; k < pk.pairs.size(); ++k) {
    const double rel = pk.pair_overlap[k] / (p.radius[pk.pairs[k].i] + p.radius[pk.pairs[k].j]);
    s.mean_overlap_rel += rel;
    s.max_overlap_rel = std::max(s.max_overlap_rel, rel);
  }
  if (!pk.pairs.empty()) s.mean_overlap_rel /= static_cast<double>(pk.pairs.size());
  if (s.particles > 0) {
    const auto [lo, hi] = std::minmax_element(p.radius.begin(), p.radius.end());
    s.d_min_m = 2.0 * *lo;
    s.d_max_m = 2.0 * *hi;
    // Force-free start: any law gives zero force at zero effective overlap; a stiff linear
    // spring makes any leftover overlap visible.
    LinearParams law{1e6, 4e5, 0.0, 0.3};
    EngineSettings es;
    es.time_step = 1e-9;
    es.skin = 0.1 * *lo;
    Engine<LinearSpringDashpot> e(p, pk.box, law, law, es);
    e.set_reference_overlaps();
    for (const auto& c : e.contacts()) s.max_contact_force_N = std::max(s.max_contact_force_N, norm(c.force));
    for (int w = 0; w < 6; ++w)
      for (const auto& c : e.wall_contacts(w))
        s.max_contact_force_N = std::max(s.max_contact_force_N, norm(c.force));
  }
  return s;
}

}  // namespace dem::packing
