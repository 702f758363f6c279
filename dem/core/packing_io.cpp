#include "dem/core/packing_io.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace dem {

Particles read_text_packing(const std::filesystem::path& file, double density) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open packing file");
  std::string line;
  long long n = -1;
  if (!std::getline(in, line) || !(std::istringstream(line) >> n) || n < 0)
    throw std::runtime_error(file.string() + ":1: expected the sphere count on the first line");
  Particles p;
  for (long long k = 0; k < n; ++k) {
    if (!std::getline(in, line))
      throw std::runtime_error(file.string() + ": expected " + std::to_string(n) + " spheres, found " +
                               std::to_string(k));
    std::istringstream s(line);
    Vec3 x;
    double r = 0.0;
    if (!(s >> x.x >> x.y >> x.z >> r))
      throw std::runtime_error(file.string() + ":" + std::to_string(k + 2) +
                               ": expected 'x y z r' in metres");
    if (!(r > 0.0))
      throw std::runtime_error(file.string() + ":" + std::to_string(k + 2) + ": radius must be > 0 m; got " +
                               std::to_string(r));
    p.add(x, r, density);
  }
  return p;
}

void write_text_packing(const std::filesystem::path& file, const Particles& p) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write packing file");
  std::fprintf(f, "%zu\n", p.size());
  for (std::size_t a = 0; a < p.size(); ++a)
    std::fprintf(f, "%.17g %.17g %.17g %.17g\n", p.position[a].x, p.position[a].y, p.position[a].z,
                 p.radius[a]);
  std::fclose(f);
}

}  // namespace dem
