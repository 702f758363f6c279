// sscm-bench: benchmarks that print figures (not timed tests).
//   sscm-bench b1 --packing FILE --steps N --out DIR [--threads T] [--fixed-threads] [--skin-um S]
//                 [--law linear|sscm]
// B1 is defined in cases/bench/b1/README.md; DIR/summary.json and DIR/b1_series.csv are written.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "dem/bench/b1.hpp"
#include "dem/core/packing_io.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/cpu.hpp"
#include "dem/io/json.hpp"
#include "dem/rve/parameters.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

template <class Engine>
int run_b1(Engine engine, std::size_t n, const std::string& law, const std::filesystem::path& packing,
           const std::filesystem::path& out, const dem::bench::B1Settings& s) {
  using namespace dem;
  std::filesystem::create_directories(out);
  std::filesystem::remove(out / "summary.json");  // written last: its presence says "complete"
  // Checked and atomic (dem/io/atomic_file.hpp): a full disk is an error, not a cut series.
  io::AtomicFile csv(out / "b1_series.csv");
  csv.write(fmt::format("# B1 (cases/bench/b1/README.md), law {}, sscm {}, {} spheres, {} thread(s)\n", law,
                        SSCM_VERSION, n, s.threads));
  csv.write(std::string_view("step,time_s,mean_wall_stress_MPa,pp_contacts\n"));
  auto record = [&] {
    char line[160];
    const int length = std::snprintf(
        line, sizeof line, "%lld,%.10e,%.10e,%lld\n", static_cast<long long>(engine.steps()), engine.time(),
        engine.mean_wall_stress() * 1e-6, static_cast<long long>(engine.touching_pairs()));
    csv.write(std::string_view(line, static_cast<std::size_t>(length)));
  };
  record();
  double loop_seconds = 0.0;
  for (std::int64_t done = 0; done < s.steps;) {
    const std::int64_t chunk = std::min(s.output_every, s.steps - done);
    const auto t0 = std::chrono::steady_clock::now();
    engine.run(chunk);
    loop_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    done += chunk;
    record();
  }
  csv.commit();
  const double pss = static_cast<double>(n) * static_cast<double>(s.steps) / loop_seconds;
  io::JsonObject j;
  j.add("benchmark", law == "linear" ? "B1" : "B1-SSCM")
      .add("law", law)
      .add("cpu", dem::io::cpu_model())
      .add("sscm_version", SSCM_VERSION)
      .add("packing", packing.string())
      .add("particles", static_cast<std::int64_t>(n))
      .add("steps", s.steps)
      .add("threads", s.threads)
      .add("adapt_threads", s.adapt_threads)
      .add("steps_on_fewer_threads", engine.governor().steps_below_slices())
      .add("thread_drops", engine.governor().drops())
      .add("skin_m", s.skin)
      .add("box_scale", s.box_scale)
      .add("loop_seconds", loop_seconds)
      .add("particle_steps_per_second", pss)
      .add("mean_wall_stress_MPa", engine.mean_wall_stress() * 1e-6)
      .add("contacts", engine.touching_pairs())
      .add("wall_contacts", engine.touching_wall_contacts())
      .add("neighbour_builds", engine.neighbour_builds());
  j.write(out / "summary.json");
  fmt::print(
      "B1 ({} law): {} spheres, {} steps, {} thread(s): {:.3f} s, {:.4g} particle-steps/s, "
      "mean wall stress {:.8g} MPa, {} particle-particle contacts; {} steps on fewer threads; {}\n",
      law, n, s.steps, s.threads, loop_seconds, pss, engine.mean_wall_stress() * 1e-6,
      engine.touching_pairs(), engine.governor().steps_below_slices(), dem::io::cpu_model());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sscm benchmarks"};
  app.require_subcommand(1);
  auto* b1 =
      app.add_subcommand("b1", "B1 isotropic compression on a given packing (cases/bench/b1/README.md)");
  std::string packing, out, law = "linear";
  dem::bench::B1Settings s;
  double skin_um = s.skin * 1e6;
  b1->add_option("--packing", packing, "text packing: N, then x y z r (m) per line")
      ->required()
      ->check(CLI::ExistingFile);
  b1->add_option("--steps", s.steps, "time steps")->check(CLI::PositiveNumber);
  b1->add_option("--out", out, "output folder")->required();
  const dem::Interval& threads = dem::rve::parameter::threads.range;  // as a case's numerics.threads
  b1->add_option("--threads", s.threads, "OpenMP threads")
      ->check(CLI::Range(static_cast<int>(threads.lo), static_cast<int>(threads.hi)));
  bool fixed_threads = false;
  b1->add_flag("--fixed-threads", fixed_threads,
               "keep every thread even while another process holds a core (default: the slices then "
               "run on fewer threads; the results are the same)");
  b1->add_option("--skin-um", skin_um, "Verlet skin, micrometres")->check(CLI::PositiveNumber);
  b1->add_option("--box-scale", s.box_scale, "box sides relative to 2.5 x 2.5 x 6.25 mm")
      ->check(CLI::PositiveNumber);
  b1->add_option("--law", law,
                 "linear (B1) or sscm (B1-SSCM: the same problem with Table 1's 21.5 % SSCM law)")
      ->check(CLI::IsMember({"linear", "sscm"}));
  CLI11_PARSE(app, argc, argv);
  s.skin = skin_um * 1e-6;
  s.adapt_threads = !fixed_threads;
  try {
    if (b1->parsed()) {
      dem::Particles particles = dem::read_text_packing(packing, dem::bench::B1Physics::density);
      const std::size_t n = particles.size();
      if (law == "sscm")
        return run_b1(dem::bench::make_b1_engine<dem::SscmLaw>(std::move(particles), s,
                                                               dem::bench::B1SscmPhysics::particle_params(),
                                                               dem::bench::B1SscmPhysics::wall_params()),
                      n, law, packing, out, s);
      return run_b1(dem::bench::make_b1_engine(std::move(particles), s), n, law, packing, out, s);
    }
  } catch (const std::exception& e) {
    std::cerr << "sscm-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
