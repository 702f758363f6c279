// sscm-column: the compaction column of a case file, stepped through its depletion schedule
// (reservoir/solver.hpp). Also under MPI: mpirun -np 2 build/bin/sscm-column CASE --out DIR.
//
//   sscm-column CASE.toml --out DIR [--restart DIR] [--stop-after-steps N] [--threads N]
//               [--set KEY=VALUE]... [--quiet] [--no-plot] [PETSc options]
//
// CLI11 reads the double-dash options and the case file; every single-dash option (with the
// value that may follow it, negative numbers included: -mat_mumps_icntl_4 -1) is left to PETSc,
// which reads it in PetscInitialize. They win over the case's solver.petsc_options.
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "dem/io/case_error.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

namespace {

// PETSc's rule for an option name: one or two dashes, then a letter (-1 and -0.5 are values).
bool is_petsc_option(const std::string& a) {
  const std::size_t at = a.rfind("--", 0) == 0 ? 2 : 1;
  return a.size() > at && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[at]));
}

// What CLI11 left over must be PETSc's: single-dash options, each with the value that may follow
// it. Returns the first word that is neither (an unknown --option, a second case file).
std::string stray_word(const std::vector<std::string>& rest) {
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const bool option = is_petsc_option(rest[i]) && rest[i].rfind("--", 0) != 0;
    const bool value = i > 0 && is_petsc_option(rest[i - 1]) && !is_petsc_option(rest[i]);
    if (!option && !value) return rest[i];
  }
  return {};
}

// The command line: CLI11's options, and PETSc's words in their order.
struct CommandLine {
  std::string case_path, out, restart;
  std::vector<std::string> sets;
  int stop_after = -1, threads = 0;
  bool quiet = false, no_plot = false;
  std::vector<std::string> petsc_args;
};

// Single-dash words are PETSc's (-snes_monitor, -h, -help): CLI11 has only long options, and what
// it does not know is passed to PetscInitialize in its order. Returns -1, or the exit code.
int parse_command_line(int argc, char** argv, CommandLine& cl) {
  CLI::App app{
      "sscm-column: reservoir compaction column with material points (DEM or continuum) under PETSc SNES"};
  app.set_help_flag("--help", "print this help and exit");
  app.allow_extras();
  app.add_option("case", cl.case_path, "column case file (column.toml)")->required();
  app.add_option("--out", cl.out, "output folder")->required();
  app.add_option("--restart", cl.restart, "continue from the checkpoint.h5 in this folder");
  app.add_option("--stop-after-steps", cl.stop_after, "stop cleanly after N converged steps (status stopped)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", cl.threads,
                 "threads per rank over its material points (default: the case's, else cores / ranks)")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--set", cl.sets,
      "override a case key before it is checked: KEY=VALUE, e.g. material.kind=linear (repeatable)");
  app.add_flag("--quiet", cl.quiet, "no progress lines");
  app.add_flag("--no-plot", cl.no_plot, "do not run the plot script");
  app.footer("PETSc options follow the case file: -snes_monitor -snes_rtol 1e-10 -mat_mumps_icntl_4 -1 ...");
  try {
    app.parse(argc, argv);
    cl.petsc_args = app.remaining();
    if (const std::string w = stray_word(cl.petsc_args); !w.empty())
      throw CLI::ExtrasError(std::vector<std::string>{w});
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return -1;
}

// The run on every rank; rank 0 prints. Returns the exit code: 0 ok or stopped, 1 a bad case or
// an error, 2 a run that stopped on a material failure or too many cuts.
int run_column(const CommandLine& cl, int rank) {
  try {
    sscm::reservoir::ColumnCase c = sscm::reservoir::read_column_case(cl.case_path, cl.sets);
    sscm::reservoir::RunOptions o;
    o.out = cl.out;
    if (!cl.restart.empty()) o.restart = cl.restart;
    o.stop_after_steps = cl.stop_after;
    o.quiet = cl.quiet || std::getenv("SSCM_QUIET") != nullptr;
    o.threads = cl.threads;
    o.plot = !cl.no_plot;
    sscm::reservoir::ColumnSolver solver(std::move(c), PETSC_COMM_WORLD, o);
    const auto s = solver.run();
    if (rank == 0) {
      std::printf(
          "%s: status %s, %d steps, %ld Newton iterations, %ld material-point steps, total compaction %.6f "
          "m, "
          "%.1f s -> %s\n",
          cl.case_path.c_str(), s.status.c_str(), s.steps, s.newton_iterations, s.material_point_steps,
          s.total_compaction_m, s.wall_seconds, cl.out.c_str());
      if (!s.message.empty()) std::fprintf(stderr, "sscm-column: %s\n", s.message.c_str());
    }
    return s.status == "ok" || s.status == "stopped" ? 0 : 2;
  } catch (const dem::config::CaseError& e) {
    if (rank == 0) std::fprintf(stderr, "%s\n", e.what());
  } catch (const std::exception& e) {
    if (rank == 0) std::fprintf(stderr, "sscm-column: %s\n", e.what());
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cl;
  if (const int rc = parse_command_line(argc, argv, cl); rc >= 0) return rc;
  // PETSc sees the program name and its own options only.
  std::vector<char*> petsc_argv{argv[0]};
  for (auto& a : cl.petsc_args) petsc_argv.push_back(a.data());
  petsc_argv.push_back(nullptr);
  int petsc_argc = static_cast<int>(petsc_argv.size()) - 1;
  char** petsc_argv_ptr = petsc_argv.data();
  if (PetscInitialize(&petsc_argc, &petsc_argv_ptr, nullptr, nullptr) != 0) {
    std::fprintf(stderr, "sscm-column: PETSc could not be initialised\n");
    return 1;
  }
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const int rc = run_column(cl, rank);
  PetscFinalize();
  return rc;
}
