// The point factory's side of a column: each kind fits its spec to a class of cells and states
// its cost (coupling/points/factory.hpp), so that the column needs no knowledge of the kinds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "coupling/points/factory.hpp"
#include "coupling/rve_fmu/point_fields.hpp"

namespace sscm::coupling {
namespace {

// A correlated DEM sample is built inside the correlations' porosity range [0.10, 0.30] (Fig. 9);
// its name says so, and its grain sizes are the lab sweep's group at that porosity.
TEST(PointFactory, CorrelatedSampleIsHeldInsideTheCorrelationsRange) {
  for (const double phi : {0.05, 0.2, 0.4}) {
    PointSpec spec;
    spec.kind = PointKind::rve;
    spec.rve.correlated_material = true;
    const double built = fit_to_class(spec, phi);
    EXPECT_EQ(built, std::clamp(phi, 0.10, 0.30));
    EXPECT_EQ(spec.in_situ.porosity, built);
    EXPECT_EQ(spec.name.find("correlations' range") != std::string::npos, built != phi) << spec.name;
    rve_fmu::PointSettings group;
    rve_fmu::grain_sizes_of(built, group);
    EXPECT_EQ(spec.rve.d_min_um, group.d_min_um);
    EXPECT_EQ(spec.rve.d_max_um, group.d_max_um);
  }
}

// min_grains: the box grows (size_factor ~ cube root of the grain ratio) until the sample holds
// at least that many grains, and the cost follows the grain count.
TEST(PointFactory, MinGrainsGrowsTheBoxAndTheCost) {
  PointSpec spec;
  spec.kind = PointKind::rve;
  spec.rve.size_factor = 0.3;
  PointSpec plain = spec;
  (void)fit_to_class(plain, 0.2);
  const std::int64_t grains = rve_sample_grains(plain, 0.2);
  spec.min_grains = 4 * grains;
  (void)fit_to_class(spec, 0.2);
  EXPECT_GE(rve_sample_grains(spec, 0.2), spec.min_grains);
  EXPECT_NEAR(spec.rve.size_factor, 0.3 * std::cbrt(4.0), 1e-3);
  EXPECT_NEAR(point_cost(spec) / point_cost(plain),
              static_cast<double>(rve_sample_grains(spec, 0.2)) / static_cast<double>(grains), 1e-12);
}

// A surrogate's parameters by porosity: linear between rows, the end rows outside (named).
TEST(PointFactory, ParameterTableIsInterpolatedAtTheClassPorosity) {
  PointSpec spec;
  spec.kind = PointKind::linear;
  spec.parameter_table = {{0.1, 1e-4, NAN, NAN, NAN}, {0.3, 3e-4, NAN, NAN, NAN}};
  PointSpec mid = spec, beyond = spec;
  (void)fit_to_class(mid, 0.15);
  EXPECT_NEAR(mid.C_m_per_MPa, 1.5e-4, 1e-18);
  (void)fit_to_class(beyond, 0.4);
  EXPECT_EQ(beyond.C_m_per_MPa, 3e-4);
  EXPECT_NE(beyond.name.find("the table's end"), std::string::npos);
}

// Only DEM kinds restrict the porosity (to what the packing generator can build), and only they
// cost like a DEM sample.
TEST(PointFactory, PorosityRangeAndCostByKind) {
  PointSpec linear, rticm, rve;
  rticm.kind = PointKind::rticm;
  rve.kind = PointKind::rve;
  EXPECT_FALSE(porosity_range(linear));
  EXPECT_FALSE(porosity_range(rticm));
  ASSERT_TRUE(porosity_range(rve));
  EXPECT_FALSE(porosity_range(rve)->contains(0.5));
  EXPECT_TRUE(porosity_range(rve)->contains(0.2));
  EXPECT_LT(point_cost(linear), point_cost(rticm));
  EXPECT_LT(point_cost(rticm), point_cost(rve));
}

}  // namespace
}  // namespace sscm::coupling
