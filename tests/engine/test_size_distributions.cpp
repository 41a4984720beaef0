// Owns: checks of the grain-size distributions (particles.distribution): each draw follows its distribution
// (binomial counts, the truncated normal's moments by quadrature, one diameter), uniform is the draw of before,
// the keys resolve and read back, the cell list and the dt guard follow the extremes, reinserted grains keep
// their diameter, and a bidisperse and a monodisperse silo fill and drain. Not here: the bad-input rows
// (tests/cli/test_bad_input.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <vector>

#include "core/config.hpp"
#include "core/particle_sizes.hpp"
#include "engine/insertion.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/run_outputs.hpp"
#include "support/small_silo.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

SimConfig small_silo_with(const std::vector<std::string>& sets) {
  SimConfig cfg = test::small_silo();
  for (const auto& s : sets) apply_override(cfg, s);
  cfg.validate();
  return cfg;
}

std::vector<double> draws(const SimConfig& cfg, int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> d(n);
  for (double& x : d) x = draw_diameter(cfg, rng);
  return d;
}

// The truncated normal's first two moments by Simpson's rule over [lo, hi] (the oracle the draws and
// mean_diameter are held to; 4000 intervals: error ~1e-13).
struct Moments {
  double mass, mean, sd;
};
Moments truncated_normal(double mu, double sd, double lo, double hi) {
  constexpr int kIntervals = 4000;
  const double h = (hi - lo) / kIntervals;
  double m0 = 0, m1 = 0, m2 = 0;
  for (int k = 0; k <= kIntervals; ++k) {
    const double x = lo + k * h, w = (k == 0 || k == kIntervals) ? 1 : (k % 2 ? 4 : 2);
    const double f = std::exp(-0.5 * (x - mu) * (x - mu) / (sd * sd)) / (sd * std::sqrt(2 * std::numbers::pi));
    m0 += w * f, m1 += w * f * x, m2 += w * f * x * x;
  }
  m0 *= h / 3, m1 *= h / 3, m2 *= h / 3;
  const double mean = m1 / m0;
  return {m0, mean, std::sqrt(m2 / m0 - mean * mean)};
}

TEST(SizeDistributions, UniformIsTheDrawOfBeforeBitForBit) {
  const SimConfig cfg = small_silo_with({"particles.distribution=uniform"});
  Rng a(11), b(11);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(draw_diameter(cfg, a), b.uniform(0.9, 1.1)) << "draw " << k;
  EXPECT_EQ(a.state(), b.state());  // one uniform per grain, so the positions drawn after it are those of before
  EXPECT_EQ(mean_diameter(cfg), 1.0);
}

TEST(SizeDistributions, BidisperseCountsAreBinomialInTheNumberFraction) {
  const double f = 0.3;
  const SimConfig cfg = small_silo_with({"particles.distribution=bidisperse", "particles.diameter_small=0.8",
                                         "particles.diameter_large=1.2", "particles.fraction_small=0.3"});
  const int n = 20000;
  int small = 0;
  for (double d : draws(cfg, n, 5)) {
    ASSERT_TRUE(d == 0.8 || d == 1.2) << d;
    small += d == 0.8;
  }
  EXPECT_NEAR(small, f * n, 4.0 * std::sqrt(n * f * (1 - f)));  // 4 binomial sigmas (~260)
  EXPECT_DOUBLE_EQ(mean_diameter(cfg), 0.3 * 0.8 + 0.7 * 1.2);
  for (const char* all : {"0", "1"}) {  // the fraction's ends: one kind only
    SimConfig c = cfg;
    apply_override(c, std::string("particles.fraction_small=") + all);
    const double only = all[0] == '0' ? 1.2 : 0.8;
    for (double d : draws(c, 500, 6)) ASSERT_EQ(d, only);
  }
}

