// Owns: the fill's progress estimate (FillEstimate, run/fill.hpp) replayed on kinetic-energy curves shaped like a
// measured drop fill (fall, landing, slow settling), shorter and longer than the expected length.
// Not here: the fill loop itself (the run tests), the expected length's calibration (study plan tests).
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "run/fill.hpp"

namespace dem {
namespace {

SimConfig drop_fill() {
  SimConfig cfg;
  cfg.fill_protocol = "drop";
  cfg.particles_count = 10920;
  cfg.fill_ke_threshold = 1e-4;
  return cfg;
}

// Mean kinetic energy at fill step k of a pile that settles at step `end`: a free fall to a peak of 18 at
// step 1e5, landed (0.05) by 1.4e5, then exponential settling that crosses 1e-4 exactly at `end`, with a bump
// (a small avalanche) every 15000 steps.
double energy(int64_t k, int64_t end) {
  if (k <= 100000) return 18.0 * std::pow(static_cast<double>(k) / 1e5, 2) + 1e-3;
  if (k <= 140000) return 18.0 * std::exp(-static_cast<double>(k - 100000) / 40000.0 * std::log(18.0 / 0.05));
  const double rate = std::log(0.05 / 1e-4) / static_cast<double>(end - 140000);
  const double bump = (k / 1000) % 15 == 0 ? 3.0 : 1.0;
  return 0.05 * std::exp(-rate * static_cast<double>(k - 140000)) * bump * 0.999;
}

struct Replay {
  double max_drop = 0.0;       // largest fall of the shown fraction between two checks
  double max_before_end = 0;   // largest fraction shown before the pile settled
  double worst_late_error = 0; // |estimated total / actual - 1| over the last third of the fill
};

Replay replay(int64_t end) {
  const SimConfig cfg = drop_fill();
  FillEstimate est(cfg);
  Replay r;
  double last = 0.0;
  for (int64_t k = cfg.fill_check_every; k < end; k += cfg.fill_check_every) {
    est.observe(k, energy(k, end));
    const double total = static_cast<double>(k + est.to_go(k));
    const double shown = static_cast<double>(k) / total;
    r.max_drop = std::max(r.max_drop, last - shown);
    r.max_before_end = std::max(r.max_before_end, shown);
    if (3 * k >= 2 * end) r.worst_late_error = std::max(r.worst_late_error, std::fabs(total / end - 1.0));
    last = shown;
  }
  return r;
}

TEST(FillEstimate, AShorterFillThanExpectedIsPacedByTheExpectedLength) {
  const int64_t expected = expected_fill_steps(drop_fill());
  ASSERT_GT(expected, 250000);  // the calibrated drop fill at N = 10920
  const Replay r = replay(expected * 85 / 100);
  EXPECT_LT(r.max_before_end, 1.0);       // never 100 % before the end
  EXPECT_GT(r.max_before_end, 0.8);       // and near it at the end
  EXPECT_LT(r.max_drop, 0.1);             // an avalanche may set it back a little, never far
  EXPECT_LT(r.worst_late_error, 0.2);
}

TEST(FillEstimate, ALongerFillThanExpectedIsPacedByItsEnergyOnceLanded) {
  const int64_t expected = expected_fill_steps(drop_fill());
  const int64_t end = expected * 14 / 10;
  const Replay r = replay(end);
  EXPECT_LT(r.max_before_end, 1.0);
  EXPECT_LT(r.worst_late_error, 0.2) << "the decay since the landing extrapolated to the threshold";
  EXPECT_LT(r.max_drop, 0.1) << "no large jump back once past the expected length";
}

TEST(FillEstimate, NeverBelowTheSchedulesMinimum) {
  SimConfig cfg = drop_fill();
  cfg.fill_min_steps = 500000;
  FillEstimate est(cfg);
  est.observe(1000, 1e-6);  // already below the threshold, but the schedule says not before 500000
  EXPECT_EQ(est.to_go(1000), 499000);
}

TEST(FillEstimate, AnEnergyOfZeroBeforeTheMinimumGivesAFiniteEstimate) {
  SimConfig cfg = drop_fill();
  cfg.fill_min_steps = 400000;
  FillEstimate est(cfg);
  est.observe(1000, 10.0);
  est.observe(2000, 0.01);  // landed
  est.observe(3000, 0.0);   // at rest before the schedule allows settling
  est.observe(4000, 1.0);   // disturbed again
  EXPECT_EQ(est.to_go(4000), 396000);  // the schedule's minimum; the zero energy gives no rate
}

}  // namespace
}  // namespace dem
