// Owns: the reduced study's steady state: its transient (configs/quick-study.toml) ends after the outlet rate
// has settled, so a member's recorded discharge has no trend: the rate over the first half of the recording
// equals that over the second half within 3 standard errors. Not here: the rate's value (the figures).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/csv.hpp"
#include "core/io.hpp"
#include "ensemble/study.hpp"
#include "run/run_driver.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

constexpr int kBatches = 10;  // [1] batch means per half (the s.e. of a half's rate)

struct Rate {
  double mean, se;  // [grains per unit time]
};

// Exits per unit time in [t0, t1) from the exit times, with the standard error of kBatches batch means.
Rate rate_between(const std::vector<double>& t, double t0, double t1) {
  std::vector<double> batch(kBatches, 0.0);
  const double w = (t1 - t0) / kBatches;
  for (double x : t)
    if (x >= t0 && x < t1) batch[std::min(kBatches - 1, static_cast<int>((x - t0) / w))] += 1.0 / w;
  const double mean = std::accumulate(batch.begin(), batch.end(), 0.0) / kBatches;
  double var = 0.0;
  for (double b : batch) var += (b - mean) * (b - mean);
  return {mean, std::sqrt(var / (kBatches - 1) / kBatches)};
}

// |first half - second half| in standard errors of the difference.
double trend_in_se(const std::vector<double>& t, double t0, double t1) {
  const Rate a = rate_between(t, t0, 0.5 * (t0 + t1)), b = rate_between(t, 0.5 * (t0 + t1), t1);
  return std::fabs(a.mean - b.mean) / std::sqrt(a.se * a.se + b.se * b.se);
}

// The study's H = 25 case (N = 1075, D = 14, the quickest to run), one member with the study's transient and
// recording. discharge.csv lists every exit since the opening, so the same run also shows that the check has
// teeth: recording from the opening takes in the onset and fails it. (From t = 2, the old transient, the
// first half's rate is 33 +- 5 against 49 +- 2: 2.7 s.e., so 5 time units of recording barely see it.)
TEST(SteadyState, QuickStudyRecordsNoTrendInTheDischarge) {
  const StudyPlan plan = load_study(test::source_path("configs/quick-study.toml"));
  const StudyCase* smallest = nullptr;
  const auto cases = plan.cases();
  for (const auto& c : cases)
    if (!smallest || c.particles < smallest->particles) smallest = &c;
  ASSERT_NE(smallest, nullptr);
  const SimConfig cfg = plan.case_config(*smallest);
  const auto dir = test::fresh_dir("steady_state");
  RunOptions o;
  o.quiet = true;
  o.checkpoints = false;
  run_member(cfg, dir, o, {});
  std::vector<double> t;  // exit times since the opening [sqrt(d/g)]
  const std::string csv = read_file(dir / "discharge.csv");
  std::size_t pos = csv.find('\n') + 1;  // header
  while (pos < csv.size()) {
    t.push_back(std::stod(csv.substr(pos, csv.find(',', pos) - pos)));
    pos = csv.find('\n', pos) + 1;
    if (pos == 0) break;
  }
  const double t_rec = static_cast<double>(cfg.run_transient_steps) * cfg.time_dt;
  const double t_end = t_rec + static_cast<double>(cfg.run_steps) * cfg.time_dt;
  ASSERT_GT(t.size(), 100u) << "the silo must drain";
  EXPECT_LT(trend_in_se(t, t_rec, t_end), 3.0) << "the recorded discharge [" << t_rec << ", " << t_end << ") has a trend";
  EXPECT_GT(trend_in_se(t, 0.0, t_end - t_rec), 3.0) << "the check must see the onset without a transient";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dem
