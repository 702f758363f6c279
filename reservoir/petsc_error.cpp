// PETSc errors as one line; see petsc_error.hpp.
#include "reservoir/petsc_error.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace sscm::reservoir {
namespace {

std::string& innermost_message() {
  static std::string message;  // PETSc calls its handlers from the thread that made the call
  return message;
}

PetscErrorCode keep_message(MPI_Comm, int, const char*, const char*, PetscErrorCode n, PetscErrorType p,
                            const char* mess, void*) {
  if (p == PETSC_ERROR_INITIAL) innermost_message() = mess ? mess : "";
  return n;
}

}  // namespace

ScopedPetscErrorHandler::ScopedPetscErrorHandler() { PetscPushErrorHandler(&keep_message, nullptr); }
ScopedPetscErrorHandler::~ScopedPetscErrorHandler() { PetscPopErrorHandler(); }

void check_petsc(PetscErrorCode ierr, const char* what) {
  if (!ierr) return;
  std::string message = std::move(innermost_message());
  innermost_message().clear();
  if (message.empty()) message = fmt::format("error code {}", static_cast<int>(ierr));
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  throw std::runtime_error(fmt::format("PETSc error in {}: {}", what, message));
}

PetscErrorCode petsc_callback_error(const char* function, const std::string& message) {
  return PetscError(PETSC_COMM_SELF, __LINE__, function, __FILE__, PETSC_ERR_LIB, PETSC_ERROR_INITIAL, "%s",
                    message.c_str());
}

}  // namespace sscm::reservoir
