// The contact microstate of an RVE, summarised: over the touching grain pairs, the deciles of
// F_max / F_n (how far below the largest force it carried a contact sits: 1 on the loading curve,
// above 1 reloading elastically), of dT / T_c (the clay film's compaction, eq. 3-4 of Mehranpour
// et al. 2021) and of crack length / indented grain radius (eq. 6; 1 breaks the grain); the share
// of contacts reloading (F_n < 0.99 F_max); and the broken grains with the deciles of their
// distance to the nearest wall, in mean grain diameters, beside the same deciles of every grain
// present (where grains would break if failure did not care for the walls). What a study of two controls
// compares (cases/study/point/affine_microstate.py); the lab runner's results.h5 holds the contacts
// themselves (/final_contacts, output.hpp).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/rve/rve.hpp"

namespace dem::rve {

/// One touching grain pair of the RVE's current state.
struct ContactState {
  std::int64_t id_i = 0, id_j = 0;     // the grains' stable ids
  double normal_force = 0.0;           // N, compressive positive (on i, along the centres from j to i)
  double max_normal_force = 0.0;       // N, the largest it has carried (SscmHistory)
  double clay_thickness_change = 0.0;  // m, the film's compaction dT
  double crack_length = 0.0;           // m, eq. 6 at the largest force
  double indented_radius = 0.0;        // m, of the grain the crack grows in
  Vec3 contact_point;                  // m, the middle of the overlap lens
};

/// The touching grain pairs of `rve`, in contact order (results.h5 /final_contacts writes them;
/// microstate summarises them).
std::vector<ContactState> contact_states(const Rve& rve);

struct Microstate {
  static constexpr int kDeciles = 9;  // 10, 20, ..., 90 %
  std::int64_t contacts = 0;          // touching grain pairs (loaded ones for F_max / F_n)
  std::array<double, kDeciles> fmax_over_fn{}, thickness_change_over_T_c{}, crack_over_radius{};
  double reloading_share = 0.0;  // of the touching pairs, those with F_n < 0.99 F_max
  std::int64_t broken_grains = 0;
  std::array<double, kDeciles> broken_wall_distance{};  // in mean grain diameters (NaN: none broken)
  std::array<double, kDeciles> grain_wall_distance{};   // of every grain present, the same measure
};

/// The summary of `rve`'s current state.
Microstate microstate(const Rve& rve);

/// One line: "microstate: contacts N, reloading S, fmax_over_fn d10..d90, ..." with every decile,
/// space-separated (what a study reads back from a log).
std::string to_line(const Microstate& m);

}  // namespace dem::rve
