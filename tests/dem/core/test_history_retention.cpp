// Contact history when a pair opens (dem/core/engine.hpp, EngineSettings::history_retention).
// Two SSCM grains (r = 100 um, Table 1 21.5 % row, clay on, no cracking) meet head-on at 1 m/s
// each, compact the clay film and rebound; elastic walls (no clay) a distance w beyond each
// grain's touching position send them back, so the surfaces open to a largest gap of
// about 2 w (plus the tiny wall overlap) and close again. No damping.
// Invariants checked, each exactly (no tolerance: the history is copied, never recomputed):
// - within the retention distance (largest gap < R) the film (dT, F_clay(dT)) and F_max that the
//   contact had when it opened are still there when it closes again, and no reset is counted;
// - a gap beyond R erases them (even while the pair stays in the Verlet list, skin > gap), and
//   the reset is counted once;
// - the skin changes nothing as long as it is at least R (bitwise-equal runs), and a skin below
//   R is refused.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "dem/common/binary.hpp"
#include "dem/contact/linear.hpp"
#include "dem/contact/sscm.hpp"
#include "dem/core/engine.hpp"

namespace dem::test {
namespace {

using SscmEngine = Engine<SscmLaw>;
using LinearEngine = Engine<LinearSpringDashpot>;

constexpr double kRadius = 1e-4;       // m
constexpr double kRetention = 5.2e-6;  // m, T_c of Table 1 (21.5 %)

struct Scenario {
  double wall_clearance = 1e-6;  // m, w: wall beyond each grain's touching position
  double retention = kRetention;
  double skin = kRetention;
};

struct Observed {
  double film_at_opening = 0.0;         // m, dT when the pair first opened
  double force_at_opening = 0.0;        // N, F_max then
  double film_after_largest_gap = 0.0;  // m, dT in the history at the largest gap while open
  double film_at_reclosing = -1.0;      // m, dT the history holds on the first closed step again
  double force_at_reclosing = -1.0;     // N, F_max then
  double largest_gap = 0.0;             // m, largest effective surface gap while open
  std::int64_t film_resets = 0;
  bool reclosed = false;
};

SscmEngine make_engine(const Scenario& s) {
  SscmParams pair = SscmParams::from_paper_units({});  // Table 1, 21.5 % row (the defaults)
  pair.K_IC = std::numeric_limits<double>::infinity();
  SscmParams wall = pair;
  wall.T_c = 0.0;
  wall.mu = 0.0;
  Particles p;
  const double start = kRadius + 0.25e-6;  // 0.5 um apart
  p.add({-start, 0.0, 0.0}, kRadius, 2650.0);
  p.add({start, 0.0, 0.0}, kRadius, 2650.0);
  p.velocity[0] = {1.0, 0.0, 0.0};
  p.velocity[1] = {-1.0, 0.0, 0.0};
  Box box;
  const double half = 2.0 * kRadius + s.wall_clearance;
  box.lo = {-half, -1e-3, -1e-3};
  box.hi = {half, 1e-3, 1e-3};
  EngineSettings es;
  es.time_step = 2e-9;  // ~1/60 of sqrt(m / k_el) for the stiffest (wall) contact
  es.skin = s.skin;
  es.history_retention = s.retention;
  return SscmEngine(std::move(p), box, pair, wall, es);
}

// Runs until the pair has opened and closed again (or `max_steps`), recording what the pair's
// contact history holds at each point.
Observed run(const Scenario& s, std::int64_t max_steps = 400000) {
  SscmEngine e = make_engine(s);
  Observed o;
  SscmHistory last_closed{};  // the history on the last closed step
  bool was_closed = false, opened = false;
  for (std::int64_t k = 0; k < max_steps; ++k) {
    e.step();
    const auto& cs = e.contacts();  // the one pair, while it is in the Verlet list
    const bool in_list = !cs.empty();
    const bool closed = in_list && cs.front().closed;
    if (was_closed && !closed && !opened) {
      opened = true;
      o.film_at_opening = last_closed.clay_thickness_change;
      o.force_at_opening = last_closed.max_normal_force;
    }
    if (opened && !closed) {
      const Particles& p = e.particles();
      const double gap = norm(p.position[0] - p.position[1]) - 2.0 * kRadius;
      if (gap > o.largest_gap) {
        o.largest_gap = gap;
        o.film_after_largest_gap = in_list ? cs.front().history.clay_thickness_change : 0.0;
      }
    }
    if (closed) last_closed = cs.front().history;
    if (opened && closed) {
      o.reclosed = true;
      o.film_at_reclosing = last_closed.clay_thickness_change;
      o.force_at_reclosing = last_closed.max_normal_force;
      break;
    }
    was_closed = closed;
  }
  o.film_resets = e.film_resets();
  return o;
}

TEST(HistoryRetention, FilmSurvivesAnOpeningWithinTheRetentionDistance) {
  const Observed o = run(Scenario{});
  ASSERT_GT(o.film_at_opening, 0.0);     // the film was compacted
  ASSERT_GT(o.largest_gap, 0.5e-6);      // the grains really parted ...
  ASSERT_LT(o.largest_gap, kRetention);  // ... but stayed within R
  ASSERT_TRUE(o.reclosed);
  EXPECT_EQ(o.film_after_largest_gap, o.film_at_opening);
  // On the first closed step the overlap is below dT: no force, the film as it was left.
  EXPECT_EQ(o.film_at_reclosing, o.film_at_opening);
  EXPECT_EQ(o.force_at_reclosing, o.force_at_opening);
  EXPECT_EQ(o.film_resets, 0);
}

TEST(HistoryRetention, ZeroRetentionIsTodaysResetOnOpening) {
  Scenario s;
  s.retention = 0.0;
  const Observed o = run(s);
  ASSERT_GT(o.film_at_opening, 0.0);
  ASSERT_TRUE(o.reclosed);
  EXPECT_EQ(o.film_after_largest_gap, 0.0);
  // A virgin film again: the first closed step compacts it from zero by far less than before.
  EXPECT_LT(o.film_at_reclosing, 0.5 * o.film_at_opening);
  EXPECT_EQ(o.film_resets, 1);
}

TEST(HistoryRetention, FilmIsGoneBeyondTheRetentionDistanceEvenInsideTheSkin) {
  Scenario s;
  s.wall_clearance = 4e-6;  // largest gap about 8 um > R, < skin = 4 R
  s.skin = 4.0 * kRetention;
  const Observed o = run(s);
  ASSERT_GT(o.film_at_opening, 0.0);
  ASSERT_GT(o.largest_gap, kRetention);
  ASSERT_LT(o.largest_gap, s.skin);
  ASSERT_TRUE(o.reclosed);
  EXPECT_EQ(o.film_after_largest_gap, 0.0);
  EXPECT_LT(o.film_at_reclosing, 0.5 * o.film_at_opening);
  EXPECT_EQ(o.film_resets, 1);
}

TEST(HistoryRetention, FilmIsGoneWhenThePairLeavesTheNeighbourListAndCountedOnce) {
  Scenario s;
  s.wall_clearance = 200e-6;  // grains fly apart far beyond the skin before a wall sends them back
  s.skin = kRetention;
  const Observed o = run(s, 60000);
  ASSERT_GT(o.film_at_opening, 0.0);
  ASSERT_GT(o.largest_gap, 3.0 * s.skin);
  EXPECT_FALSE(o.reclosed);
  EXPECT_EQ(o.film_after_largest_gap, 0.0);
  EXPECT_EQ(o.film_resets, 1);
}

TEST(HistoryRetention, SkinDoesNotMatterOnceItHoldsTheRetentionDistance) {
  for (double clearance : {1e-6, 4e-6}) {
    Scenario narrow, wide;
    narrow.wall_clearance = wide.wall_clearance = clearance;
    narrow.skin = kRetention;
    wide.skin = 5.0 * kRetention;
    const Observed a = run(narrow), b = run(wide);
    ASSERT_TRUE(a.reclosed);
    EXPECT_EQ(a.film_at_opening, b.film_at_opening);
    EXPECT_EQ(a.largest_gap, b.largest_gap);
    EXPECT_EQ(a.film_at_reclosing, b.film_at_reclosing);
    EXPECT_EQ(a.film_resets, b.film_resets);
  }
}

// A checkpoint taken while the pair is open with its film retained continues bitwise like the
// engine that wrote it (the open-but-retained state and the reset counter are in the stream).
TEST(HistoryRetention, CheckpointWhileOpenContinuesBitwise) {
  SscmEngine a = make_engine(Scenario{});
  std::int64_t k = 0;
  bool was_closed = false;
  for (; k < 400000; ++k) {  // run to the first opening
    a.step();
    const bool closed = !a.contacts().empty() && a.contacts().front().closed;
    if (was_closed && !closed) break;
    was_closed = closed;
  }
  ASSERT_FALSE(a.contacts().front().closed);
  ASSERT_TRUE(a.contacts().front().has_history);
  common::ByteWriter w;
  a.save(w);
  const std::vector<std::byte> bytes = w.take();
  common::ByteReader r(bytes);
  SscmEngine b = SscmEngine::load(r);
  common::ByteWriter again;  // every field read back: the loaded engine writes the same bytes
  b.save(again);
  EXPECT_EQ(again.take(), bytes);
  common::ByteReader other(bytes);  // an SSCM engine's record is not read as another law's
  try {
    (void)LinearEngine::load(other);
    ADD_FAILURE() << "an SSCM engine checkpoint was loaded into a linear engine";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("contact law 'sscm'"), std::string::npos) << e.what();
  }
  a.run(5000);
  b.run(5000);
  EXPECT_EQ(a.particles().position[0].x, b.particles().position[0].x);
  EXPECT_EQ(a.contacts().front().history.clay_thickness_change,
            b.contacts().front().history.clay_thickness_change);
  EXPECT_EQ(a.contacts().front().has_history, b.contacts().front().has_history);
  EXPECT_EQ(a.film_resets(), b.film_resets());
}

// Walls with a clay film ([walls] clay_film) keep it the same way. One grain hits the x-low wall at
// 1 m/s and bounces between it and the x-high wall, which stands w beyond the grain's touching
// position (both walls carry the film: one parameter set for walls); the low-wall contact opens by
// about w and closes again.
double wall_film_after_opening(double clearance, double retention, std::int64_t& resets) {
  SscmParams law = SscmParams::from_paper_units({.mu = 0.0});  // Table 1, 21.5 % row, frictionless
  law.K_IC = std::numeric_limits<double>::infinity();
  Particles p;
  p.add({kRadius + 0.25e-6, 0.0, 0.0}, kRadius, 2650.0);
  p.velocity[0] = {-1.0, 0.0, 0.0};
  Box box;
  box.lo = {0.0, -1e-3, -1e-3};
  box.hi = {2.0 * kRadius + clearance, 1e-3, 1e-3};
  EngineSettings es;
  es.time_step = 2e-9;
  es.skin = 2.0 * kRetention;
  es.history_retention = retention;
  SscmEngine e(std::move(p), box, law, law, es);
  bool was_closed = false, opened = false;
  double film_open = 0.0;
  for (std::int64_t k = 0; k < 400000; ++k) {
    e.step();
    const auto& list = e.wall_contacts(0);
    const bool closed = !list.empty() && list.front().closed;
    if (was_closed && !closed) opened = true;
    if (!closed && opened) film_open = list.empty() ? 0.0 : list.front().history.clay_thickness_change;
    if (opened && closed) break;
    was_closed = closed;
  }
  resets = e.film_resets();
  return film_open;
}

TEST(HistoryRetention, WallFilmSurvivesWithinTheRetentionDistanceAndIsGoneBeyond) {
  std::int64_t resets = -1;
  EXPECT_GT(wall_film_after_opening(1e-6, kRetention, resets), 0.0);  // gap ~1 um < R
  EXPECT_EQ(resets, 0);
  EXPECT_EQ(wall_film_after_opening(8e-6, kRetention, resets), 0.0);  // gap ~8 um > R
  EXPECT_GE(resets, 1);
  EXPECT_EQ(wall_film_after_opening(1e-6, 0.0, resets), 0.0);  // retention 0: reset on opening
  EXPECT_GE(resets, 1);
}

TEST(HistoryRetention, SkinBelowTheRetentionDistanceIsRefused) {
  Scenario s;
  s.skin = 0.5 * kRetention;
  try {
    (void)make_engine(s);
    FAIL() << "a skin below the retention distance was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("history retention distance"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace dem::test
