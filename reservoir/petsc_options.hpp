// The PETSc options of a column run. PETSc's own options database holds them: the command line
// (given to PetscInitialize) first, then the case's `solver.petsc_options` string, parsed by
// PETSc (PetscOptionsInsertString, so "-mat_mumps_icntl_4 -1" or "-snes_linesearch_damping -0.5"
// keep their negative values), then the solver's defaults; an option already set keeps its
// value, so the command line wins over the case and the case over the defaults. What a run
// inserts it removes again when it ends, so runs in one process do not see each other's cases.
#pragma once
#include <string>
#include <vector>

namespace sscm::reservoir {

class ScopedPetscOptions {
 public:
  ScopedPetscOptions() = default;
  ScopedPetscOptions(const ScopedPetscOptions&) = delete;
  ScopedPetscOptions& operator=(const ScopedPetscOptions&) = delete;
  /// Clears every option this object set.
  ~ScopedPetscOptions();

  /// Inserts `text` (options as on a command line) below what is set already. Throws
  /// dem::config::CaseError (`file`, solver.petsc_options) for a word that is neither an
  /// option nor an option's value.
  void insert_case_options(const std::string& text, const std::string& file);
  /// Sets `name` (with its dash) to `value` (nullptr: a flag) unless it is set already.
  void set_default(const std::string& name, const char* value);

 private:
  std::vector<std::string> inserted_;
};

/// The options of PETSc's database that nothing has read ("-name value"), in database order.
std::vector<std::string> unused_petsc_options();

}  // namespace sscm::reservoir
