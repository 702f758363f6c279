// sscm-column: the compaction column of a case file, stepped through its depletion schedule
// (reservoir/solver.hpp). Also under MPI: mpirun -np 2 build/bin/sscm-column CASE --out DIR.
//
//   sscm-column CASE.toml --out DIR [--restart DIR] [--stop-after-steps N] [--threads N] [--set KEY=VALUE]
//   [--quiet]
//               [--no-plot] [PETSc options, after the case file: -snes_monitor -snes_rtol 1e-10 ...]
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "dem/io/case_error.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

int main(int argc, char** argv) {
  // PETSc options (one dash) go to PETSc; the rest to CLI11. A PETSc option takes the next
  // word as its value when that word does not start with '-' and the case file was given.
  std::vector<std::string> ours{argv[0]};
  bool case_seen = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.size() > 1 && a[0] == '-' && a[1] != '-' && !std::isdigit(static_cast<unsigned char>(a[1]))) {
      if (case_seen && i + 1 < argc && argv[i + 1][0] != '-') ++i;
      continue;
    }
    if (a.rfind("--", 0) == 0) {
      ours.push_back(a);
      if (a.find('=') == std::string::npos && i + 1 < argc && argv[i + 1][0] != '-' && a != "--quiet" &&
          a != "--no-plot" && a != "--help")
        ours.push_back(argv[++i]);
      continue;
    }
    case_seen = true;
    ours.push_back(a);
  }
  CLI::App app{
      "sscm-column: reservoir compaction column with material points (DEM or continuum) under PETSc SNES"};
  std::string case_path, out, restart;
  std::vector<std::string> sets;
  int stop_after = -1, threads = 0;
  bool quiet = false, no_plot = false;
  app.add_option("case", case_path, "column case file (column.toml)")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--restart", restart, "continue from the checkpoint.h5 in this folder");
  app.add_option("--stop-after-steps", stop_after, "stop cleanly after N converged steps (status stopped)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads,
                 "threads per rank over its material points (default: the case's, else cores / ranks)")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--set", sets,
      "override a case key before it is checked: KEY=VALUE, e.g. material.kind=linear (repeatable)");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.add_flag("--no-plot", no_plot, "do not run the plot script");
  std::vector<char*> cargv;
  for (auto& s : ours) cargv.push_back(s.data());
  try {
    app.parse(static_cast<int>(cargv.size()), cargv.data());
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (PetscInitialize(&argc, &argv, nullptr, nullptr) != 0) {
    std::fprintf(stderr, "sscm-column: PETSc could not be initialised\n");
    return 1;
  }
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  int rc = 0;
  try {
    sscm::reservoir::ColumnCase c = sscm::reservoir::read_column_case(case_path, sets);
    sscm::reservoir::RunOptions o;
    o.out = out;
    if (!restart.empty()) o.restart = restart;
    o.stop_after_steps = stop_after;
    o.quiet = quiet || std::getenv("SSCM_QUIET") != nullptr;
    o.threads = threads;
    o.plot = !no_plot;
    sscm::reservoir::ColumnSolver solver(std::move(c), PETSC_COMM_WORLD, o);
    const auto s = solver.run();
    if (rank == 0) {
      std::printf(
          "%s: status %s, %d steps, %ld Newton iterations, %ld material-point steps, total compaction %.6f "
          "m, "
          "%.1f s -> %s\n",
          case_path.c_str(), s.status.c_str(), s.steps, s.newton_iterations, s.material_point_steps,
          s.total_compaction_m, s.wall_seconds, out.c_str());
      if (!s.message.empty()) std::fprintf(stderr, "sscm-column: %s\n", s.message.c_str());
    }
    rc = s.status == "ok" || s.status == "stopped" ? 0 : 2;
  } catch (const dem::config::CaseError& e) {
    if (rank == 0) std::fprintf(stderr, "%s\n", e.what());
    rc = 1;
  } catch (const std::exception& e) {
    if (rank == 0) std::fprintf(stderr, "sscm-column: %s\n", e.what());
    rc = 1;
  }
  PetscFinalize();
  return rc;
}
