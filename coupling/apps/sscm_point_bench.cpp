// sscm-point-bench: what the FMI 2.0 packaging costs a Newton master per material-point call.
// The same law runs two ways through the MaterialPoint interface (coupling/material_point.hpp):
// in process (coupling/points/in_process.hpp) and as an FMU through the importer
// (coupling/points/fmu_point.hpp: fmi2SetFMUstate, fmi2SetReal, fmi2DoStep, fmi2Get* per trial,
// fmi2GetFMUstate per commit). Two timings per case, each the median over --repetitions of the
// mean over --trials calls, the repetitions of the two paths interleaved:
//   trial      a Newton iteration: trial(eps_k, dt) from one committed state, every eps_k
//              different (so the memo never answers)
//   load step  trial(eps_k, dt) then commit(eps_k, dt): one accepted step of a column
// With --rve also the DEM sample (the small sample of the tests: 21.5 %, size_factor 0.3, ~150
// grains, in situ 10 / 6 MPa; consolidated once, then from the consolidation cache).
// Not a test: numbers depend on the machine; the CPU model is printed with them.
//
//   build/bin/sscm-point-bench [--trials N] [--repetitions R] [--rve] [--fmu-dir build/fmu]
//   build/bin/sscm-point-bench --overhead 1.0 [--overhead-steps 20]   (the DEM point's trial overhead)
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "coupling/points/factory.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"

namespace {

namespace fs = std::filesystem;
using sscm::coupling::MaterialPoint;
using sscm::coupling::PointFactory;
using sscm::coupling::PointKind;
using sscm::coupling::PointSpec;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0)
      if (const auto colon = line.find(':'); colon != std::string::npos) {
        const auto start = line.find_first_not_of(' ', colon + 1);
        return start == std::string::npos ? std::string() : line.substr(start);
      }
  return "unknown (no \"model name\" in /proc/cpuinfo)";
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Case {
  std::string law, path;
  PointSpec spec;
  double dt_s;       // step duration (RTiCM creeps; the others ignore it)
  double eps_scale;  // strains eps_k = eps_scale (1 + k / n), all different
  int trials;        // calls per repetition
};

struct Timing {
  double trial_s, step_s;
};

// One path of one law under measurement. Every call of its point has its own strain
// (eps_scale (1 + j / calls), j counting all its calls, warm-up included), so no trial is
// answered from the memo; trials_computed() checks that.
class Measured {
 public:
  Measured(PointFactory& factory, const Case& c, int repetitions)
      : factory_(factory),
        c_(c),
        calls_(static_cast<double>(c.trials) * (repetitions + 1)),
        point_(factory.make(c.spec)) {
    trial_batch();  // warm-up: caches, lazy allocations, page faults of the FMU's .so
  }
  // Mean seconds per trial over c.trials trials from the one committed state (never moved).
  double trial_batch() {
    const std::int64_t computed = point_->trials_computed();
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < c_.trials; ++k, ++j_)
      if (!point_->trial(strain(j_), c_.dt_s).ok())
        throw std::runtime_error(c_.law + " (" + c_.path + "): trial refused");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / c_.trials;
    if (point_->trials_computed() - computed != c_.trials)
      throw std::logic_error("the memo answered a timed trial");
    return s;
  }
  // Mean seconds per load step (trial then commit) over c.trials steps of a fresh point.
  double step_batch() {
    auto p = factory_.make(c_.spec);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < c_.trials; ++k) {
      const double eps = strain(k);
      if (!p->trial(eps, c_.dt_s).ok()) throw std::runtime_error(c_.law + " (" + c_.path + "): step refused");
      p->commit(eps, c_.dt_s);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / c_.trials;
    if (p->trials_computed() != c_.trials) throw std::logic_error("a commit ran its trial again");
    return s;
  }

 private:
  double strain(int j) const { return c_.eps_scale * (1.0 + j / calls_); }
  PointFactory& factory_;
  const Case& c_;
  double calls_;
  std::unique_ptr<MaterialPoint> point_;
  int j_ = 0;
};