TEST(SizeDistributions, GaussianIsTheNormalTruncatedToTheMinAndMax) {
  // An asymmetric window (-1 sd, +2.67 sd) so the truncation moves the mean: 1.0 -> ~1.044.
  const double mu = 1.0, sd = 0.15, lo = 0.85, hi = 1.4;
  const SimConfig cfg = small_silo_with({"particles.distribution=gaussian", "particles.gaussian_mean=1.0",
                                         "particles.gaussian_sd=0.15", "particles.diameter_min=0.85",
                                         "particles.diameter_max=1.4"});
  const Moments want = truncated_normal(mu, sd, lo, hi);
  const int n = 40000;
  const std::vector<double> d = draws(cfg, n, 9);
  double s1 = 0, s2 = 0;
  int below_mu = 0;
  for (double x : d) {
    ASSERT_GE(x, lo);
    ASSERT_LE(x, hi);
    s1 += x, s2 += x * x, below_mu += x < mu;
  }
  const double mean = s1 / n, sample_sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, want.mean, 4.0 * want.sd / std::sqrt(n));  // 4 standard errors (~0.0024)
  EXPECT_NEAR(sample_sd, want.sd, 0.015 * want.sd);           // ~4 standard errors of an sd at n = 40000
  // The shape, not only two moments: the share below mu is (Phi(0) - Phi(a)) / Z.
  const double p_below = truncated_normal(mu, sd, lo, mu).mass / want.mass;
  EXPECT_NEAR(below_mu, p_below * n, 4.0 * std::sqrt(n * p_below * (1 - p_below)));
  EXPECT_NEAR(mean_diameter(cfg), want.mean, 1e-9);
  EXPECT_NEAR(gaussian_acceptance(cfg), want.mass, 1e-9);
  EXPECT_GT(want.mean, mu + 0.04);  // the window does move it
  const std::vector<double> again = draws(cfg, 100, 9);
  EXPECT_TRUE(std::equal(again.begin(), again.end(), d.begin()));  // deterministic from the seed
}

TEST(SizeDistributions, MonodisperseIsOneDiameterWithoutADraw) {
  const SimConfig cfg = small_silo_with({"particles.distribution=monodisperse", "particles.diameter=1.2"});
  EXPECT_EQ(cfg.particles_diameter_min, 1.2);
  EXPECT_EQ(cfg.particles_diameter_max, 1.2);
  Rng rng(3);
  const ParticleArrays p = random_fill(cfg, rng);
  ASSERT_EQ(p.size(), 200u);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.radius[i], 0.6);
  Rng a(4), b(4);
  draw_diameter(cfg, a);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(mean_diameter(cfg), 1.2);
}

TEST(SizeDistributions, BidisperseBoundsResolveAndReadBack) {
  SimConfig cfg = parse_config(
      "[particles]\ncount = 200\ndistribution = \"bidisperse\"\ndiameter_small = 0.9\ndiameter_large = 1.3\n", "t");
  EXPECT_EQ(cfg.particles_diameter_min, 0.9);
  EXPECT_EQ(cfg.particles_diameter_max, 1.3);
  EXPECT_EQ(max_diameter(cfg), 1.3);
  const SimConfig back = parse_config(cfg.to_toml(), "config.toml");  // the resolved file reads back as itself
  EXPECT_EQ(back.to_toml(), cfg.to_toml());
  apply_override(cfg, "particles.diameter_large=1.5");  // a --set or a study sweep re-resolves
  EXPECT_EQ(cfg.particles_diameter_max, 1.5);
  EXPECT_THROW(apply_override(cfg, "particles.diameter_max=1.1"), ConfigError);  // set from diameter_large
  EXPECT_THROW(parse_config("[particles]\ndistribution = \"monodisperse\"\ndiameter_min = 1.2\n", "t"), ConfigError);
}

TEST(SizeDistributions, DtGuardUsesTheSmallestDiameter) {
  SimConfig uniform_small = test::small_silo();
  uniform_small.particles_diameter_min = 0.6;  // t_c of two d = 0.6 disks, the formula's own case
  const SimConfig bi = small_silo_with({"particles.distribution=bidisperse", "particles.diameter_small=0.6",
                                        "particles.diameter_large=1.5"});
  EXPECT_EQ(bi.collision_time_smallest_pair(), uniform_small.collision_time_smallest_pair());
  // t_c scales with d (m ~ d^2, t_c ~ sqrt(m)): 0.6 / 0.9 of the default's.
  EXPECT_NEAR(bi.collision_time_smallest_pair() / test::small_silo().collision_time_smallest_pair(), 0.6 / 0.9, 1e-12);
  SimConfig fine = test::small_silo();
  fine.time_dt = 1.5e-4;  // t_c/11.8 for d = 0.9, t_c/7.9 for d = 0.6
  EXPECT_NO_THROW(fine.validate());
  SimConfig coarse = bi;
  coarse.time_dt = 1.5e-4;
  try {
    coarse.validate();
    ADD_FAILURE() << "dt = 1.5e-4 accepted for a pair of d = 0.6";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("time.dt"), std::string::npos) << e.what();
  }
}

