#include "dem/rve/microstate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace dem::rve {

namespace {

// Decile k / 10 (k = 1..9) of v by linear interpolation between order statistics (NumPy's
// default); NaN for an empty v.
std::array<double, Microstate::kDeciles> deciles(std::vector<double> v) {
  std::array<double, Microstate::kDeciles> d;
  d.fill(std::numeric_limits<double>::quiet_NaN());
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  for (int k = 0; k < Microstate::kDeciles; ++k) {
    const double x = 0.1 * (k + 1) * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(x));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    d[k] = v[lo] + (x - static_cast<double>(lo)) * (v[hi] - v[lo]);
  }
  return d;
}

std::string join(const std::array<double, Microstate::kDeciles>& d) {
  std::string s;
  for (double x : d) s += fmt::format(" {:.6g}", x);
  return s;
}

}  // namespace

std::vector<ContactState> contact_states(const Rve& rve) {
  const auto& e = rve.engine();
  const Particles& p = e.particles();
  const SscmParams& law = e.particle_params();
  std::vector<ContactState> out;
  for (const auto& c : e.contacts()) {
    if (!c.closed) continue;
    const Vec3 d = p.position[c.i] - p.position[c.j];
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    ContactState s;
    s.id_i = p.id[c.i];
    s.id_j = p.id[c.j];
    s.normal_force = dot(c.force, n);
    s.max_normal_force = c.history.max_normal_force;
    s.clay_thickness_change = c.history.clay_thickness_change;
    s.crack_length = SscmLaw::crack_length(law, c.history);
    s.indented_radius = c.history.i_is_indented ? p.radius[c.i] : p.radius[c.j];
    const double overlap = p.radius[c.i] + p.radius[c.j] - dist;
    s.contact_point = p.position[c.j] + (p.radius[c.j] - 0.5 * overlap) * n;
    out.push_back(s);
  }
  return out;
}

Microstate microstate(const Rve& rve) {
  const auto& e = rve.engine();
  const Particles& p = e.particles();
  const double T_c = e.particle_params().T_c;
  std::vector<double> fmax_over_fn, thickness, crack;
  std::int64_t reloading = 0;
  for (const ContactState& c : contact_states(rve)) {
    if (c.normal_force > 0.0) fmax_over_fn.push_back(c.max_normal_force / c.normal_force);
    reloading += c.normal_force < 0.99 * c.max_normal_force;
    thickness.push_back(T_c > 0.0 ? c.clay_thickness_change / T_c : 0.0);
    crack.push_back(c.crack_length / c.indented_radius);
  }
  Microstate m;
  m.contacts = static_cast<std::int64_t>(thickness.size());
  m.reloading_share = m.contacts > 0 ? static_cast<double>(reloading) / static_cast<double>(m.contacts) : 0.0;
  m.fmax_over_fn = deciles(std::move(fmax_over_fn));
  m.thickness_change_over_T_c = deciles(std::move(thickness));
  m.crack_over_radius = deciles(std::move(crack));
  double diameter = 0.0;
  for (double r : p.radius) diameter += 2.0 * r;
  diameter = p.size() > 0 ? diameter / static_cast<double>(p.size()) : 1.0;
  const Box& b = e.box();
  const auto wall_distance = [&](const Vec3& x) {  // to the nearest wall, in mean diameters
    double nearest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) nearest = std::min({nearest, x[k] - b.lo[k], b.hi[k] - x[k]});
    return nearest / diameter;
  };
  std::vector<double> distance, every;
  for (const auto& f : rve.failed_grains()) distance.push_back(wall_distance(f.position));
  for (const Vec3& x : p.position) every.push_back(wall_distance(x));
  m.broken_grains = static_cast<std::int64_t>(distance.size());
  m.broken_wall_distance = deciles(std::move(distance));
  m.grain_wall_distance = deciles(std::move(every));
  return m;
}

std::string to_line(const Microstate& m) {
  return fmt::format(
      "microstate: contacts {}, reloading {:.6g}, fmax_over_fn{}, dT_over_Tc{}, crack_over_radius{}, broken "
      "{}, "
      "broken_wall_distance_d{}, grain_wall_distance_d{}",
      m.contacts, m.reloading_share, join(m.fmax_over_fn), join(m.thickness_change_over_T_c),
      join(m.crack_over_radius), m.broken_grains, join(m.broken_wall_distance), join(m.grain_wall_distance));
}

}  // namespace dem::rve
