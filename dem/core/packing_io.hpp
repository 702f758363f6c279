// Plain-text packings: first line the sphere count N, then N lines "x y z r" in metres
// (the format of cases/bench/b1/packing_5k.txt).
#pragma once
#include <filesystem>

#include "dem/core/particles.hpp"

namespace dem {

/// Reads a text packing; density in kg/m^3. Throws std::runtime_error naming the file and line
/// on a malformed or truncated file, or a non-positive radius.
Particles read_text_packing(const std::filesystem::path& file, double density);

/// Writes positions and radii in the same format (17 significant digits: a lossless round trip).
void write_text_packing(const std::filesystem::path& file, const Particles& p);

}  // namespace dem