// Every touching pair of a settled bidisperse pile with a large ratio (2) is in the half neighbour list: the
// cell size follows diameter_large, not the uniform default's 1.1.
TEST(SizeDistributions, NeighbourListHoldsEveryContactOfABidispersePile) {
  SimConfig cfg = small_silo_with({"particles.distribution=bidisperse", "particles.diameter_small=0.7",
                                   "particles.diameter_large=1.4", "particles.fraction_small=0.5"});
  Simulation sim(cfg);
  settle_fill(sim, true);
  const ParticleArrays& p = sim.particles();
  const NeighborList& nl = sim.neighbor_list();
  std::set<std::pair<uint32_t, uint32_t>> listed;
  for (uint32_t i = 0; i + 1 < nl.offsets.size(); ++i)
    for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k)
      listed.insert(std::minmax(i, nl.neighbors[k]));
  int contacts = 0, large_pairs = 0;
  for (uint32_t i = 0; i < p.size(); ++i)
    for (uint32_t j = i + 1; j < p.size(); ++j)
      if (std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]) < p.radius[i] + p.radius[j]) {
        ++contacts;
        large_pairs += p.radius[i] == 0.7 && p.radius[j] == 0.7;
        EXPECT_TRUE(listed.count({i, j})) << "contact " << p.id[i] << "-" << p.id[j] << " not in the list";
      }
  EXPECT_GT(contacts, 200);
  EXPECT_GT(large_pairs, 20);
}

TEST(SizeDistributions, ReinsertedGrainsKeepTheirDiameter) {
  SimConfig cfg = small_silo_with({"particles.distribution=bidisperse", "silo.orifice_width=8"});
  Simulation sim(cfg);
  settle_fill(sim, true);
  std::map<int32_t, std::pair<double, double>> size_of;  // id -> (radius, mass) before the opening
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    size_of[sim.particles().id[i]] = {sim.particles().radius[i], sim.particles().mass[i]};
  sim.open_orifice();
  for (int k = 0; k < 40000; ++k) sim.step();
  const ParticleArrays& p = sim.particles();
  int reinserted = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.radius[i], size_of.at(p.id[i]).first) << "grain " << p.id[i];
    EXPECT_EQ(p.mass[i], size_of.at(p.id[i]).second) << "grain " << p.id[i];
    reinserted += p.reinserted[i];
  }
  EXPECT_GT(reinserted, 10) << "the small silo at D = 8 should drain some grains in 4 time units";
}

// A whole member (fill, opening, transient, recorded) of each, through run_member: it settles, drains, and
// summary.json records the number mean diameter (the gaussian's by quadrature).
TEST(SizeDistributions, BidisperseAndMonodisperseSilosFillAndDrain) {
  struct Case {
    std::vector<std::string> sets;
    double mean;
  };
  const Case cases[] = {
      {{"particles.distribution=bidisperse", "particles.fraction_small=0.25"}, 0.25 * 0.84 + 0.75 * 1.16},
      {{"particles.distribution=monodisperse"}, 1.0},
      {{"particles.distribution=gaussian", "particles.diameter_min=0.8", "particles.diameter_max=1.3"},
       truncated_normal(1.0, 0.1, 0.8, 1.3).mean},
      {{}, 1.0},
  };
  for (const Case& c : cases) {
    const SimConfig cfg = small_silo_with(c.sets);
    const auto dir = test::fresh_dir("size_dist_" + cfg.particles_distribution);
    const nlohmann::json s = test::run_quiet(cfg, dir);
    EXPECT_GT(s["exits_recorded"].get<int>(), 10) << cfg.particles_distribution;
    EXPECT_NEAR(s["mean_diameter"].get<double>(), c.mean, 1e-9) << cfg.particles_distribution;
    std::filesystem::remove_all(dir);
  }
}

// Through the command line: a bidisperse run stopped in its recorded phase resumes from the checkpoint, whose
// embedded config (diameter_min/max resolved to 0.84 and 1.16) reads back, to the uninterrupted run's state.
TEST(SizeDistributions, BidisperseRunResumesBitForBit) {
  const auto dir = test::fresh_dir("size_dist_resume");
  std::filesystem::create_directories(dir);
  std::string text = test::kSmallSilo;
  text.replace(text.find("count = 200\n"), 12, "count = 200\ndistribution = \"bidisperse\"\n");
  std::ofstream(dir / "bi.toml") << text;
  const std::string cfg = (dir / "bi.toml").string();
  ASSERT_EQ(test::run_silodem("run " + cfg + " --out " + (dir / "full").string()).status, 0);
  const nlohmann::json full = test::read_json(dir / "full" / "summary.json");
  const int64_t stop = full["fill_steps"].get<int64_t>() + 20000 + 10000;  // halfway through the recording
  const auto part = dir / "part";
  EXPECT_EQ(test::run_silodem("run " + cfg + " --out " + part.string() + " --stop-at-step " + std::to_string(stop)).status, 3);
  const test::CommandResult resumed = test::run_silodem("run --resume " + part.string());
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(test::read_json(part / "summary.json")["state_hash"], full["state_hash"]);
  EXPECT_EQ(test::read_json(part / "summary.json")["mean_diameter"], 1.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dem
