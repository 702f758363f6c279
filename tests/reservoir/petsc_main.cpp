// GoogleTest main inside PetscInitialize / PetscFinalize (the column solver needs PETSc).
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitializeNoArguments() != 0) return 1;
  const int rc = RUN_ALL_TESTS();
  PetscFinalize();
  return rc;
}
