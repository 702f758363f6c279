#include "dem/core/particles.hpp"

namespace dem {
namespace {
template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
template <class T>
void keep(std::vector<T>& v, const std::vector<char>& removed) {
  std::size_t w = 0;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!removed[k]) v[w++] = v[k];
  v.resize(w);
}
template <class F>
void for_each_field(Particles& p, F&& f) {
  f(p.position);
  f(p.velocity);
  f(p.angular_velocity);
  f(p.force);
  f(p.torque);
  f(p.radius);
  f(p.mass);
  f(p.inv_mass);
  f(p.inv_inertia);
  f(p.mass_scale);
  f(p.id);
}
}  // namespace

void Particles::permute(const std::vector<std::size_t>& order) {
  for_each_field(*this, [&](auto& v) { apply_order(v, order); });
}

std::vector<std::int64_t> Particles::remove_if(const std::vector<char>& removed) {
  std::vector<std::int64_t> map(size(), -1);
  std::int64_t next = 0;
  for (std::size_t k = 0; k < size(); ++k)
    if (!removed[k]) map[k] = next++;
  for_each_field(*this, [&](auto& v) { keep(v, removed); });
  return map;
}

double Particles::total_volume() const {
  constexpr double pi = 3.14159265358979323846;
  double v = 0.0;
  for (double r : radius) v += 4.0 / 3.0 * pi * r * r * r;
  return v;
}

}  // namespace dem
