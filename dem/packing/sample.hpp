// From a validated case file to a packing, and the statistics the paper reports for its
// digital samples (section 3.1, Fig. 3): particle and contact counts, coordination number,
// porosity, and the largest contact force after the reference gaps are set (zero: the sample
// starts force-free).
#pragma once
#include <cstdint>

#include "dem/packing/generator.hpp"
#include "dem/packing/sample_spec.hpp"

namespace dem::packing {

PackingSpec packing_spec(const SampleSpec& spec);

struct SampleStats {
  std::int64_t particles = 0;
  std::int64_t contacts = 0;             // particle pairs overlapping at generation
  std::int64_t wall_contacts = 0;        // sphere-wall overlaps at generation
  double coordination = 0.0;             // 2 contacts / particles
  double coordination_with_walls = 0.0;  // (2 contacts + wall contacts) / particles
  double porosity = 0.0;                 // 1 - sum V_sphere / V_box
  double mean_overlap_rel = 0.0;         // mean pair overlap / (r_i + r_j)
  double max_overlap_rel = 0.0;
  double d_min_m = 0.0, d_max_m = 0.0;
  double max_contact_force_N = 0.0;  // after the reference gaps cancel the overlaps
};

/// Statistics of a generated packing; the force check builds a linear-spring engine on it,
/// sets the reference gaps and reports the largest contact force (0 to round-off).
SampleStats sample_stats(const Packing& pk);

}  // namespace dem::packing
