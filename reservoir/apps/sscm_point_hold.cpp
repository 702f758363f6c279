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
#include <string>
#include <utility>
#include <vector>

#include "coupling/points/factory.hpp"
#include "coupling/points/in_process.hpp"
#include "dem/io/h5.hpp"
#include "reservoir/column.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/content_hash.hpp"
#include "reservoir/schedule.hpp"

namespace {

using namespace sscm;

struct Options {
  std::string case_path, checkpoint;
  int point_class = 0;
  double deps = 2e-5;
  long max_steps = 150000, every = 2000;
  int fresh = 0;
  std::vector<double> chain;
  std::vector<std::string> sets;
};

// One increment: the lateral strains held where they are, the axial one moved by deps.
dem::rve::TargetStage increment_from(const dem::rve::RveState& a, double deps) {
  dem::rve::TargetStage t;
  for (int k = 0; k < 2; ++k) t.axis[k] = {dem::rve::AxisTarget::Kind::strain, a.strain[k]};
  t.axis[2] = {dem::rve::AxisTarget::Kind::strain, a.strain[2] + deps};
  return t;
}

// --fresh N: N increments of deps from a freshly consolidated sample, one line each, with the
// scatter of the axial stress over the last 20000 time steps of each.
void fresh_increments(dem::rve::Rve& rve, const Options& o) {
  fmt::print("{:>4} {:>8} {:>4} {:>12} {:>12} {:>9} {:>9}\n", "step", "tsteps", "eq", "szz_kPa", "dszz_kPa",
             "ub", "sd_kPa");
  double szz_prev = rve.state().stress[2];
  for (int n = 1; n <= o.fresh; ++n) {
    const dem::rve::RveState a = rve.state();
    bool cut = false;
    std::vector<double> tail;
    const auto st = rve.drive(increment_from(a, o.deps), "fresh step", [&](const dem::rve::RveState& s) {
      if (s.steps - a.steps > o.max_steps - 20000) tail.push_back(s.stress[2]);
      cut = s.steps - a.steps >= o.max_steps;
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
}

// --chain: the column's view of a sequence of steps: each increment from the state the previous
// one left, driven to the step's equilibrium; the stress change per step and per unit strain.
void chain_increments(dem::rve::Rve& rve, const Options& o) {
  fmt::print("{:>4} {:>11} {:>8} {:>12} {:>12} {:>12} {:>9} {}\n", "step", "deps", "tsteps", "szz_kPa",
             "dszz_kPa", "dszz/deps_GPa", "ub", "status");
  for (std::size_t n = 0; n < o.chain.size(); ++n) {
    const dem::rve::RveState a = rve.state();
    const auto st = rve.drive(increment_from(a, o.chain[n]), "chain step",
                              [&](const dem::rve::RveState& s) { return s.steps - a.steps >= o.max_steps; });
    const dem::rve::RveState b = rve.state();
    const double ds = b.stress[2] - a.stress[2], de = b.strain[2] - a.strain[2];
    fmt::print("{:>4} {:>11.4e} {:>8} {:>12.3f} {:>12.3f} {:>12.5f} {:>9.2e} {}\n", n + 1, de,
               b.steps - a.steps, b.stress[2] * 1e-3, ds * 1e-3, de != 0.0 ? ds / de * 1e-9 : 0.0,
               b.unbalanced_force_ratio, dem::rve::to_string(st));
    std::fflush(stdout);
  }
}

// The contacts' clay-film and F_max history between two printed lines.
struct ContactWatch {
  std::vector<std::pair<int, int>> keys;
  std::vector<double> dT, fmax;

  template <class Engine>
  static ContactWatch of(const Engine& e) {
    ContactWatch w;
    for (const auto& cc : e.contacts()) {
      w.keys.emplace_back(cc.i, cc.j);
      w.dT.push_back(cc.history.clay_thickness_change);
      w.fmax.push_back(cc.history.max_normal_force);
    }
    return w;
  }
};

// One printed line of the hold: the stresses, the loaded pair contacts and those at the Coulomb
// cap, and the contacts whose clay film compacted or whose F_max rose since `before`.
template <class Engine>
void print_hold_line(const Engine& e, const dem::rve::RveState& s, long steps, double mu,
                     const ContactWatch& before, const ContactWatch& now) {
  const auto& P = e.particles();
  long sliding = 0, loaded = 0, grow = 0, fup = 0;
  double sum_ddT = 0.0;
  std::size_t a = 0;
  for (std::size_t b = 0; b < now.keys.size(); ++b) {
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
    while (a < before.keys.size() && before.keys[a] < now.keys[b]) ++a;
    if (a < before.keys.size() && before.keys[a] == now.keys[b]) {
      if (now.dT[b] > before.dT[a]) ++grow, sum_ddT += now.dT[b] - before.dT[a];
      if (now.fmax[b] > before.fmax[a]) ++fup;
    }
  }
  fmt::print(
      "{:>8} {:>12.3f} {:>12.3f} {:>12.3f} {:>9.2e} {:>9.2e} {:>7.3f} {:>7} {:>7} {:>11.4f} {:>7}  ({} "
      "loaded pair contacts)\n",
      steps, s.stress[0] * 1e-3, s.stress[1] * 1e-3, s.stress[2] * 1e-3, s.unbalanced_force_ratio,
      s.inertial_number, e.kinetic_energy() * 1e9, sliding, grow, sum_ddT * 1e9, fup, loaded);
  std::fflush(stdout);
}

// One increment of deps from the checkpoint's state, watched every `every` time steps.
void hold(dem::rve::Rve& rve, const Options& o) {
  const auto& e = rve.engine();
  const double mu = e.particle_params().mu;
  const dem::rve::RveState s0 = rve.state();
  ContactWatch before = ContactWatch::of(e);
  long last = s0.steps;
  fmt::print("{:>8} {:>12} {:>12} {:>12} {:>9} {:>9} {:>7} {:>7} {:>7} {:>11} {:>7}\n", "steps", "sxx_kPa",
             "syy_kPa", "szz_kPa", "ub", "I", "KE_nJ", "capped", "dTgrow", "sum_ddT_nm", "Fmax+");
  auto stop = [&](const dem::rve::RveState& s) {
    if (s.steps - last < o.every && s.steps - s0.steps < o.max_steps) return false;
    last = s.steps;
    ContactWatch now = ContactWatch::of(e);
    print_hold_line(e, s, s.steps - s0.steps, mu, before, now);
    before = std::move(now);
    return s.steps - s0.steps >= o.max_steps;
  };
  const auto st = rve.drive(increment_from(s0, o.deps), "hold", stop);
  const dem::rve::RveState s1 = rve.state();
  fmt::print("status {} after {} steps: szz {:.3f} kPa, ub {:.2e}\n", dem::rve::to_string(st),
             s1.steps - s0.steps, s1.stress[2] * 1e-3, s1.unbalanced_force_ratio);
}

// The class's point: consolidated afresh (--fresh) or restored from the checkpoint.
std::unique_ptr<coupling::MaterialPoint> load_point(const Options& o, const reservoir::PointClass& pc) {
  coupling::PointFactory factory;
  if (o.fresh > 0) return factory.make(pc.spec);
  if (o.checkpoint.empty()) throw std::runtime_error("a CHECKPOINT.h5 is required unless --fresh N is given");
  const auto f = dem::io::H5File::open_read(o.checkpoint);
  // The blob checked against its checksum: a damaged one is one line naming the file and dataset.
  return factory.restore(pc.spec,
                         reservoir::read_checked_bytes(f, fmt::format("/points/{:06d}", o.point_class)));
}

void add_options(CLI::App& app, Options& o) {
  app.add_option("case", o.case_path, "the column case file of the run")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("checkpoint", o.checkpoint, "its checkpoint.h5 (required unless --fresh)");
  app.add_option("--class", o.point_class, "porosity class (0-based, as /points/NNNNNN of the checkpoint)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--deps", o.deps, "axial strain increment, shortening positive")
      ->check(CLI::Range(-0.05, 0.05));
  app.add_option("--steps", o.max_steps, "at most this many time steps per increment")
      ->check(CLI::PositiveNumber);
  app.add_option("--every", o.every, "time steps between printed lines")->check(CLI::PositiveNumber);
  app.add_option("--set", o.sets, "the --set list of the run (KEY=VALUE)");
  app.add_option("--fresh", o.fresh,
                 "consolidate the class's sample afresh and take this many steps of --deps");
  app.add_option("--chain", o.chain,
                 "from the checkpoint, these axial strain increments one after another, each to the step's "
                 "equilibrium (as the column's trials): D1,D2,...")
      ->delimiter(',')
      ->check(CLI::Range(-0.05, 0.05));
}

int run(int argc, char** argv) {
  CLI::App app{"sscm-point-hold: one DEM point of a column checkpoint, stepped and watched"};
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  if (!o.chain.empty() && o.fresh > 0) {
    fmt::print(stderr, "sscm-point-hold: --chain and --fresh exclude each other\n");
    return 2;
  }
  auto c = reservoir::read_column_case(o.case_path, o.sets);
  const auto history = reservoir::PressureHistory::read(c.history_path);
  auto g = reservoir::build_column(c, history);
  auto classes = reservoir::group_cells(c, g, 2);
  if (o.point_class >= static_cast<int>(classes.size())) {
    fmt::print(stderr, "sscm-point-hold: --class {} out of range: the case has {} classes (0-{})\n",
               o.point_class, classes.size(), classes.size() - 1);
    return 2;
  }
  const reservoir::PointClass& pc = classes.at(static_cast<std::size_t>(o.point_class));
  std::unique_ptr<coupling::MaterialPoint> mp = load_point(o, pc);
  auto* rp = dynamic_cast<rve_fmu::RvePoint*>(mp.get());
  if (!rp) {
    fmt::print(stderr,
               "sscm-point-hold: class {} is not an in-process DEM point (material.kind must be rve)\n",
               o.point_class);
    return 2;
  }
  dem::rve::Rve& rve = rp->rve_for_study();
  fmt::print("class {} porosity {:.4f}, {} grains, dt {:.3e} s\n", o.point_class, pc.sample_porosity,
             rve.engine().particles().position.size(), rve.engine().time_step());
  if (o.fresh > 0)
    fresh_increments(rve, o);
  else if (!o.chain.empty())
    chain_increments(rve, o);
  else
    hold(rve, o);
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
