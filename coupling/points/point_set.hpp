// The material points one MPI rank owns, and their trials run concurrently on threads.
//
// Points are added one at a time (an RVE's consolidation cache is serial HDF5, and its creation
// logs), then every batch of trials or commits runs over them on up to `threads` threads, one
// point per thread at a time, results in the order the points were added. A point is never
// touched by two threads at once. Threads do not change any answer: each point's trial depends
// only on its own committed state and arguments.
//
// The threads take the points from a shared queue, the costliest first (longest processing time
// first), so that no thread is left with a long point when the others are done: add_made by the
// costs it is given, then by each point's wall time in its trials over the last committed step (a
// point that breaks grains costs several times its neighbours). The order changes no answer,
// only which thread runs a point.
//
// Threads times ranks must not exceed the cores: default_threads() is the cores this process may
// run on over the ranks that share a node (at least 1). An RVE point's own OpenMP threads
// (PointSettings::threads) multiply on top.
#pragma once
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "coupling/material_point.hpp"

namespace sscm::coupling {

/// The CPUs this process may run on: its affinity mask (taskset, a batch system's cpuset, an MPI
/// launcher's binding), not the machine's count, which std::thread::hardware_concurrency gives
/// whatever the mask; that count where the mask cannot be read. At least 1.
int usable_cores();
/// Threads for the points of one rank: `cores` over `ranks_on_node` (ranks on this node), at
/// least 1. With usable_cores(), unbound ranks (each seeing all the node's cores) share them, and
/// ranks a launcher bound to a core each get one thread each, not the node's count on one core.
int default_threads(int cores, int ranks_on_node);

class PointSet {
 public:
  explicit PointSet(int threads = 1);
  /// Adds a point with its expected trial time (any unit; see add_made's cost).
  void add(std::unique_ptr<MaterialPoint> point, double cost = 0.0);
  /// make(i) for i = 0 .. n-1 on the set's threads (an RVE sample's consolidation each), added in
  /// order of i. When any throws, the others finish, nothing is added, and the exception of the
  /// lowest i is rethrown. `cost` (empty, or one per point, any unit) orders the work, the
  /// costliest first, and is the points' expected trial time until they have been timed.
  void add_made(std::size_t n, const std::function<std::unique_ptr<MaterialPoint>(std::size_t)>& make,
                std::span<const double> cost = {});
  /// Replaces point i (a restore from a checkpoint).
  void replace(std::size_t i, std::unique_ptr<MaterialPoint> point);
  std::size_t size() const { return points_.size(); }
  MaterialPoint& operator[](std::size_t i) { return *points_.at(i); }
  const MaterialPoint& operator[](std::size_t i) const { return *points_.at(i); }
  int threads() const { return threads_; }

  /// trial(eps[i], dt_s) of every point, in order (copies: the points' memos move on).
  /// An exception thrown by any point is rethrown here after all threads have finished.
  std::vector<Trial> trials(std::span<const double> eps, double dt_s);
  /// f(i, point i) for every point on the set's threads, each point on one thread for the whole
  /// call: a point's own sequence of trials (the decoupled update drives each point to its
  /// target this way, without a batch per iteration). Its wall time counts in
  /// trial_wall_seconds(). The first exception thrown is rethrown after all threads have finished.
  void for_each_point(const std::function<void(std::size_t, MaterialPoint&)>& f);
  /// commit(eps[i], dt_s) of every point.
  void commit(std::span<const double> eps, double dt_s);
  /// Wall-clock seconds spent in trials() since the set was made: all its threads at once, so
  /// with threads less than the sum of the points' own trial seconds.
  double trial_wall_seconds() const { return trial_wall_seconds_; }
  /// Wall-clock seconds add_made spent making point i (an RVE sample's consolidation; 0 for a
  /// point given to add or replace).
  double made_seconds(std::size_t i) const { return made_seconds_.at(i); }
  /// The order in which the threads take the points: by expected time, the longest first (ties
  /// in index order).
  std::vector<std::size_t> work_order() const;

 private:
  // f(i) for every i of `order`, taken in that order by the threads.
  template <class F>
  void for_each_index(const std::vector<std::size_t>& order, F&& f);
  // f(i) over the points in work_order(), each point's wall time added to its step's.
  template <class F>
  void for_each_point_timed(F&& f);
  int threads_;
  std::vector<std::unique_ptr<MaterialPoint>> points_;
  double trial_wall_seconds_ = 0.0;
  std::vector<double> made_seconds_;  // per point
  std::vector<double> expected_;      // per point: its trial seconds in the last committed step, or its cost
  std::vector<double> step_seconds_;  // per point: its trial seconds since the last commit
};

}  // namespace sscm::coupling
