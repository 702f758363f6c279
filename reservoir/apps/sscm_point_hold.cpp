// sscm-point-hold: what moves inside one DEM material point of a column (cases/study/point/).
// Restores the point of porosity class K from a column checkpoint (the case file and --set list
// of the run that wrote it), applies an axial strain increment --deps with the lateral strains
// held, and every --every time steps prints the wall stresses, the unbalanced-force ratio, the
// kinetic energy, how many loaded pair contacts sit at the Coulomb cap (|F_t| >= 0.999 mu F_n), and how many
// compacted their clay film (dT grew) or raised F_max since the last line with the summed dT growth; then the
// status and the time steps the increment took (at most --steps). With --fresh N it
// consolidates the class's sample afresh and takes N increments of --deps, one line each.
//   sscm-point-hold CASE.toml CHECKPOINT.h5 --class K --deps 2e-5 [--steps 150000] [--every 2000]
//       [--set KEY=VALUE ...] [--fresh N]
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <exception>
#include <memory>
#include <stdexcept>
#include <vector>

#include "coupling/points/factory.hpp"
#include "coupling/points/in_process.hpp"
#include "dem/io/h5.hpp"
#include "reservoir/column.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/schedule.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"sscm-point-hold: one DEM point of a column checkpoint, stepped and watched"};
  std::string case_path, ckpt;
  int klass = 0;
  double deps = 2e-5;
  long max_steps = 150000, every = 2000;
  int fresh = 0;
  std::vector<double> chain;
  std::vector<std::string> sets;
  app.add_option("case", case_path, "the column case file of the run")->required()->check(CLI::ExistingFile);
  app.add_option("checkpoint", ckpt, "its checkpoint.h5 (required unless --fresh)");
  app.add_option("--class", klass, "porosity class (0-based, as /points/NNNNNN of the checkpoint)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--deps", deps, "axial strain increment, shortening positive")
      ->check(CLI::Range(-0.05, 0.05));
  app.add_option("--steps", max_steps, "at most this many time steps per increment")
      ->check(CLI::PositiveNumber);
  app.add_option("--every", every, "time steps between printed lines")->check(CLI::PositiveNumber);
  app.add_option("--set", sets, "the --set list of the run (KEY=VALUE)");
  app.add_option("--fresh", fresh,
                 "consolidate the class's sample afresh and take this many steps of --deps");
  app.add_option("--chain", chain,
                 "from the checkpoint, these axial strain increments one after another, each to the step's "
                 "equilibrium (as the column's trials): D1,D2,...")
      ->delimiter(',')
      ->check(CLI::Range(-0.05, 0.05));
  CLI11_PARSE(app, argc, argv);
  if (!chain.empty() && fresh > 0) {
    fmt::print(stderr, "sscm-point-hold: --chain and --fresh exclude each other\n");
    return 2;
  }

  using namespace sscm;
  auto c = reservoir::read_column_case(case_path, sets);
  const auto history = reservoir::PressureHistory::read(c.history_path);
  auto g = reservoir::build_column(c, history);
  auto classes = reservoir::group_cells(c, g, 2);
  if (klass >= static_cast<int>(classes.size())) {
    fmt::print(stderr, "sscm-point-hold: --class {} out of range: the case has {} classes (0-{})\n", klass,
               classes.size(), classes.size() - 1);
    return 2;
  }
  coupling::PointFactory factory;
  std::unique_ptr<coupling::MaterialPoint> mp;
  if (fresh > 0) {
    mp = factory.make(classes.at(klass).spec);
  } else {
    if (ckpt.empty()) throw std::runtime_error("a CHECKPOINT.h5 is required unless --fresh N is given");
    const auto f = dem::io::H5File::open_read(ckpt);
    mp = factory.restore(classes.at(klass).spec, f.read_bytes(fmt::format("/points/{:06d}", klass)));
  }
  auto* rp = dynamic_cast<rve_fmu::RvePoint*>(mp.get());
  if (!rp) {
    fmt::print(stderr,
               "sscm-point-hold: class {} is not an in-process DEM point (material.kind must be rve)\n",
               klass);
    return 2;
  }
  dem::rve::Rve& rve = rp->rve_for_study();
  const auto& e = rve.engine();
  const double mu = e.particle_params().mu;
  fmt::print("class {} porosity {:.4f}, {} grains, dt {:.3e} s\n", klass, classes[klass].sample_porosity,
             e.particles().position.size(), e.time_step());

  // One increment: the lateral strains held where they are, the axial one moved by deps.
  const auto increment_from = [&](const dem::rve::RveState& a) {
    dem::rve::TargetStage t;
    for (int k = 0; k < 2; ++k) t.axis[k] = {dem::rve::AxisTarget::Kind::strain, a.strain[k]};
    t.axis[2] = {dem::rve::AxisTarget::Kind::strain, a.strain[2] + deps};
    return t;
  };

  if (fresh > 0) {
    fmt::print("{:>4} {:>8} {:>4} {:>12} {:>12} {:>9} {:>9}\n", "step", "tsteps", "eq", "szz_kPa", "dszz_kPa",
               "ub", "sd_kPa");
    double szz_prev = rve.state().stress[2];
    for (int n = 1; n <= fresh; ++n) {
      const dem::rve::RveState a = rve.state();
      const dem::rve::TargetStage t = increment_from(a);
      bool cut = false;
      std::vector<double> tail;
      const auto st = rve.drive(t, "fresh step", [&](const dem::rve::RveState& s) {
        if (s.steps - a.steps > max_steps - 20000) tail.push_back(s.stress[2]);
        cut = s.steps - a.steps >= max_steps;
        return cut;
      });
      const dem::rve::RveState b = rve.state();
      double m = 0, v = 0;
      for (double x : tail) m += x / tail.size();
      for (double x : tail) v += (x - m) * (x - m) / tail.size();
      fmt::print("{:>4} {:>8} {:>4} {:>12.3f} {:>12.3f} {:>9.2e} {:>9.4f} {}\n", n, b.steps - a.steps,
                 cut ? "no" : "yes", b.stress[2] * 1e-3, (b.stress[2] - szz_prev) * 1e-3,
                 b.unbalanced_force_ratio, std::sqrt(v) * 1e-3, dem::rve::to_string(st));
      std::fflush(stdout);
      szz_prev = b.stress[2];
    }
    return 0;
  }
  if (!chain.empty()) {
    // The column's view of a sequence of steps: each increment from the state the previous one
    // left, driven to the step's equilibrium; the stress change per step and per unit strain.
    fmt::print("{:>4} {:>11} {:>8} {:>12} {:>12} {:>12} {:>9} {}\n", "step", "deps", "tsteps", "szz_kPa",
               "dszz_kPa", "dszz/deps_GPa", "ub", "status");
    for (std::size_t n = 0; n < chain.size(); ++n) {
      deps = chain[n];
      const dem::rve::RveState a = rve.state();
      const auto st = rve.drive(increment_from(a), "chain step",
                                [&](const dem::rve::RveState& s) { return s.steps - a.steps >= max_steps; });
      const dem::rve::RveState b = rve.state();
      const double ds = b.stress[2] - a.stress[2], de = b.strain[2] - a.strain[2];
      fmt::print("{:>4} {:>11.4e} {:>8} {:>12.3f} {:>12.3f} {:>12.5f} {:>9.2e} {}\n", n + 1, de,
                 b.steps - a.steps, b.stress[2] * 1e-3, ds * 1e-3, de != 0.0 ? ds / de * 1e-9 : 0.0,
                 b.unbalanced_force_ratio, dem::rve::to_string(st));
      std::fflush(stdout);
    }
    return 0;
  }
  const dem::rve::RveState s0 = rve.state();
  const dem::rve::TargetStage t = increment_from(s0);

  std::vector<double> dT_prev, fmax_prev;
  std::vector<std::pair<int, int>> keys_prev;
  auto snapshot = [&](std::vector<std::pair<int, int>>& keys, std::vector<double>& dT,
                      std::vector<double>& fm) {
    keys.clear(), dT.clear(), fm.clear();
    for (const auto& cc : e.contacts()) {
      keys.emplace_back(cc.i, cc.j);
      dT.push_back(cc.history.clay_thickness_change);
      fm.push_back(cc.history.max_normal_force);
    }
  };
  snapshot(keys_prev, dT_prev, fmax_prev);
  long last = s0.steps;
  fmt::print("{:>8} {:>12} {:>12} {:>12} {:>9} {:>9} {:>7} {:>7} {:>7} {:>11} {:>7}\n", "steps", "sxx_kPa",
             "syy_kPa", "szz_kPa", "ub", "I", "KE_nJ", "capped", "dTgrow", "sum_ddT_nm", "Fmax+");
  auto stop = [&](const dem::rve::RveState& s) {
    if (s.steps - last < every && s.steps - s0.steps < max_steps) return false;
    last = s.steps;
    const auto& P = e.particles();
    long sliding = 0, loaded = 0, grow = 0, fup = 0;
    double sum_ddT = 0.0;
    std::size_t a = 0;
    std::vector<std::pair<int, int>> keys;
    std::vector<double> dT, fm;
    snapshot(keys, dT, fm);
    for (std::size_t b = 0; b < keys.size(); ++b) {
      const auto& cc = e.contacts()[b];
      if (cc.closed) {
        // The unit normal from j to i: the stored force on i is F_n n + F_t with F_n >= 0.
        dem::Vec3 n = P.position[cc.i] - P.position[cc.j];
        n = n * (1.0 / dem::norm(n));
        const double fn = dem::dot(cc.force, n);
        const dem::Vec3 ft = cc.force - n * fn;
        if (fn > 0.0) ++loaded;
        if (fn > 0.0 && dem::norm(ft) >= 0.999 * mu * fn) ++sliding;
      }
      while (a < keys_prev.size() && keys_prev[a] < keys[b]) ++a;
      if (a < keys_prev.size() && keys_prev[a] == keys[b]) {
        if (dT[b] > dT_prev[a]) ++grow, sum_ddT += dT[b] - dT_prev[a];
        if (fm[b] > fmax_prev[a]) ++fup;
      }
    }
    keys_prev = keys, dT_prev = dT, fmax_prev = fm;
    fmt::print(
        "{:>8} {:>12.3f} {:>12.3f} {:>12.3f} {:>9.2e} {:>9.2e} {:>7.3f} {:>7} {:>7} {:>11.4f} {:>7}  ({} "
        "loaded pair contacts)\n",
        s.steps - s0.steps, s.stress[0] * 1e-3, s.stress[1] * 1e-3, s.stress[2] * 1e-3,
        s.unbalanced_force_ratio, s.inertial_number, e.kinetic_energy() * 1e9, sliding, grow, sum_ddT * 1e9,
        fup, loaded);
    std::fflush(stdout);
    return s.steps - s0.steps >= max_steps;
  };
  const auto st = rve.drive(t, "hold", stop);
  const dem::rve::RveState s1 = rve.state();
  fmt::print("status {} after {} steps: szz {:.3f} kPa, ub {:.2e}\n", dem::rve::to_string(st),
             s1.steps - s0.steps, s1.stress[2] * 1e-3, s1.unbalanced_force_ratio);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "sscm-point-hold: {}\n", e.what());
    return 1;
  }
}
