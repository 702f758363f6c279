// The PETSc options of a column run; see petsc_options.hpp.
#include "reservoir/petsc_options.hpp"

#include <fmt/format.h>
#include <petscsys.h>
#include <strings.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "dem/io/case_error.hpp"
#include "reservoir/petsc_error.hpp"

namespace sscm::reservoir {
namespace {

void check(PetscErrorCode ierr, const char* what) { check_petsc(ierr, what); }

// The options of `db` that nothing has read, as (name with its dash, value or "").
std::vector<std::pair<std::string, std::string>> unread(PetscOptions db) {
  PetscInt n = 0;
  char **names = nullptr, **values = nullptr;
  check(PetscOptionsLeftGet(db, &n, &names, &values), "PetscOptionsLeftGet");
  std::vector<std::pair<std::string, std::string>> left;
  for (PetscInt i = 0; i < n; ++i) left.emplace_back(std::string("-") + names[i], values[i] ? values[i] : "");
  check(PetscOptionsLeftRestore(db, &n, &names, &values), "PetscOptionsLeftRestore");
  return left;
}

// Whether the global database holds `name`. PetscOptionsHasName marks what it finds as read, so an
// option nothing has read yet is looked up among the unread ones instead: checking must not hide
// it from the report of unused options.
bool is_set(const std::string& name) {
  for (const auto& [n, v] : unread(nullptr))
    if (strcasecmp(n.c_str(), name.c_str()) == 0) return true;
  PetscBool has = PETSC_FALSE;
  check(PetscOptionsHasName(nullptr, nullptr, name.c_str(), &has), "PetscOptionsHasName");
  return has == PETSC_TRUE;
}

// PETSc's rule for an option name (PetscOptionsValidKey): one or two dashes, then a letter, and
// not a number (-1, -0.5, -inf are values).
bool is_option_name(const char* word) {
  if (word[0] != '-') return false;
  const char* key = word[1] == '-' ? word + 1 : word;
  if (!std::isalpha(static_cast<unsigned char>(key[1]))) return false;
  char* end = nullptr;
  (void)std::strtod(key, &end);
  return end == key || *end == '_' || std::isalnum(static_cast<unsigned char>(*end));
}

// Every word of `text` (PETSc's tokens: split at spaces, quotes kept together) must be an option
// name or the value that follows one.
void check_words(const std::string& text, const std::string& file) {
  PetscToken token = nullptr;
  check(PetscTokenCreate(text.c_str(), ' ', &token), "PetscTokenCreate");
  char* word = nullptr;
  bool after_option = false;
  std::string stray;
  for (check(PetscTokenFind(token, &word), "PetscTokenFind"); word && stray.empty();
       check(PetscTokenFind(token, &word), "PetscTokenFind")) {
    if (is_option_name(word))
      after_option = true;
    else if (after_option)
      after_option = false;
    else
      stray = word;
  }
  check(PetscTokenDestroy(&token), "PetscTokenDestroy");
  if (!stray.empty())
    throw dem::config::CaseError(file, "solver.petsc_options",
                                 fmt::format("'{}' is not an option (options start with -)", stray));
}

}  // namespace

ScopedPetscOptions::~ScopedPetscOptions() {
  for (const auto& name : inserted_) (void)PetscOptionsClearValue(nullptr, name.c_str());
}

void ScopedPetscOptions::insert_case_options(const std::string& text, const std::string& file) {
  // PETSc splits at spaces only; tabs and line breaks of a TOML string separate words too.
  std::string words = text;
  std::replace_if(
      words.begin(), words.end(), [](char ch) { return ch == '\t' || ch == '\n' || ch == '\r'; }, ' ');
  check_words(words, file);
  // Parsed into a database of its own, then copied below what the global one holds already.
  PetscOptions parsed = nullptr;
  check(PetscOptionsCreate(&parsed), "PetscOptionsCreate");
  const PetscErrorCode ierr = PetscOptionsInsertString(parsed, words.c_str());
  std::vector<std::pair<std::string, std::string>> options;
  if (!ierr) options = unread(parsed);
  check(PetscOptionsDestroy(&parsed), "PetscOptionsDestroy");
  check(ierr, "PetscOptionsInsertString");
  for (const auto& [name, value] : options) set_default(name, value.empty() ? nullptr : value.c_str());
}

void ScopedPetscOptions::set_default(const std::string& name, const char* value) {
  if (is_set(name)) return;
  check(PetscOptionsSetValue(nullptr, name.c_str(), value), "PetscOptionsSetValue");
  inserted_.push_back(name);
}

std::vector<std::string> unused_petsc_options() {
  std::vector<std::string> out;
  for (const auto& [name, value] : unread(nullptr)) out.push_back(value.empty() ? name : name + " " + value);
  return out;
}

}  // namespace sscm::reservoir
