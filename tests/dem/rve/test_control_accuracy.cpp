// The accuracy guard of the RVE's cheaper control: a faster wall-speed rule, the per-grain mass
// scaling and the affine background flow are accepted only if what they change is small against
// what changing the sample changes. On the small sample (three packing seeds), each seed is
// consolidated to the uniaxial-depletion in-situ state (sigma_z' = 35, sigma_x' = sigma_y' = 22 MPa)
// by the reference control and by the faster one, then taken through the same strain path (1e-3 of
// axial strain, lateral walls fixed). For the in-situ porosity, the in-situ axial strain and the
// axial stress at the end of the path, the difference between the two controls on a seed must be
// below a quarter of the range over the three seeds of the reference control: the control is then
// a small part of the sample-to-sample scatter that the lab's seed studies measure
// (cases/lab/README.md, "The control of a run, and why").
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

struct Outcome {
  double porosity = 0.0, eps_z = 0.0, sigma_z_MPa = 0.0;
  std::int64_t steps = 0;
};

Outcome consolidate_and_strain(std::uint64_t seed, double stress_floor_Pa, double mass_scaling_max,
                               bool affine_flow) {
  RunCase rc = small_case(seed, 1.0);
  rc.numerics.auto_rate_stress_floor = stress_floor_Pa;
  rc.numerics.mass_scaling_max = mass_scaling_max;
  rc.numerics.affine_flow = affine_flow;
  Rve rve(rc);
  TargetStage in_situ;
  in_situ.axis[0] = in_situ.axis[1] = {AxisTarget::Kind::stress, 22e6};
  in_situ.axis[2] = {AxisTarget::Kind::stress, 35e6};
  EXPECT_EQ(rve.drive(in_situ, "consolidate"), Status::ok);
  Outcome o;
  const RveState s = rve.state();
  o.porosity = s.porosity;
  o.eps_z = s.strain[2];
  o.steps = s.steps;
  TargetStage path;
  path.axis[0] = {AxisTarget::Kind::strain, s.strain[0]};
  path.axis[1] = {AxisTarget::Kind::strain, s.strain[1]};
  path.axis[2] = {AxisTarget::Kind::strain, s.strain[2] + 1e-3};
  EXPECT_EQ(rve.drive(path, "strain path"), Status::ok);
  o.sigma_z_MPa = rve.state().stress[2] * 1e-6;
  return o;
}

TEST(ControlAccuracy, FasterConsolidationStaysWithinTheSeedScatter) {
  // The reference: a stress floor of 0.5 MPa (the targets cases' default), without mass scaling or
  // the affine flow; the faster control: what a uniaxial-depletion case gets by default (the
  // affine flow, and with it the floor at the in-situ mean stress, 26.3 MPa; grain masses scaled
  // by up to mass_scaling_max).
  Protocol depletion;
  depletion.type = ProtocolType::uniaxial_depletion;
  depletion.initial_axial = 35e6;
  depletion.initial_lateral = 22e6;
  const bool faster_affine = default_affine_flow(depletion.type);
  ASSERT_TRUE(faster_affine);
  const double reference_floor = 0.5e6,
               faster_floor = default_auto_rate_stress_floor(depletion, faster_affine);  // Pa
  const double faster_mass_scaling = Numerics{}.mass_scaling_max;
  ASSERT_GT(faster_floor, reference_floor);
  ASSERT_GT(faster_mass_scaling, 1.0);
  std::array<Outcome, 3> ref, fast;
  for (int k = 0; k < 3; ++k) {
    ref[k] = consolidate_and_strain(k + 1, reference_floor, 1.0, false);
    fast[k] = consolidate_and_strain(k + 1, faster_floor, faster_mass_scaling, faster_affine);
    std::printf(
        "seed %d: porosity %.6f / %.6f, eps_z %.6e / %.6e, sigma_z %.4f / %.4f MPa, consolidation "
        "steps %lld / %lld\n",
        k + 1, ref[k].porosity, fast[k].porosity, ref[k].eps_z, fast[k].eps_z, ref[k].sigma_z_MPa,
        fast[k].sigma_z_MPa, static_cast<long long>(ref[k].steps), static_cast<long long>(fast[k].steps));
  }
  const auto range = [&](double Outcome::*field) {
    double lo = ref[0].*field, hi = lo;
    for (const Outcome& o : ref) lo = std::min(lo, o.*field), hi = std::max(hi, o.*field);
    return hi - lo;
  };
  for (auto [field, name] :
       {std::pair{&Outcome::porosity, "in-situ porosity"}, std::pair{&Outcome::eps_z, "in-situ eps_z"},
        std::pair{&Outcome::sigma_z_MPa, "sigma_z after the path"}}) {
    const double allowed = 0.25 * range(field);
    EXPECT_GT(allowed, 0.0) << name;
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(std::abs(fast[k].*field - ref[k].*field), allowed) << name << ", seed " << k + 1;
  }
  // And it is faster: fewer consolidation steps on every seed.
  for (int k = 0; k < 3; ++k) EXPECT_LT(fast[k].steps, ref[k].steps) << "seed " << k + 1;
}

}  // namespace
}  // namespace dem::rve
