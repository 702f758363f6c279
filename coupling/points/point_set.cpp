#include "coupling/points/point_set.hpp"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>

namespace sscm::coupling {
namespace {

// 0 .. n-1, the largest cost first, ties in index order; index order when `cost` is empty.
std::vector<std::size_t> costliest_first(std::size_t n, std::span<const double> cost) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!cost.empty())
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  return order;
}

}  // namespace

int usable_cores() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (sched_getaffinity(0, sizeof(mask), &mask) == 0) {
    const int n = CPU_COUNT(&mask);
    if (n > 0) return n;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

int default_threads(int cores, int ranks_on_node) { return std::max(1, cores / std::max(1, ranks_on_node)); }

PointSet::PointSet(int threads) : threads_(threads) {
  if (threads < 1)
    throw std::invalid_argument("PointSet: threads must be >= 1; got " + std::to_string(threads));
}

void PointSet::add(std::unique_ptr<MaterialPoint> point, double cost) {
  if (!point) throw std::invalid_argument("PointSet::add: null point");
  points_.push_back(std::move(point));
  made_seconds_.push_back(0.0);
  expected_.push_back(cost);
  step_seconds_.push_back(0.0);
}

std::vector<std::size_t> PointSet::work_order() const { return costliest_first(points_.size(), expected_); }

void PointSet::replace(std::size_t i, std::unique_ptr<MaterialPoint> point) {
  if (!point) throw std::invalid_argument("PointSet::replace: null point");
  points_.at(i) = std::move(point);
}

// f(i) for each i of `order` on plain std::threads over a shared counter into it: no nesting
// questions with the RVE's own OpenMP teams, and a serial loop (no thread at all) when one thread
// is asked for. The first exception thrown is rethrown after every thread has finished.
template <class F>
void PointSet::for_each_index(const std::vector<std::size_t>& order, F&& f) {
  const std::size_t n = order.size();
  const int workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads_), n));
  if (workers <= 1) {
    for (std::size_t i : order) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t q = next++; q < n; q = next++) {
      try {
        f(order[q]);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < workers; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

template <class F>
void PointSet::for_each_point_timed(F&& f) {
  for_each_index(work_order(), [&](std::size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    f(i);
    step_seconds_[i] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
}

void PointSet::add_made(std::size_t n, const std::function<std::unique_ptr<MaterialPoint>(std::size_t)>& make,
                        std::span<const double> cost) {
  if (!cost.empty() && cost.size() != n)
    throw std::invalid_argument("PointSet::add_made: " + std::to_string(cost.size()) + " costs for " +
                                std::to_string(n) + " points");
  std::vector<std::unique_ptr<MaterialPoint>> made(n);
  std::vector<std::exception_ptr> errors(n);  // each point's own, so that the lowest i's is rethrown
  std::vector<double> seconds(n, 0.0);
  for_each_index(costliest_first(n, cost), [&](std::size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      made[i] = make(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
    seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  const std::size_t first = points_.size();
  for (std::size_t i = 0; i < n; ++i) {
    add(std::move(made[i]), cost.empty() ? 0.0 : cost[i]);
    made_seconds_[first + i] = seconds[i];
  }
}

std::vector<Trial> PointSet::trials(std::span<const double> eps, double dt_s) {
  if (eps.size() != points_.size())
    throw std::invalid_argument("PointSet::trials: " + std::to_string(eps.size()) + " strains for " +
                                std::to_string(points_.size()) + " points");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Trial> out(points_.size());
  for_each_point_timed([&](std::size_t i) { out[i] = points_[i]->trial(eps[i], dt_s); });
  trial_wall_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void PointSet::for_each_point(const std::function<void(std::size_t, MaterialPoint&)>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for_each_point_timed([&](std::size_t i) { f(i, *points_[i]); });
  trial_wall_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void PointSet::commit(std::span<const double> eps, double dt_s) {
  if (eps.size() != points_.size())
    throw std::invalid_argument("PointSet::commit: " + std::to_string(eps.size()) + " strains for " +
                                std::to_string(points_.size()) + " points");
  for_each_index(work_order(), [&](std::size_t i) { points_[i]->commit(eps[i], dt_s); });
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (step_seconds_[i] > 0.0) expected_[i] = step_seconds_[i];
    step_seconds_[i] = 0.0;
  }
}

}  // namespace sscm::coupling
