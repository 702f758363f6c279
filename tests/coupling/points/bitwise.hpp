// Bitwise comparison of material-point answers, shared by the tests of coupling/points/. The
// MaterialPoint contract promises bitwise-equal answers for equal arguments and after any
// rollback or restore, so these compare the bit patterns (== would take -0.0 for 0.0 and could
// never tell a rounding difference from none).
#pragma once
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include "coupling/material_point.hpp"

namespace sscm::coupling::test {

inline std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

inline void expect_bitwise_equal(const Response& a, const Response& b) {
  EXPECT_EQ(bits(a.sigma_v_Pa), bits(b.sigma_v_Pa)) << a.sigma_v_Pa << " vs " << b.sigma_v_Pa;
  EXPECT_EQ(bits(a.sigma_h_Pa), bits(b.sigma_h_Pa)) << a.sigma_h_Pa << " vs " << b.sigma_h_Pa;
  EXPECT_EQ(bits(a.tangent_Pa), bits(b.tangent_Pa)) << a.tangent_Pa << " vs " << b.tangent_Pa;
  EXPECT_EQ(a.tangent_exact, b.tangent_exact);
  EXPECT_EQ(bits(a.porosity), bits(b.porosity)) << a.porosity << " vs " << b.porosity;
  EXPECT_EQ(bits(a.eps_vol), bits(b.eps_vol)) << a.eps_vol << " vs " << b.eps_vol;
}

inline void expect_bitwise_equal(const DemDiagnostics& a, const DemDiagnostics& b) {
  EXPECT_EQ(a.broken_grains, b.broken_grains);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(bits(a.unbalanced_ratio), bits(b.unbalanced_ratio));
  EXPECT_EQ(bits(a.inertial_number), bits(b.inertial_number));
  EXPECT_EQ(bits(a.particle_steps), bits(b.particle_steps));
}

/// Everything a Trial holds: refusal, reason, response, and the DEM diagnostics when present.
inline void expect_bitwise_equal(const Trial& a, const Trial& b) {
  EXPECT_EQ(a.refusal, b.refusal);
  EXPECT_EQ(a.reason, b.reason);
  expect_bitwise_equal(a.response, b.response);
  ASSERT_EQ(a.dem.has_value(), b.dem.has_value());
  if (a.dem) expect_bitwise_equal(*a.dem, *b.dem);
}

/// Only the physics (stresses, tangent, porosity, strain): for two implementations that agree on
/// the numbers but may differ in the flags their packaging can express.
inline void expect_same_numbers(const Response& a, const Response& b) {
  EXPECT_EQ(bits(a.sigma_v_Pa), bits(b.sigma_v_Pa)) << a.sigma_v_Pa << " vs " << b.sigma_v_Pa;
  EXPECT_EQ(bits(a.sigma_h_Pa), bits(b.sigma_h_Pa)) << a.sigma_h_Pa << " vs " << b.sigma_h_Pa;
  EXPECT_EQ(bits(a.tangent_Pa), bits(b.tangent_Pa)) << a.tangent_Pa << " vs " << b.tangent_Pa;
  EXPECT_EQ(bits(a.porosity), bits(b.porosity)) << a.porosity << " vs " << b.porosity;
  EXPECT_EQ(bits(a.eps_vol), bits(b.eps_vol)) << a.eps_vol << " vs " << b.eps_vol;
}

}  // namespace sscm::coupling::test