// The two paths of one law, their repetitions interleaved (in process, FMU, in process, ...) so
// that a change of machine load between them shows in both; medians over the repetitions.
std::pair<Timing, Timing> measure(PointFactory& factory, const Case& in_process, const Case& fmu,
                                  int repetitions) {
  Measured a(factory, in_process, repetitions), b(factory, fmu, repetitions);
  std::vector<double> trial_a, trial_b, step_a, step_b;
  for (int r = 0; r < repetitions; ++r) {
    trial_a.push_back(a.trial_batch());
    trial_b.push_back(b.trial_batch());
  }
  for (int r = 0; r < repetitions; ++r) {
    step_a.push_back(a.step_batch());
    step_b.push_back(b.step_batch());
  }
  return {{median(trial_a), median(step_a)}, {median(trial_b), median(step_b)}};
}

std::string microseconds(double s) { return fmt::format("{:.3f}", s * 1e6); }

double seconds_of(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// --overhead: what a trial of the in-process DEM point costs besides its DEM steps, along a
// column-like path (each step: a trial past the target, the trial at it, the commit). The first
// trial after a commit runs on the live sample; the second first copies the committed sample back
// (the rollback), and the commit copies the live one forward: a copy per trial. The checkpoint
// (the committed state's bytes, for the column's checkpoint file) is timed and sized every step:
// its size stays constant when the point keeps no history that grows.
int overhead(PointFactory& factory, double size, int steps) {
  PointSpec s;
  s.kind = PointKind::rve;
  s.name = "rve";
  s.in_situ = {.porosity = 0.215, .sigma_v0_MPa = 35.0, .sigma_h0_MPa = 22.0};
  s.rve.size_factor = size;
  s.rve.correlated_material = true;
  s.rve.threads = 1;
  auto point = factory.make(s);
  std::vector<double> trial_s, commit_s, checkpoint_s;
  std::vector<std::size_t> bytes;
  for (int k = 1; k <= steps; ++k) {
    const double eps = 5e-5 * k;
    for (const double e : {eps * (1.0 + 2e-3), eps})
      trial_s.push_back(seconds_of([&] {
        if (!point->trial(e, 1.0).ok()) throw std::runtime_error("overhead: a trial was refused");
      }));
    commit_s.push_back(seconds_of([&] { point->commit(eps, 1.0); }));
    std::vector<std::byte> b;
    checkpoint_s.push_back(seconds_of([&] { b = point->checkpoint(); }));
    bytes.push_back(b.size());
  }
  const double trial = median(trial_s), copy = median(commit_s);
  fmt::print("CPU: {}\n", cpu_model());
  fmt::print("in-process DEM point, size {:g} (21.5 %, 35 / 22 MPa), {} steps of 5e-5, 2 trials each\n", size,
             steps);
  fmt::print("  trial (median)                    {:10.3f} ms\n", trial * 1e3);
  fmt::print(
      "  copy of the sample (commit; the rollback is the same copy) {:10.3f} ms = {:.3f} % of a trial\n",
      copy * 1e3, 100.0 * copy / trial);
  fmt::print(
      "  checkpoint bytes (median)         {:10.3f} ms, {} bytes; first step {} bytes, last {} bytes\n",
      median(checkpoint_s) * 1e3, bytes[bytes.size() / 2], bytes.front(), bytes.back());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sscm-point-bench: per-call cost of a material point in process and through its FMU"};
  int trials = 2000, repetitions = 7, rve_trials = 10;
  bool rve = false;
  fs::path fmu_dir = fs::canonical("/proc/self/exe").parent_path().parent_path() / "fmu";
  app.add_option("--trials", trials, "calls per repetition (continuum laws)")->check(CLI::PositiveNumber);
  app.add_option("--repetitions", repetitions, "repetitions; the median is reported")
      ->check(CLI::PositiveNumber);
  app.add_flag("--rve", rve, "also the small DEM sample (size_factor 0.3, in situ 10 / 6 MPa)");
  app.add_option("--rve-trials", rve_trials, "calls per repetition for the RVE")->check(CLI::PositiveNumber);
  app.add_option("--fmu-dir", fmu_dir, "folder with sscm_linear.fmu, sscm_rticm.fmu, sscm_rve.fmu");
  double overhead_size = 0.0;
  int overhead_steps = 20;
  app.add_option("--overhead", overhead_size,
                 "only the DEM point's trial overhead (rollback copy, checkpoint bytes) at this size_factor")
      ->check(CLI::PositiveNumber);
  app.add_option("--overhead-steps", overhead_steps, "steps of the --overhead path")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (overhead_size > 0.0) {
    PointFactory factory;
    try {
      return overhead(factory, overhead_size, overhead_steps);
    } catch (const std::exception& e) {
      std::cerr << "sscm-point-bench: " << e.what() << "\n";
      return 1;
    }
  }

  const sscm::coupling::SurrogateInSitu in_situ;  // 0.215, 35 / 22 MPa, nu = 0.2: the FMUs' defaults
  std::vector<Case> cases;
  {
    PointSpec s;
    s.kind = PointKind::linear;
    s.name = "linear";
    s.in_situ = in_situ;
    s.C_m_per_MPa = 1e-4;
    cases.push_back({"linear", "in process", s, 1.0, 1e-3, trials});
    s.kind = PointKind::fmu;
    s.fmu_path = fmu_dir / "sscm_linear.fmu";
    s.fmu_parameters = {{"C_m_per_MPa", 1e-4}, {"poisson_ratio", in_situ.poisson_ratio}};
    cases.push_back({"linear", "FMU", s, 1.0, 1e-3, trials});
  }
  {
    PointSpec s;
    s.kind = PointKind::rticm;
    s.name = "rticm";
    s.in_situ = in_situ;
    s.C_m_per_MPa = 1e-4;
    cases.push_back({"RTiCM", "in process", s, sscm::rticm::seconds_per_year, 1e-4, trials});
    s.kind = PointKind::fmu;
    s.fmu_path = fmu_dir / "sscm_rticm.fmu";
    s.fmu_parameters = {{"C_m_per_MPa", 1e-4}, {"poisson_ratio", in_situ.poisson_ratio}};
    cases.push_back({"RTiCM", "FMU", s, sscm::rticm::seconds_per_year, 1e-4, trials});
  }
  if (rve) {
    PointSpec s;
    s.kind = PointKind::rve;
    s.name = "rve";
    s.in_situ = {.porosity = 0.215, .sigma_v0_MPa = 10.0, .sigma_h0_MPa = 6.0};
    s.rve.size_factor = 0.3;
    s.rve.threads = 1;
    cases.push_back({"RVE (0.3x)", "in process", s, 1.0, 1e-4, rve_trials});
    s.kind = PointKind::fmu;
    s.fmu_path = fmu_dir / "sscm_rve.fmu";
    s.fmu_parameters = {{"size_factor", 0.3}, {"threads", 1}};
    cases.push_back({"RVE (0.3x)", "FMU", s, 1.0, 1e-4, rve_trials});
  }

  fmt::print("CPU: {}\n", cpu_model());
  fmt::print("median of {} repetitions; {} calls each ({} for the RVE); times in microseconds per call\n\n",
             repetitions, trials, rve_trials);
  fmt::print("{:<12} {:<11} {:>14} {:>14} {:>16} {:>16}\n", "law", "path", "trial (us)", "load step (us)",
             "FMU extra/trial", "FMU extra/step");
  PointFactory factory;
  try {
    for (std::size_t i = 0; i + 1 < cases.size(); i += 2) {  // pairs: in process, FMU
      const auto [in_process, fmu] = measure(factory, cases[i], cases[i + 1], repetitions);
      fmt::print("{:<12} {:<11} {:>14} {:>14}\n", cases[i].law, cases[i].path,
                 microseconds(in_process.trial_s), microseconds(in_process.step_s));
      fmt::print("{:<12} {:<11} {:>14} {:>14} {:>16} {:>16}\n", cases[i + 1].law, cases[i + 1].path,
                 microseconds(fmu.trial_s), microseconds(fmu.step_s),
                 fmt::format("{} (x{:.2f})", microseconds(fmu.trial_s - in_process.trial_s),
                             fmu.trial_s / in_process.trial_s),
                 fmt::format("{} (x{:.2f})", microseconds(fmu.step_s - in_process.step_s),
                             fmu.step_s / in_process.step_s));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::cerr << "sscm-point-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
