// The case's solver.petsc_options reach PETSc's options database as PETSc itself parses them
// (reservoir/petsc_options.hpp): a negative number is the value of the option before it, not an
// option; an option already set (the command line) keeps its value; what a run inserts is gone
// when it ends; a word that is no option is a one-line case error; a column run reports the
// options nothing read.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "dem/io/case_error.hpp"
#include "helpers.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/petsc_options.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir {
namespace {

namespace fs = std::filesystem;

bool has(const char* name) {
  PetscBool set = PETSC_FALSE;
  EXPECT_EQ(PetscOptionsHasName(nullptr, nullptr, name, &set), 0);
  return set == PETSC_TRUE;
}
PetscReal real(const char* name) {
  PetscReal v = 0.0;
  PetscBool set = PETSC_FALSE;
  EXPECT_EQ(PetscOptionsGetReal(nullptr, nullptr, name, &v, &set), 0);
  EXPECT_TRUE(set) << name;
  return v;
}
PetscInt integer(const char* name) {
  PetscInt v = 0;
  PetscBool set = PETSC_FALSE;
  EXPECT_EQ(PetscOptionsGetInt(nullptr, nullptr, name, &v, &set), 0);
  EXPECT_TRUE(set) << name;
  return v;
}

TEST(PetscOptions, CaseOptionsReachTheDatabaseWithTheirValuesNegativeOnesIncluded) {
  {
    ScopedPetscOptions o;
    o.insert_case_options(
        "-snes_linesearch_damping 0.5 -mat_mumps_icntl_4 -1\t-snes_linesearch_minlambda -0.5 "
        "-snes_converged_reason",
        "column.toml");
    EXPECT_EQ(real("-snes_linesearch_damping"), 0.5);
    EXPECT_EQ(integer("-mat_mumps_icntl_4"), -1);
    EXPECT_EQ(real("-snes_linesearch_minlambda"), -0.5);
    EXPECT_TRUE(has("-snes_converged_reason"));
  }
  EXPECT_FALSE(has("-snes_linesearch_damping")) << "a run's case options end with it";
  EXPECT_FALSE(has("-mat_mumps_icntl_4"));
}

TEST(PetscOptions, AnOptionAlreadySetWinsOverTheCase) {
  ASSERT_EQ(PetscOptionsSetValue(nullptr, "-snes_linesearch_damping", "0.25"),
            0);  // as from the command line
  {
    ScopedPetscOptions o;
    o.insert_case_options("-snes_linesearch_damping 0.5", "column.toml");
    EXPECT_EQ(real("-snes_linesearch_damping"), 0.25);
  }
  EXPECT_EQ(real("-snes_linesearch_damping"), 0.25) << "not the case's to remove";
  ASSERT_EQ(PetscOptionsClearValue(nullptr, "-snes_linesearch_damping"), 0);
}

TEST(PetscOptions, AWordThatIsNoOptionIsACaseError) {
  ScopedPetscOptions o;
  try {
    o.insert_case_options("-snes_monitor snes_rtol 1e-10", "column.toml");
    ADD_FAILURE() << "accepted";
  } catch (const dem::config::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.petsc_options: '1e-10' is not an option"), std::string::npos)
        << e.what();
  }
}

// A linear column (the closed form of test_column.cpp) with the two options in its case: the line
// search reads the damping, nothing reads a MUMPS control (the default LU is PETSc's own), so the
// run reports that one as unused, with its value.
TEST(PetscOptions, AColumnRunReportsTheOptionsNothingRead) {
  const fs::path dir = fs::path(SSCM_TEST_OUT) / "petsc_options";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "history.csv") << "date,pressure_bar\n1965-01-01,350\n2015-01-01,100\n";
  const std::string text =
      "[column]\ntop_depth_m = 2940.0\nblocks = 4\nblock_thickness_m = 7.0\nporosity = 0.2\n\n[stress]\n"
      "sigma_v_eff_MPa = 35.0\nsigma_h_eff_MPa = 22.0\n\n[pressure]\nhistory = \"history.csv\"\nfluid = "
      "\"liquid\"\nmax_step_bar = 30\n\n[material]\nkind = \"linear\"\nC_m_per_MPa = 2e-4\n\n[solver]\n"
      "petsc_options = \"-snes_linesearch_damping 0.5 -mat_mumps_icntl_4 -1\"\n";
  const ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
  RunSummary r;
  {
    ColumnSolver s(c, PETSC_COMM_WORLD, test::quiet(dir / "out"));
    r = s.run();
    // Read after the run: reading marks an option as used.
    EXPECT_EQ(real("-snes_linesearch_damping"), 0.5);
    EXPECT_EQ(integer("-mat_mumps_icntl_4"), -1);
  }
  ASSERT_EQ(r.status, "ok") << r.message;
  const auto& unused = r.unused_petsc_options;
  EXPECT_NE(std::find(unused.begin(), unused.end(), "-mat_mumps_icntl_4 -1"), unused.end());
  EXPECT_EQ(std::find(unused.begin(), unused.end(), "-snes_linesearch_damping 0.5"), unused.end());
  EXPECT_FALSE(has("-mat_mumps_icntl_4"));
}

}  // namespace
}  // namespace sscm::reservoir
