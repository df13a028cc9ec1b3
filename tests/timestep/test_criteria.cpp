#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "tidesph/timestep/criteria.hpp"

namespace tidesph::timestep {
namespace {

Candidates bounds(double t1, double t2, double t3, double t4) {
  return {Candidate{t1, 1}, Candidate{t2, 2}, Candidate{t3, 3}, Candidate{t4, 4}, Candidate{}};
}

TEST(TimeStep, SmallestCriterionWinsAndIsNamed) {
  const Constants c;
  const StepChoice s = choose_step(bounds(0.5, 0.2, 0.03, 0.04), c, 0.1, 0.0, 10.0);
  EXPECT_EQ(s.dt, 0.03);
  EXPECT_EQ(s.limiter, Limiter::dT3);
  EXPECT_EQ(s.particle, 3u);
}

TEST(TimeStep, GrowthIsCappedAtDtgmaxTimesPreviousStep) {
  const Constants c;  // DTGMAX = 1.05 (thesis 3.4.5)
  const StepChoice s = choose_step(bounds(1, 1, 1, 1), c, 0.02, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(s.dt, 0.021);
  EXPECT_EQ(s.limiter, Limiter::cap);
}

TEST(TimeStep, FirstStepIsBoundedByTheInitialStep) {
  Constants c;
  c.initial = 0.01;
  EXPECT_EQ(choose_step(bounds(1, 1, 1, 1), c, 0.0, 0.0, 10.0).limiter, Limiter::initial);
  EXPECT_EQ(choose_step(bounds(1, 1, 1, 1), c, 0.0, 0.0, 10.0).dt, 0.01);
  EXPECT_EQ(choose_step(bounds(1, 0.004, 1, 1), c, 0.0, 0.0, 10.0).dt, 0.004);
}

TEST(TimeStep, LastStepLandsOnTheEndTime) {
  const Constants c;
  const StepChoice s = choose_step(bounds(1, 1, 1, 1), c, 0.1, 9.95, 10.0);
  EXPECT_EQ(s.limiter, Limiter::end);
  EXPECT_DOUBLE_EQ(9.95 + s.dt, 10.0);
  // What the criteria chose before landing (the cap, 1.05 * 0.1) is kept: a run extended past
  // this end grows from it, not from the landing sliver.
  EXPECT_DOUBLE_EQ(s.proposed, 0.105);
  EXPECT_EQ(choose_step(bounds(1, 1, 1, 1), c, 0.1, 0.0, 10.0).proposed, 0.1 * 1.05);
}

// Two particles and constants whose docs/physics.md §6 terms are easy to work out by hand: particle
// 7's are dT1 0.15, dT2 0.08, dT3 0.07, dT4 0.04; particle 8's 0.3, 0.03, 0.09, 0.02.
struct TwoParticles : ::testing::Test {
  Constants c;
  const std::vector<ParticleId> id{7, 8};
  const std::vector<double> rho{4.0, 1.0}, h{0.2, 0.3}, cs{0.5, 2.0}, approach{0.7, 0.9},
      sep{0.05, 0.1};
  const double G = 3 * M_PI / 32;
  TwoParticles() {
    c.fffl = 0.3;
    c.fhcc = 0.2;
    c.frcv = 0.1;
    c.fhcv = 0.4;
  }
  LocalFields fields(std::span<const double> external = {}) const {
    return {id, rho, h, cs, approach, sep, external};
  }
};

TEST_F(TwoParticles, LocalCandidatesFollowSpecSix) {
  const Candidates k = local_candidates(fields(), c, G);
  // dT1 = FFFL sqrt(rho0 / rho_max) when G = 3 pi / 32.
  EXPECT_NEAR(k[0].dt, 0.3 * std::sqrt(1.0 / 4.0), 1e-15);
  EXPECT_EQ(k[0].particle, 7u);
  EXPECT_NEAR(k[1].dt, 0.2 * 0.3 / 2.0, 1e-15);  // min h / c_s is particle 8's
  EXPECT_EQ(k[1].particle, 8u);
  EXPECT_NEAR(k[2].dt, 0.1 * 0.7, 1e-15);
  // dT4 = FHCV separation / c_s: 0.4 * 0.05 / 0.5 = 0.04 for 7, 0.4 * 0.1 / 2 = 0.02 for 8.
  EXPECT_NEAR(k[3].dt, 0.02, 1e-15);
  EXPECT_EQ(k[3].particle, 8u);
}

TEST(TimeStep, NbodyModeHasNoSoundSpeedBounds) {
  const Constants c;
  const std::vector<ParticleId> id{1};
  const std::vector<double> rho{1.0}, h{0.2}, cs{0.0},
      approach{std::numeric_limits<double>::infinity()}, sep{0.01};
  const Candidates k = local_candidates({id, rho, h, cs, approach, sep, {}}, c, 1.0);
  EXPECT_TRUE(std::isinf(k[1].dt));
  EXPECT_TRUE(std::isinf(k[2].dt));
  EXPECT_TRUE(std::isinf(k[3].dt));
  EXPECT_TRUE(std::isfinite(k[0].dt));
}

TEST(TimeStep, CombineTakesTheMinimumAndBreaksTiesBySmallerId) {
  Candidates a = bounds(1, 2, 3, 4), b = bounds(1, 1, 5, 4);
  b[0].particle = 0;
  const Candidates c = combine(a, b);
  EXPECT_EQ(c[0].particle, 0u);
  EXPECT_EQ(c[1].dt, 1.0);
  EXPECT_EQ(c[2].dt, 3.0);
  EXPECT_EQ(combine(b, a)[0].particle, 0u);
}

TEST_F(TwoParticles, ParticleStepIsTheSmallestOfItsOwnTerms) {
  // With an external bound fext * 0.5 = 0.025 for 7 (0.5 for 8), each particle takes its own
  // smallest term.
  c.fext = 0.05;
  const std::vector<double> ext{0.5, 10.0};
  EXPECT_NEAR(particle_step(fields(), 0, c, G), 0.04, 1e-15);
  EXPECT_NEAR(particle_step(fields(), 1, c, G), 0.02, 1e-15);
  EXPECT_NEAR(particle_step(fields(ext), 0, c, G), 0.025, 1e-15);
  EXPECT_NEAR(particle_step(fields(ext), 1, c, G), 0.02, 1e-15);
}

TEST(TimeStep, LevelIsTheShallowestWhoseStepFitsTheBound) {
  // base / 2^k <= bound: 1 fits 1 at level 0; 0.3 needs 0.25 (level 2); a bound above the base
  // stays at 0; `shallowest` is a floor; no level fits a bound under base / 2^40.
  EXPECT_EQ(level_for(1.0, 1.0), 0);
  EXPECT_EQ(level_for(1.0, 0.3), 2);
  EXPECT_EQ(level_for(1.0, 0.25), 2);
  EXPECT_EQ(level_for(1.0, 0.2499), 3);
  EXPECT_EQ(level_for(1.0, 5.0), 0);
  EXPECT_EQ(level_for(1.0, 5.0, 3), 3);
  EXPECT_EQ(level_for(1.0, std::ldexp(1.0, -40)), deepest_level);
  EXPECT_EQ(level_for(1.0, std::ldexp(0.9, -40)), deepest_level + 1);
}

TEST(TimeStep, NextLevelGrowsOneLevelAtMostAndOnlyWhereAligned) {
  const std::int64_t quarter = ticks_per_base / 4, eighth = ticks_per_base / 8;
  // At a quarter of the base, a level-3 particle (steps of base / 8) whose bound now allows the
  // whole base may go to level 2 (base / 4: a quarter is a multiple of it), not further.
  EXPECT_EQ(next_level(1.0, 10.0, 3, quarter), 2);
  // At three eighths it cannot: base / 4 does not divide 3/8, so it stays at base / 8.
  EXPECT_EQ(next_level(1.0, 10.0, 3, 3 * eighth), 3);
  // At the start of the base, anything: level 0 is at most one above level 1.
  EXPECT_EQ(next_level(1.0, 10.0, 1, 0), 0);
  // A falling bound deepens it whatever the alignment (any finer step divides the tick).
  EXPECT_EQ(next_level(1.0, 0.01, 3, 3 * eighth), 7);
  // Every step it is given ends within the base, on a multiple of itself.
  for (int previous = 0; previous <= 6; ++previous)
    for (std::int64_t tick = eighth; tick < ticks_per_base; tick += eighth) {
      const int k = next_level(1.0, 0.3, previous, tick);
      const std::int64_t step = ticks_per_base >> k;
      EXPECT_EQ(tick % step, 0);
      EXPECT_LE(tick + step, ticks_per_base);
      EXPECT_LE(std::ldexp(1.0, -k), 0.3);
      EXPECT_GE(k, previous - 1);
    }
}

}  // namespace
}  // namespace tidesph::timestep
