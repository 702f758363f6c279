// sscm-rve: the digital sample.
//   sscm-rve pack CASE.toml --out DIR [--quiet]   (the relaxation runs on one thread: a sample
//     does not depend on the machine that made it)
//     writes DIR/packing.h5 (+ packing.xdmf for ParaView), DIR/packing.txt (x y z r, m) and
//     DIR/summary.json;
//   sscm-rve run CASE.toml --out DIR [--threads T] [--quiet] [--no-plot]
//     runs the case's loading protocol and writes DIR/summary.json (status, wall_seconds,
//     particle_steps, the protocol's results), DIR/curves.csv, DIR/results.h5 (curves, failed
//     grains with their crack directions, the case text) and DIR/final_particles.h5, in the
//     layout of dem/rve/output.hpp; then DIR/curves.png by the plot script plot_run.py found
//     beside the executable (bin/../share/sscm, dem/io/plot_script.hpp), or one line saying why
//     there is no figure.
// A bad case file gives one error line naming the key, and exit status 1.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>

#include "dem/config/run_case.hpp"
#include "dem/config/sample.hpp"
#include "dem/core/packing_io.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/json.hpp"
#include "dem/io/plot_script.hpp"
#include "dem/io/progress.hpp"
#include "dem/io/snapshot.hpp"
#include "dem/packing/sample.hpp"
#include "dem/rve/consolidation_cache.hpp"
#include "dem/rve/output.hpp"
#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION, generated at build time

namespace {

std::string read_text(const std::filesystem::path& f) {
  std::FILE* in = std::fopen(f.string().c_str(), "rb");
  if (!in) return {};
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) s.append(buf, n);
  std::fclose(in);
  return s;
}

// The packing as text, "N" then "x y z r" (m) per particle, as dem/core/packing_io.hpp reads it,
// written atomically so that a full disk is an error, not a cut file.
void write_packing_text(const std::filesystem::path& file, const dem::Particles& p) {
  std::string text = std::to_string(p.size()) + "\n";
  char line[128];
  for (std::size_t a = 0; a < p.size(); ++a) {
    const int n = std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.17g\n", p.position[a].x,
                                p.position[a].y, p.position[a].z, p.radius[a]);
    text.append(line, static_cast<std::size_t>(n));
  }
  dem::io::write_file_atomically(file, text);
}

int pack(const std::filesystem::path& case_file, const std::filesystem::path& out, bool quiet) {
  using namespace dem;
  const packing::SampleSpec spec = config::load_sample(case_file);
  packing::PackingSpec ps = packing::packing_spec(spec);
  const auto t0 = std::chrono::steady_clock::now();
  io::Progress progress("pack " + spec.name + ": relax", static_cast<double>(ps.relax_max_steps), quiet);
  const packing::Packing pk = packing::generate(
      ps, [&](std::int64_t done, std::int64_t) { progress.update(static_cast<double>(done)); });
  progress.finish();
  const packing::SampleStats st = packing::sample_stats(pk);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::filesystem::create_directories(out);
  std::filesystem::remove(out / "summary.json");  // written last: its presence says "complete"
  const Particles& p = pk.particles;
  {
    io::SnapshotWriter w(out / "packing.h5");
    // Generated at rest and force-free by construction (reference gaps).
    Particles at_rest = p;
    for (auto& v : at_rest.velocity) v = Vec3{};
    w.append(rve::particle_snapshot(at_rest, 0.0, std::vector<double>(p.size(), 0.0)));
  }
  {
    // Reference gaps and the case, next to the snapshot (the file stays one self-contained record).
    io::H5File h5 = io::H5File::open_atomic(out / "packing.h5");
    std::vector<std::int64_t> pair_index;
    for (const auto& pr : pk.pairs) {
      pair_index.push_back(pr.i);
      pair_index.push_back(pr.j);
    }
    h5.write_array("/packing", "pair_index", pair_index, {pk.pairs.size(), 2}, "1");
    h5.write_array("/packing", "pair_reference_overlap", pk.pair_overlap, {pk.pair_overlap.size()}, "m");
    h5.write_attribute("/packing", "case_file", case_file.string());
    h5.write_attribute("/packing", "case_text", read_text(case_file));
    h5.write_attribute("/packing", "sscm_version", SSCM_VERSION);
    h5.write_attribute("/packing", "seed", static_cast<std::int64_t>(spec.seed));
    h5.write_attribute("/packing", "porosity", st.porosity);
    for (int k = 0; k < 3; ++k)
      h5.write_attribute("/packing", std::string("box_") + "xyz"[k] + "_m", pk.box.length(k));
    h5.close();
  }
  write_packing_text(out / "packing.txt", p);

  io::JsonObject j;
  j.add("case", spec.name)
      .add("case_file", case_file.string())
      .add("sscm_version", SSCM_VERSION)
      .add("seed", static_cast<std::int64_t>(spec.seed))
      .add("particles", st.particles)
      .add("contacts", st.contacts)
      .add("wall_contacts", st.wall_contacts)
      .add("coordination_number", st.coordination_with_walls)
      .add("coordination_number_particles_only", st.coordination)
      .add("porosity", st.porosity)
      .add("target_porosity", spec.porosity)
      .add("max_contact_force_N", st.max_contact_force_N)
      .add("mean_overlap_relative", st.mean_overlap_rel)
      .add("max_overlap_relative", st.max_overlap_rel)
      .add("d_min_um", st.d_min_m * 1e6)
      .add("d_max_um", st.d_max_m * 1e6)
      .add("radius_scale_factor", pk.scale_factor)
      .add("box_mm",
           std::vector<double>{pk.box.length(0) * 1e3, pk.box.length(1) * 1e3, pk.box.length(2) * 1e3})
      .add("relax_steps", pk.relax_steps)
      .add("relax_unbalanced_force_ratio", pk.relax_unbalanced_ratio)
      .add("relax_converged", pk.relax_converged)
      .add("wall_seconds", seconds);
  j.write(out / "summary.json");
  if (!quiet)
    fmt::print(
        "{}: {} particles, {} contacts, coordination {:.2f} (walls counted; {:.2f} without), porosity "
        "{:.4f}, "
        "max contact force {:.3g} N, {:.1f} s -> {}\n",
        spec.name, st.particles, st.contacts, st.coordination_with_walls, st.coordination, st.porosity,
        st.max_contact_force_N, seconds, out.string());
  return 0;
}

