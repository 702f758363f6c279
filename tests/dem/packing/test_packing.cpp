// The packing generator against the paper's three digital samples (Mehranpour et al. 2021,
// section 3.1; cases/lab/paper_samples.csv):
// - particle count within 2 % of the paper's (it follows from N = (1-phi) V / E[pi d^3/6]);
// - porosity 1 - sum V_sphere / V_box equal to the target to round-off;
// - contact count (pairs overlapping at generation) and coordination number (walls counted)
//   within 15 % of the paper's;
// - force-free after the reference gaps are set;
// - deterministic for a seed, different for another seed.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/config/sample.hpp"
#include "dem/packing/generator.hpp"
#include "dem/packing/sample.hpp"

namespace dem::packing {
namespace {

struct Paper {
  const char* name;
  double particles, contacts, coordination;
};

// Test names print the sample, not the bytes of the struct.
void PrintTo(const Paper& p, std::ostream* os) { *os << p.name; }

class PaperSample : public ::testing::TestWithParam<Paper> {};

TEST_P(PaperSample, CountsPorosityAndForceFreeStart) {
  const Paper paper = GetParam();
  const auto spec =
      config::load_sample(std::string(SSCM_SOURCE_DIR) + "/cases/lab/" + paper.name + "/sample.toml");
  PackingSpec ps = packing_spec(spec);
  const Packing pk = generate(ps);
  const SampleStats st = sample_stats(pk);
  EXPECT_NEAR(static_cast<double>(st.particles), paper.particles, 0.02 * paper.particles);
  EXPECT_NEAR(st.porosity, spec.porosity, 1e-12);
  EXPECT_NEAR(static_cast<double>(st.contacts), paper.contacts, 0.15 * paper.contacts);
  EXPECT_NEAR(st.coordination_with_walls, paper.coordination, 0.15 * paper.coordination);
  // Reference gap minus overlap is round-off (~1e-19 m) times k = 1e6 N/m: < 1e-9 N, against
  // contact forces of order 1 N under load.
  EXPECT_LT(st.max_contact_force_N, 1e-9);
  // Diameters stay in the paper's range up to the porosity rescaling (< 0.1 %).
  EXPECT_GE(st.d_min_m, spec.d_min_m * 0.999);
  EXPECT_LE(st.d_max_m, spec.d_max_m * 1.001);
}

INSTANTIATE_TEST_SUITE_P(Mehranpour2021, PaperSample,
                         ::testing::Values(Paper{"phi134", 4435, 20570, 10.52},
                                           Paper{"phi215", 5586, 23845, 9.55},
                                           Paper{"phi264", 2315, 8957, 8.97}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(PackingGenerator, DeterministicForASeed) {
  PackingSpec s;
  s.porosity = 0.3;
  s.box = {1.2e-3, 1.2e-3, 1.2e-3};
  s.relax_max_steps = 2000;
  const Packing a = generate(s), b = generate(s);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    EXPECT_EQ(a.particles.position[k].x, b.particles.position[k].x);
    EXPECT_EQ(a.particles.radius[k], b.particles.radius[k]);
  }
  s.seed = 2;
  const Packing c = generate(s);
  EXPECT_NE(a.particles.position[0].x, c.particles.position[0].x);
}

TEST(PackingGenerator, ExpectedCountMatchesClosedForm) {
  // d uniform in [a, b]: E[d^3] = (b^4 - a^4) / (4 (b - a)). For 110-300 um, phi = 0.215 in the
  // 2.5 x 2.5 x 6.25 mm box: E[d^3] = 1.046526e7 um^3, N = 0.785 * 3.90625e10 / (pi/6 E[d^3]).
  PackingSpec s;
  s.porosity = 0.215;
  const double mean_d3 = (std::pow(300.0, 4) - std::pow(110.0, 4)) / (4.0 * 190.0) * 1e-18;
  const double expected = 0.785 * 3.90625e-8 / (M_PI / 6.0 * mean_d3);
  EXPECT_NEAR(expected_count(s), expected, 1e-9 * expected);
  EXPECT_NEAR(expected_count(s), 5596.0, 1.0);
}

}  // namespace
}  // namespace dem::packing
