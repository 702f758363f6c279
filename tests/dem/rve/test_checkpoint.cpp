// RVE checkpoints (the FMU's exact rollback rests on them): a state saved with save_state() and
// restored with Rve::restore continues bitwise-identically — same stresses, strains, particle
// positions, contact histories and failed grains after the same loading — because the bytes
// hold every quantity the next step reads (positions, velocities, the last forces used by the
// half kick, contact histories, Verlet reference, servo state) and no scratch. A stream cut
// short, or one written for other SSCM parameters, is refused with an exception.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

// The tests use small_case(5, 0.3): seed 5, with a low toughness (K_IC 0.3 MPa m^0.5) so that
// grains fail in the test's loading.

TargetStage stage(double lateral, double axial, bool fixed_lateral) {
  TargetStage t;
  t.axis[0] = t.axis[1] = fixed_lateral ? AxisTarget{AxisTarget::Kind::fixed, 0.0}
                                        : AxisTarget{AxisTarget::Kind::stress, lateral};
  t.axis[2] = {AxisTarget::Kind::stress, axial};
  return t;
}

// Field by field (a struct's padding bytes are indeterminate and may differ).
bool same_history(const SscmHistory& a, const SscmHistory& b) {
  const double x[] = {a.shear_displacement.x, a.shear_displacement.y, a.shear_displacement.z,
                      a.clay_thickness_change, a.max_normal_force};
  const double y[] = {b.shear_displacement.x, b.shear_displacement.y, b.shear_displacement.z,
                      b.clay_thickness_change, b.max_normal_force};
  return std::memcmp(x, y, sizeof x) == 0 && a.i_is_indented == b.i_is_indented;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Without and with the affine flow (whose rates the engine does not store: the first step after
// a restore takes them from the walls again).
class RveCheckpointFlow : public ::testing::TestWithParam<bool> {};

TEST_P(RveCheckpointFlow, RestoredStateContinuesBitwise) {
  RunCase rc = small_case(5, 0.3);
  rc.numerics.affine_flow = GetParam();
  Rve a(rc);
  ASSERT_EQ(a.drive(stage(8e6, 12e6, false), "in situ"), Status::ok);
  const std::vector<std::byte> saved = a.save_state();

  const Status sa = a.drive(stage(0, 30e6, true), "deplete");  // breaks down near 20 MPa (K_IC 0.3)
  const RveState ra = a.state();

  std::unique_ptr<Rve> b = Rve::restore(rc, saved);
  const Status sb = b->drive(stage(0, 30e6, true), "deplete");
  const RveState rb = b->state();

  EXPECT_EQ(sa, sb);
  EXPECT_EQ(std::memcmp(&ra, &rb, sizeof ra), 0) << "sigma_z " << ra.stress[2] << " vs " << rb.stress[2];
  EXPECT_TRUE(same_bytes(a.engine().particles().position, b->engine().particles().position));
  EXPECT_TRUE(same_bytes(a.engine().particles().id, b->engine().particles().id));
  ASSERT_EQ(a.engine().contacts().size(), b->engine().contacts().size());
  for (std::size_t k = 0; k < a.engine().contacts().size(); ++k) {
    const auto& ca = a.engine().contacts()[k];
    const auto& cb = b->engine().contacts()[k];
    ASSERT_TRUE(same_history(ca.history, cb.history)) << "contact " << k;
  }
  EXPECT_EQ(a.failed_grains().size(), b->failed_grains().size());
  EXPECT_EQ(a.particle_steps(), b->particle_steps());
  EXPECT_EQ(a.curves().rows(), b->curves().rows());
  // The loading must have exercised the clay and crack histories, or the test proves little.
  EXPECT_GT(ra.stress[2], 15e6) << to_string(sa) << ", " << a.failed_grains().size() << " failed";
  EXPECT_GT(a.failed_grains().size(), 0u);
  double max_crack = 0.0;
  for (const auto& c : a.engine().contacts())
    max_crack = std::max(max_crack, SscmLaw::crack_length(a.run_case().particle_law, c.history));
  EXPECT_GT(max_crack, 0.0);
}
INSTANTIATE_TEST_SUITE_P(AffineFlow, RveCheckpointFlow, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? "WithFlow" : "WithoutFlow";
                         });

// A state saved while grains moved with scaled masses, restored into a case without mass scaling
// or with a fixed time step: every grain moves with its own mass again.
TEST(RveCheckpoint, RestoredIntoACaseWithoutMassScalingMovesUnscaled) {
  RunCase scaled = small_case(5, 0.3);
  scaled.numerics.mass_scaling_max = 2.0;
  Rve a(scaled);
  ASSERT_EQ(a.drive(stage(8e6, 12e6, false), "in situ"), Status::ok);
  ASSERT_GT(a.mass_scaled_grains(), 0);
  const std::vector<std::byte> saved = a.save_state();
  EXPECT_GT(Rve::restore(scaled, saved)->mass_scaled_grains(), 0);
  RunCase off = scaled;
  off.numerics.mass_scaling_max = 1.0;
  EXPECT_EQ(Rve::restore(off, saved)->mass_scaled_grains(), 0);
  RunCase fixed = scaled;
  fixed.numerics.time_step = 0.5 * a.state().time_step;
  const auto f = Rve::restore(fixed, saved);
  EXPECT_EQ(f->mass_scaled_grains(), 0);
  for (std::size_t k = 0; k < f->engine().particles().size(); ++k)
    ASSERT_NEAR(f->engine().particles().inv_mass[k] * f->engine().particles().mass[k], 1.0, 1e-15)
        << "grain " << k;
}

TEST(RveCheckpoint, SaveOfARestoredStateGivesTheSameBytes) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  ASSERT_EQ(a.drive(stage(5e6, 5e6, false), "consolidate"), Status::ok);
  const auto bytes = a.save_state();
  const auto again = Rve::restore(rc, bytes)->save_state();
  ASSERT_EQ(bytes.size(), again.size());
  EXPECT_EQ(std::memcmp(bytes.data(), again.data(), bytes.size()), 0);
}