int run(const std::filesystem::path& case_file, const std::filesystem::path& out, int threads, bool quiet,
        bool plot, bool use_cache) {
  using namespace dem;
  rve::RunCase rc = config::load_run_case(case_file);
  if (threads > 0) rc.numerics.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(out);
  rve::remove_run_outputs(out);  // a run that fails leaves no earlier run's summary.json behind
  // The consolidated state: from the cache when a run of the same sample, law, numerics and first
  // stage saved it (dem/rve/consolidation_cache.hpp), else made here and saved.
  const std::optional<rve::ConsolidationStage> first = rve::consolidation_stage(rc.protocol);
  std::string key;
  std::filesystem::path cache_file;
  std::unique_ptr<rve::Rve> owned;
  if (use_cache && first) {
    key = rve::consolidation_key(rc, first->target, first->name);
    cache_file = rve::consolidation_file(rve::cache_directory("rve_run"), key);
    if (const auto state = rve::load_consolidated(cache_file, key)) {
      // A file of this key that this build cannot read (written by a build of the same version
      // with another layout) is a cache miss, not an error: consolidate again and replace it.
      try {
        owned = rve::Rve::restore(rc, *state);
        if (!quiet) fmt::print(stderr, "{}: consolidated state from {}\n", rc.name, cache_file.string());
      } catch (const std::runtime_error& e) {
        fmt::print(stderr, "{}: cached state {} unreadable ({}); consolidating again\n", rc.name,
                   cache_file.string(), e.what());
      }
    }
  }
  const bool restored = owned != nullptr;
  // What a restored state had cost: part of the run's path, not of this process's speed.
  const std::int64_t restored_particle_steps = restored ? owned->particle_steps() : 0;
  const std::int64_t restored_steps = restored ? owned->state().steps : 0;
  if (!restored) {
    if (!quiet) fmt::print(stderr, "{}: generating the sample ({})\n", rc.name, rc.sample.name);
    owned = std::make_unique<rve::Rve>(rc);
  }
  rve::Rve& rve = *owned;
  rve::ConsolidationHooks hooks;
  hooks.already_consolidated = restored;
  if (use_cache && first && !restored) {
    hooks.after_consolidation = [&](const rve::Rve& r) {
      try {
        rve::store_consolidated(cache_file, key, r.save_state());
      } catch (const std::exception& e) {
        fmt::print(stderr, "{}: consolidated state not cached ({}); the run goes on\n", rc.name, e.what());
      }
    };
  }
  // Progress: stage k of the expected count (when the protocol fixes it), the state, and time.
  const rve::Protocol& proto = rc.protocol;
  std::size_t expected_stages = 0;
  if (proto.type == rve::ProtocolType::uniaxial_depletion)
    expected_stages = 1 + static_cast<std::size_t>(
                              std::ceil((proto.final_axial - proto.initial_axial) / proto.increment - 1e-9));
  if (proto.type == rve::ProtocolType::hydrostatic_cycles) expected_stages = 1 + 2 * proto.peaks.size();
  if (proto.type == rve::ProtocolType::targets) expected_stages = proto.stages.size();
  const bool show = io::Progress::enabled(quiet);
  std::optional<std::pair<double, std::size_t>> past_first_stage;  // (s since start, stage) of that report
  rve.set_progress([&](const rve::RveState& s) {
    if (!show) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t k = rve.stage_names().size();
    std::string frac =
        expected_stages ? fmt::format("stage {}/{}", k, expected_stages) : fmt::format("stage {}", k);
    // Time left: the time per stage since the first report past the first stage (the
    // consolidation, which costs most of a fresh run and nothing of a restored one, would skew
    // it), times the stages to go.
    if (k >= 2 && !past_first_stage) past_first_stage = std::pair{el, k};
    std::string left;
    if (expected_stages && past_first_stage && k > past_first_stage->second)
      left = fmt::format(", ~{:.0f} s left", (el - past_first_stage->first) /
                                                 static_cast<double>(k - past_first_stage->second) *
                                                 static_cast<double>(expected_stages - k + 1));
    fmt::print(stderr,
               "\r[{}] {} ({}): p = {:.2f} MPa, q = {:.2f} MPa, eps_z = {:.5f}, broken {}, {:.2g} steps/s, "
               "{:.0f} s{}   ",
               rc.name, frac, rve.stage_names().back(), s.mean_stress * 1e-6, s.differential_stress * 1e-6,
               s.strain[2], s.broken_grains, static_cast<double>(s.steps - restored_steps) / el, el, left);
  });
  if (!restored) rve.record(true);
  const rve::ProtocolResult res = rve::run_protocol(rve, hooks);
  if (show) fmt::print(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const rve::RveState st = rve.state();

  rve::write_run_outputs(out, rve, res,
                         {"sscm-rve run " + case_file.string(), seconds, restored, restored_particle_steps});
  if (plot) {
    const std::string why_not = io::run_plot_script(
        "plot_run.py", {out.string()}, quiet ? io::ScriptOutput::stdout_silenced : io::ScriptOutput::shown);
    if (!why_not.empty()) fmt::print(stderr, "{}: {} (outputs are complete)\n", rc.name, why_not);
  }
  if (!quiet)
    fmt::print("{}: status {}, {} broken grains, {:.1f} s, {:.3g} particle-steps/s -> {}\n", rc.name,
               rve::to_string(res.status), st.broken_grains, seconds,
               static_cast<double>(rve.particle_steps() - restored_particle_steps) / seconds, out.string());
  return res.status == rve::Status::ok ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sscm-rve: DEM digital samples of Slochteren sandstone"};
  app.require_subcommand(1);
  std::string case_file, out;
  bool quiet = false;
  auto* pack_cmd = app.add_subcommand("pack", "generate the packing of a case (sample.toml)");
  pack_cmd->add_option("case", case_file, "case file (TOML)")->required();
  pack_cmd->add_option("--out", out, "output folder")->required();
  pack_cmd->add_flag("--quiet", quiet, "no progress or summary line");
  bool no_plot = false;
  int run_threads = 0;
  auto* run_cmd = app.add_subcommand(
      "run", "run a case's loading protocol (elastic, cycles, triaxial, uniaxial depletion)");
  run_cmd->add_option("case", case_file, "case file (TOML)")->required();
  run_cmd->add_option("--out", out, "output folder")->required();
  run_cmd->add_option("--threads", run_threads, "OpenMP threads (default: the case's numerics.threads)")
      ->check(CLI::Range(static_cast<int>(dem::rve::parameter::threads.range.lo),
                         static_cast<int>(dem::rve::parameter::threads.range.hi)));
  run_cmd->add_flag("--quiet", quiet, "no progress or summary line");
  run_cmd->add_flag("--no-plot", no_plot, "do not run the plot script");
  bool no_cache = false;
  run_cmd->add_flag(
      "--no-cache", no_cache,
      "consolidate even when a saved state of the same sample, law, numerics and first stage exists "
      "(and save none); cache folder: $SSCM_RVE_CACHE_DIR, else ~/.cache/sscm/rve_run");
  CLI11_PARSE(app, argc, argv);
  try {
    if (pack_cmd->parsed()) return pack(case_file, out, quiet);
    if (run_cmd->parsed()) return run(case_file, out, run_threads, quiet, !no_plot, !no_cache);
  } catch (const std::exception& e) {
    std::cerr << "sscm-rve: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
