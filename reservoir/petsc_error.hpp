// PETSc errors as one line. PETSc's default error handler prints a traceback of several lines on
// every rank before its error code travels up; while a ScopedPetscErrorHandler lives, nothing is
// printed and the innermost message of the error is kept, for check_petsc to throw as a
// std::runtime_error that the program prints once, on one line.
#pragma once
#include <petscsys.h>

#include <string>

namespace sscm::reservoir {

class ScopedPetscErrorHandler {
 public:
  /// PETSc must be initialised.
  ScopedPetscErrorHandler();
  ~ScopedPetscErrorHandler();
  ScopedPetscErrorHandler(const ScopedPetscErrorHandler&) = delete;
  ScopedPetscErrorHandler& operator=(const ScopedPetscErrorHandler&) = delete;
};

/// Throws std::runtime_error "PETSc error in WHAT: MESSAGE" (the innermost message of the error,
/// when a ScopedPetscErrorHandler caught it; else the code) for a non-zero `ierr`.
void check_petsc(PetscErrorCode ierr, const char* what);

/// In a callback PETSc calls (a residual, a Jacobian): reports `message` as the error and
/// returns the code for the callback to return.
PetscErrorCode petsc_callback_error(const char* function, const std::string& message);

}  // namespace sscm::reservoir