TEST(RveCheckpoint, TruncatedOrForeignStreamIsRefused) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  const auto bytes = a.save_state();
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(Rve::restore(rc, std::span(bytes).first(cut)), std::runtime_error) << "cut at " << cut;
  RunCase other = rc;
  other.particle_law.mu = 0.5;
  EXPECT_THROW(Rve::restore(other, bytes), std::runtime_error);
}

// The material point's rollback: a copy in memory continues bitwise as the state restored from
// bytes does (the same loading, the same stresses, positions and contact histories), with and
// without the curve records in the bytes.
TEST(RveCheckpoint, CopyContinuesBitwiseAsTheRestoredState) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  ASSERT_EQ(a.drive(stage(8e6, 12e6, false), "in situ"), Status::ok);
  const auto saved = a.save_state(Rve::Records::dropped);
  Rve copy(a);
  Rve assigned(rc);  // another sample, overwritten
  assigned = a;
  std::unique_ptr<Rve> restored = Rve::restore(rc, saved);
  for (Rve* r : {&copy, &assigned, restored.get()}) r->drive(stage(0, 20e6, true), "deplete");
  const RveState want = restored->state();
  for (const Rve* r : {&copy, &assigned}) {
    const RveState got = r->state();
    EXPECT_EQ(std::memcmp(&want, &got, sizeof want), 0)
        << "sigma_z " << want.stress[2] << " vs " << got.stress[2];
    EXPECT_TRUE(same_bytes(restored->engine().particles().position, r->engine().particles().position));
    ASSERT_EQ(restored->engine().contacts().size(), r->engine().contacts().size());
    for (std::size_t k = 0; k < r->engine().contacts().size(); ++k)
      ASSERT_TRUE(same_history(restored->engine().contacts()[k].history, r->engine().contacts()[k].history));
  }
  EXPECT_GT(want.stress[2], 15e6);  // it did load
}

// Without the records a state's size does not grow with the drives: after one and after ten
// short strain-held drives (no grain fails, the contact lists keep their lengths) the bytes
// have the same size; with the records (the lab's) they grow by the curve rows and stage names.
TEST(RveCheckpoint, StateWithoutRecordsKeepsItsSize) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  ASSERT_EQ(a.drive(stage(8e6, 12e6, false), "in situ"), Status::ok);
  TargetStage hold;
  for (int k = 0; k < 3; ++k) hold.axis[k] = {AxisTarget::Kind::strain, a.state().strain[k]};
  a.drive(hold, "hold");
  const auto one = a.save_state(Rve::Records::dropped);
  const auto one_kept = a.save_state();
  const std::size_t contacts = a.engine().contacts().size();
  for (int n = 0; n < 9; ++n) a.drive(hold, "hold");
  ASSERT_EQ(a.engine().contacts().size(), contacts) << "the contact list changed: pick shorter drives";
  EXPECT_EQ(a.save_state(Rve::Records::dropped).size(), one.size());
  EXPECT_GT(a.save_state().size(), one_kept.size());
  a.clear_records();
  EXPECT_EQ(a.curves().rows(), 0u);
  EXPECT_TRUE(a.stage_names().empty());
}

// A flipped byte anywhere is refused with a one-line message that names the RVE state: past the
// tag by the checksum ("damaged"), in the tag as another kind or format. Sampled every
// 1/200 of the blob (each check hashes the whole blob).
TEST(RveCheckpoint, FlippedByteIsRefusedAsDamage) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  const auto bytes = a.save_state();
  const std::size_t stride = std::max<std::size_t>(1, bytes.size() / 200);
  for (std::size_t k = 0; k < bytes.size(); k += (k < 16 ? 1 : stride)) {
    auto bad = bytes;
    bad[k] ^= std::byte{0x01};
    try {
      (void)Rve::restore(rc, bad);
      ADD_FAILURE() << "byte " << k << " flipped and accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("RVE state: ", 0), 0u) << what;
      if (k >= 8) {
        EXPECT_NE(what.find("damaged (checksum mismatch)"), std::string::npos) << what;
      }
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

// A state of the previous format version (tag "SCSMRVE3") is refused as an older format.
TEST(RveCheckpoint, OlderFormatIsRefusedAsSuch) {
  const RunCase rc = small_case(5, 0.3);
  Rve a(rc);
  auto bytes = a.save_state();
  const std::uint64_t old_tag = dem::common::blob_tag("SCSMRVE3");
  std::memcpy(bytes.data(), &old_tag, sizeof old_tag);
  try {
    (void)Rve::restore(rc, bytes);
    ADD_FAILURE() << "an old-format state was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("an older format (version 3; this build reads version 4)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dem::rve
