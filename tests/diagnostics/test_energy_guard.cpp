#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "tidesph/diagnostics/energy_guard.hpp"

namespace tidesph::diagnostics {
namespace {

TEST(EnergyGuard, StopsWhenTheRiseOverTheLowestStateExceedsFactorTimesTheScale) {
  EnergyGuard guard(0.5);
  EXPECT_FALSE(guard.observe(0.0, -1.0, 4.0));
  // Falling energy (viscosity; absorption is booked in E) moves the low mark, never stops.
  EXPECT_FALSE(guard.observe(0.1, -1.5, 3.0));
  EXPECT_DOUBLE_EQ(guard.largest_ratio(), 0.0);
  // A rise of 1.4 over -1.5, judged against max(S_low 3, S_prev 3): 0.467, under 0.5. This
  // state's own scale (100) does not count: in a one-step runaway it holds the runaway.
  EXPECT_FALSE(guard.observe(0.2, -0.1, 100.0));
  EXPECT_NEAR(guard.largest_ratio(), 1.4 / 3.0, 1e-15);
  // Now S_prev = 100: a rise of 30 is 0.3 of it (the largest ratio stays 0.467).
  EXPECT_FALSE(guard.observe(0.3, 28.5, 2.0));
  EXPECT_NEAR(guard.largest_ratio(), 1.4 / 3.0, 1e-15);
  // S_prev = 2, S_low = 3: a rise of 1.6 is 0.533 > 0.5, and the diagnosis names the figures.
  const std::optional<std::string> rise = guard.observe(0.4, 0.1, 2.0);
  ASSERT_TRUE(rise);
  EXPECT_NE(rise->find("t = 0.4"), std::string::npos) << *rise;
  EXPECT_NE(rise->find("energy scale 3 "), std::string::npos) << *rise;
  EXPECT_NE(rise->find("lowest value -1.5 (t = 0.1)"), std::string::npos) << *rise;
  EXPECT_NE(rise->find("time.energy_guard = 0.5"), std::string::npos) << *rise;
  EXPECT_NEAR(guard.largest_ratio(), 1.6 / 3.0, 1e-15);
}

TEST(EnergyGuard, ARunawayThatGrowsSlowlyIsCaughtOnceItsEnergyLeadsTheScale) {
  // A particle whose kinetic energy 0.1 grows by 1.2 a step from nothing (E rises by what it
  // gains; the rest of the scale is 1): the rise 0.1 (1.2^n - 1) against S_prev
  // 1 + 0.1 * 1.2^(n-1) tends to 1.2, so however slow the growth the guard fires once the
  // runaway's energy is of the order of the rest.
  EnergyGuard guard(0.5);
  double kinetic = 0.1;
  EXPECT_FALSE(guard.observe(0.0, 0.0, 1.0 + kinetic));
  int step = 0;
  std::optional<std::string> rise;
  while (!rise && step < 100) {
    ++step;
    kinetic *= 1.2;
    rise = guard.observe(step, kinetic - 0.1, 1.0 + kinetic);
  }
  ASSERT_TRUE(rise);
  // 0.1 (1.2^n - 1) > 0.5 max(1.1, 1 + 0.1 * 1.2^(n-1)) first at n = 13 (0.513; n = 12 gives
  // 0.454), worked out apart from the code.
  EXPECT_EQ(step, 13);
}

TEST(EnergyGuard, ItsMemoryCarriesTheVerdictAcrossARestart) {
  // A guard rebuilt from another's memory (what a checkpoint keeps) judges the next state as
  // the first would: here a rise of 1.6 over the low mark -1.5, against max(S_low 3, S_prev 2).
  EnergyGuard first(0.5);
  EXPECT_FALSE(first.observe(0.0, -1.5, 3.0));
  EXPECT_FALSE(first.observe(0.1, -1.0, 2.0));
  EnergyGuard restarted(0.5, first.memory());
  EXPECT_NEAR(restarted.largest_ratio(), 0.5 / 3.0, 1e-15);
  EXPECT_TRUE(first.observe(0.2, 0.1, 2.0));
  EXPECT_TRUE(restarted.observe(0.2, 0.1, 2.0));
  // A fresh one instead takes that state as its low mark.
  EXPECT_FALSE(EnergyGuard(0.5).observe(0.2, 0.1, 2.0));
}

TEST(EnergyGuard, ANonFiniteEnergyIsADiagnosisUnlessOff) {
  EnergyGuard guard(0.5);
  EXPECT_FALSE(guard.observe(0.0, -1.0, 2.0));
  const std::optional<std::string> nan = guard.observe(0.1, std::nan(""), 2.0);
  ASSERT_TRUE(nan);
  EXPECT_NE(nan->find("is nan"), std::string::npos) << *nan;
  EXPECT_TRUE(guard.observe(0.1, -1.0, HUGE_VAL));
  EXPECT_FALSE(EnergyGuard(0.0).observe(0.0, std::nan(""), 1.0));
}

TEST(EnergyGuard, ZeroFactorOnlyMeasures) {
  EnergyGuard guard(0.0);
  EXPECT_FALSE(guard.observe(0.0, 0.0, 1.0));
  EXPECT_FALSE(guard.observe(1.0, 1e6, 1.0));
  EXPECT_DOUBLE_EQ(guard.largest_ratio(), 1e6);
}

TEST(EnergyGuard, NoEnergyScaleNoVerdict) {
  // A state with nothing moving, pulling or pressing (one particle at rest, no pressure) has
  // no scale against which to judge a rise: the next state becomes the low mark.
  EnergyGuard guard(0.5);
  EXPECT_FALSE(guard.observe(0.0, 0.0, 0.0));
  EXPECT_FALSE(guard.observe(1.0, 5.0, 5.0));
  EXPECT_DOUBLE_EQ(guard.largest_ratio(), 0.0);
  EXPECT_FALSE(guard.observe(2.0, 7.0, 5.0));
  EXPECT_NEAR(guard.largest_ratio(), 0.4, 1e-15);
  EXPECT_TRUE(guard.observe(3.0, 8.0, 5.0));
}

}  // namespace
}  // namespace tidesph::diagnostics
