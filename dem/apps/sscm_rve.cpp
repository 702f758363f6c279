// sscm-rve: the digital sample.
//   sscm-rve pack CASE.toml --out DIR [--threads T] [--quiet]
// writes DIR/packing.h5 (+ packing.xdmf for ParaView), DIR/packing.txt (x y z r, m) and
// DIR/summary.json. A bad case file gives one error line naming the key, and exit status 1.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "dem/config/sample.hpp"
#include "dem/core/packing_io.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/json.hpp"
#include "dem/io/progress.hpp"
#include "dem/io/snapshot.hpp"
#include "dem/packing/sample.hpp"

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

int pack(const std::filesystem::path& case_file, const std::filesystem::path& out, int threads, bool quiet) {
  using namespace dem;
  const config::SampleSpec spec = config::load_sample(case_file);
  packing::PackingSpec ps = packing::packing_spec(spec);
  ps.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  io::Progress progress("pack " + spec.name + ": relax", static_cast<double>(ps.relax_max_steps), quiet);
  const packing::Packing pk =
      packing::generate(ps, [&](std::int64_t done, std::int64_t) { progress.update(static_cast<double>(done)); });
  progress.finish();
  const packing::SampleStats st = packing::sample_stats(pk);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::filesystem::create_directories(out);
  const Particles& p = pk.particles;
  {
    io::SnapshotWriter w(out / "packing.h5");
    io::ParticleSnapshot snap;
    snap.time_s = 0.0;
    for (std::size_t a = 0; a < p.size(); ++a) {
      snap.id.push_back(p.id[a]);
      snap.x.push_back(p.position[a].x);
      snap.y.push_back(p.position[a].y);
      snap.z.push_back(p.position[a].z);
      snap.radius.push_back(p.radius[a]);
      snap.vx.push_back(0.0);
      snap.vy.push_back(0.0);
      snap.vz.push_back(0.0);
      snap.force_magnitude.push_back(0.0);  // force-free by construction (reference gaps)
    }
    w.append(snap);
  }
  {
    // Reference gaps and the case, next to the snapshot (the file stays one self-contained record).
    io::H5File h5 = io::H5File::open_read_write(out / "packing.h5");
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
    for (int k = 0; k < 3; ++k) h5.write_attribute("/packing", std::string("box_") + "xyz"[k] + "_m", pk.box.length(k));
  }
  write_text_packing(out / "packing.txt", p);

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
      .add("box_mm", std::vector<double>{pk.box.length(0) * 1e3, pk.box.length(1) * 1e3, pk.box.length(2) * 1e3})
      .add("relax_steps", pk.relax_steps)
      .add("relax_unbalanced_force_ratio", pk.relax_unbalanced_ratio)
      .add("relax_converged", pk.relax_converged)
      .add("wall_seconds", seconds)
      .add("threads", threads);
  j.write(out / "summary.json");
  if (!quiet)
    fmt::print("{}: {} particles, {} contacts, coordination {:.2f} (walls counted; {:.2f} without), porosity {:.4f}, "
               "max contact force {:.3g} N, {:.1f} s -> {}\n",
               spec.name, st.particles, st.contacts, st.coordination_with_walls, st.coordination, st.porosity,
               st.max_contact_force_N, seconds, out.string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sscm-rve: DEM digital samples of Slochteren sandstone"};
  app.require_subcommand(1);
  std::string case_file, out;
  int threads = 1;
  bool quiet = false;
  auto* pack_cmd = app.add_subcommand("pack", "generate the packing of a case (sample.toml)");
  pack_cmd->add_option("case", case_file, "case file (TOML)")->required();
  pack_cmd->add_option("--out", out, "output folder")->required();
  pack_cmd->add_option("--threads", threads, "OpenMP threads")->check(CLI::Range(1, 256));
  pack_cmd->add_flag("--quiet", quiet, "no progress or summary line");
  CLI11_PARSE(app, argc, argv);
  if (!isatty(STDERR_FILENO)) quiet = quiet || false;
  try {
    if (pack_cmd->parsed()) return pack(case_file, out, threads, quiet);
  } catch (const std::exception& e) {
    std::cerr << "sscm-rve: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
