#include "dem/packing/generator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace dem::packing {
namespace {
constexpr double pi = 3.14159265358979323846;

// SplitMix64-seeded mt19937_64 and our own uniform transform: std::uniform_real_distribution
// is implementation-defined, and packings must be identical on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
}  // namespace

double expected_count(const PackingSpec& s) {
  const double a = s.d_min, b = s.d_max;
  const double mean_d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  const double v_box = s.box[0] * s.box[1] * s.box[2];
  return (1.0 - s.porosity) * v_box / (pi / 6.0 * mean_d3);
}

std::vector<double> draw_radii(const PackingSpec& s, double* scale_factor) {
  const auto n = static_cast<std::size_t>(std::llround(expected_count(s)));
  std::mt19937_64 rng(s.seed);
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k)
    r[k] = 0.5 * (s.d_min +
                  (s.d_max - s.d_min) * (static_cast<double>(k) + uniform01(rng)) / static_cast<double>(n));
  for (std::size_t k = n; k > 1; --k) std::swap(r[k - 1], r[rng() % k]);  // Fisher-Yates
  double v = 0.0;
  for (double x : r) v += 4.0 / 3.0 * pi * x * x * x;
  const double target = (1.0 - s.porosity) * s.box[0] * s.box[1] * s.box[2];
  const double scale = std::cbrt(target / v);
  for (double& x : r) x *= scale;
  if (scale_factor) *scale_factor = scale;
  return r;
}

LinearParams relaxation_params(const PackingSpec& s) {
  // k ~ E* r with a nominal 1 GPa keeps overlaps-to-force scaling physical-looking; the value
  // only sets the time scale of the relaxation.
  LinearParams p;
  p.normal_stiffness = 1e9 * 0.5 * s.d_min;
  p.tangential_stiffness = 0.0;
  p.normal_damping = 0.0;
  p.friction = 0.0;
  return p;
}

Packing generate(const PackingSpec& s, const std::function<void(std::int64_t, std::int64_t)>& progress) {
  double scale = 1.0;
  std::vector<double> radii = draw_radii(s, &scale);
  std::mt19937_64 rng(s.seed ^ 0x9E3779B97F4A7C15ull);
  Particles p;
  for (double r : radii) {
    Vec3 x;
    for (int k = 0; k < 3; ++k) x[k] = r + (s.box[k] - 2.0 * r) * uniform01(rng);
    p.add(x, r, s.density);
  }
  Box box;
  for (int k = 0; k < 3; ++k) {
    box.lo[k] = 0.0;
    box.hi[k] = s.box[k];
  }
  const LinearParams law = relaxation_params(s);
  EngineSettings es;
  const double r_min = *std::min_element(radii.begin(), radii.end());
  const double m_min = s.density * 4.0 / 3.0 * pi * r_min * r_min * r_min;
  // ~12 neighbours at most per sphere in a dense packing: dt = 0.5 sqrt(m / (12 k)) is well
  // inside the stability limit sqrt(2 m / K) of the engine's estimate.
  es.time_step = 0.5 * std::sqrt(m_min / (12.0 * law.normal_stiffness));
  es.skin = 0.5 * r_min;
  es.local_damping = 0.7;
  // One thread, always: a sample must not depend on how many cores made it (the summation
  // order of a multi-threaded relaxation would change the packing).
  es.threads = 1;
  Engine<LinearSpringDashpot> engine(std::move(p), box, law, law, es);

  Packing out;
  const std::int64_t check_every = 50;
  while (out.relax_steps < s.relax_max_steps) {
    engine.run(check_every);
    out.relax_steps += check_every;
    out.relax_unbalanced_ratio = engine.unbalanced_force_ratio();
    if (progress) progress(out.relax_steps, s.relax_max_steps);
    if (out.relax_unbalanced_ratio < s.relax_tolerance) {
      out.relax_converged = true;
      break;
    }
  }
  out.particles = engine.particles();
  out.box = engine.box();
  for (const auto& c : engine.contacts()) {
    const double ov = out.particles.radius[c.i] + out.particles.radius[c.j] -
                      norm(out.particles.position[c.i] - out.particles.position[c.j]);
    if (ov > 0.0) {
      out.pairs.push_back({c.i, c.j});
      out.pair_overlap.push_back(ov);
    }
  }
  for (int w = 0; w < 6; ++w)
    for (const auto& c : engine.wall_contacts(w)) {
      const int axis = w / 2;
      const double gap = w % 2 == 0 ? out.particles.position[c.i][axis] - out.box.lo[axis]
                                    : out.box.hi[axis] - out.particles.position[c.i][axis];
      const double ov = out.particles.radius[c.i] - gap;
      if (ov > 0.0) {
        out.wall_particle.push_back(c.i);
        out.wall_id.push_back(w);
        out.wall_overlap.push_back(ov);
      }
    }
  out.scale_factor = scale;
  return out;
}

}  // namespace dem::packing
