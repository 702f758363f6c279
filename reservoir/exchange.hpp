// MPI distribution of the column's material points. Each class's point lives on one rank
// (PointClass::rank, spread by cost in reservoir/column.hpp); what the other ranks need of it is
// packed into plain doubles and summed over the ranks in one MPI_Allreduce. Each class is filled
// by its owner only and the others contribute zeros, so the sum is exact and every rank holds
// the same numbers whatever the rank count. Also here: the reason of a refused class, sent from
// its owner; the points' checkpoint bytes, sent to rank 0; run-wide counts; and the agreement of
// the ranks on an error only some of them met (a write on rank 0, a damaged blob of one rank's
// point), so that every rank stops with the same line instead of the others waiting forever.
#pragma once
#include <mpi.h>

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "coupling/material_point.hpp"
#include "coupling/points/point_set.hpp"
#include "reservoir/column.hpp"

namespace sscm::reservoir {

/// The responses of every class at one batch of trials, the same on every rank.
struct ClassResponses {
  enum Field : int {
    sigma_v,         // effective vertical stress (Pa)
    sigma_h,         // effective horizontal stress (Pa)
    tangent,         // d sigma_v / d eps of the trial (Pa)
    tangent_exact,   // 1: exact derivative, 0: a secant
    porosity,        // (fraction)
    eps_vol,         // volumetric strain (1)
    refusal_code,    // coupling::Refusal as a number
    has_dem,         // 1: a DEM point (the fields below are set)
    broken_grains,   // cumulative
    contacts,        // carrying force
    unbalanced,      // unbalanced-force ratio (1)
    inertial,        // inertial number (1)
    particle_steps,  // cumulative cost
    field_count
  };
  std::vector<double> data;                             // classes x field_count
  coupling::Refusal refusal = coupling::Refusal::none;  // the strongest refusal of any class
  int refused_class = -1;                               // the class that gave it (-1: none)
  std::string reason;  // "<point name>: <why>" of this rank's first refused point (owner ranks only)

  double at(std::size_t k, Field f) const { return data[k * field_count + f]; }
};

/// Packs this rank's trials (`trials[m]` of class `local_classes[m]`) and sums them over `comm`;
/// a material failure anywhere outranks a cut request. Collective.
ClassResponses exchange_trials(std::span<const coupling::Trial> trials, const std::vector<int>& local_classes,
                               const std::vector<PointClass>& classes, MPI_Comm comm);

/// The committed responses of every class (vertical and horizontal stress, tangent; Pa). Collective.
struct CommittedResponses {
  std::vector<double> sigma_v_Pa, sigma_h_Pa, tangent_Pa;
};
CommittedResponses exchange_committed(const coupling::PointSet& points, const std::vector<int>& local_classes,
                                      std::size_t class_count, MPI_Comm comm);

/// The reason of the refused class, from its owner rank to every rank. Collective.
std::string broadcast_reason(const ClassResponses& r, const std::vector<PointClass>& classes, MPI_Comm comm);

/// Every point's checkpoint bytes, by class, on rank 0 (empty elsewhere). Collective.
std::vector<std::vector<std::byte>> gather_point_bytes(const coupling::PointSet& points,
                                                       const std::vector<int>& local_classes,
                                                       const std::vector<PointClass>& classes, MPI_Comm comm);

/// Trials computed by this rank's points, summed over the ranks. Collective.
long total_trials(const coupling::PointSet& points, MPI_Comm comm);
/// value(m) of this rank's m-th point, by class, on every rank (each class lives on one rank).
/// Collective.
std::vector<double> by_class(const std::vector<int>& local_classes, std::size_t class_count,
                             const std::function<double(std::size_t)>& value, MPI_Comm comm);
/// `value` of every rank, in rank order, on every rank. Collective.
std::vector<double> of_every_rank(double value, MPI_Comm comm);
/// `value` reduced by MPI_MAX over the ranks. Collective.
double max_over_ranks(double value, MPI_Comm comm);
/// Runs `body` on this rank, then agrees with the other ranks on how it ended: when it threw a
/// std::exception on any rank, every rank throws std::runtime_error with the message of the
/// lowest rank that failed. Collective.
void run_on_every_rank(const std::function<void()>& body, MPI_Comm comm);
/// Ranks of `comm` that share this rank's node (a shared-memory split). Collective.
int ranks_on_node(MPI_Comm comm);

}  // namespace sscm::reservoir
