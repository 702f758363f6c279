// The digital sample of a run as validated SI values: what the packing generator builds
// (Mehranpour et al. 2021, section 3.1). Read from a case file's [sample] table by
// dem/config/sample.hpp, which checks every value against dem/packing/parameters.hpp; the
// generator assumes a valid spec.
#pragma once
#include <array>
#include <cstdint>
#include <string>

namespace dem::packing {

struct SampleSpec {
  std::string name;             // case name, used in output file names
  double porosity;              // 1 - sum(sphere volume) / box volume (packing::parameter::porosity)
  double d_min_m;               // smallest sphere diameter [m], > 0
  double d_max_m;               // largest sphere diameter [m], >= d_min_m
  std::array<double, 3> box_m;  // box sides x, y, z [m], size_factor applied, each >= 2 d_max_m
  std::uint64_t seed;           // random seed of the generator
  double density_kg_m3;         // grain density [kg/m^3]
  // Generation numerics (not physics; defaults suit the paper's samples).
  double relax_tolerance;  // relative overlap tolerance ending relaxation, in (0, 1)
  int relax_max_steps;     // relaxation step limit, >= 1
};

}  // namespace dem::packing
