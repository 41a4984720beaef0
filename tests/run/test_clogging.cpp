// Owns: tests of clogging (run/clog_detector.hpp, run/avalanches.hpp, analysis/avalanche_merge.hpp): a clog is
// declared in a silo with D ~ 2 d (a hand-built arch, and a full run with the tangential spring k_t = 2/7 k_n) and
// not in a freely flowing one, the kick restarts the flow (a negligible one does not), avalanche sizes sum to the
// exits, statistics and pooling, bitwise resume (also in the middle of a clog), the [clog] keys' checks.
// Not here: the checkpoint format's own tests (test_checkpoint.cpp).
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/avalanche_merge.hpp"
#include "core/io.hpp"
#include "run/avalanches.hpp"
#include "run/checkpoint.hpp"
#include "run/clog_detector.hpp"
#include "run/run_driver.hpp"
#include "support/run_outputs.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// A narrow silo that settles in ~0.2 s; clogging on, a 0.5 sqrt(d/g) window (the test's clogs come quickly).
constexpr const char* kClogSilo = R"(
[silo]
width = 12.0
orifice_width = 2.0
exit_depth = 1.0
[particles]
count = 150
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 5
transient_steps = 10000
steps = 30000
kernel = "scalar"
[clog]
enabled = true
window = 0.5
)";

SimConfig clog_silo(double orifice_width) {
  SimConfig cfg = parse_config(kClogSilo, "clog silo");
  cfg.silo_orifice_width = orifice_width;
  cfg.validate();
  return cfg;
}

nlohmann::json run_plain(const SimConfig& cfg, const fs::path& dir, const CheckpointData* resume = nullptr,
                         int64_t stop_at = -1) {
  RunOptions o;
  o.quiet = true;
  o.resume = resume;
  o.stop_at_step = stop_at;
  run_member(cfg, dir, o, {});
  return nlohmann::json::parse(read_file(dir / kSummaryFileName));  // with the keys the observers added
}

// The rows of a CSV file as numbers (header dropped).
std::vector<std::vector<double>> csv_rows(const fs::path& f) {
  std::istringstream in(read_file(f));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    rows.emplace_back();
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) rows.back().push_back(std::strtod(cell.c_str(), nullptr));
  }
  return rows;
}

// An arch at rest over the orifice, built by hand: three grains on the open base's edges (D = 2), no gravity, so
// they stay at rest. (A run with the viscous law k_t = 0 creeps instead of clogging: see docs/MODEL.md Clogging.)
Simulation resting_arch(double vx) {
  SimConfig cfg = clog_silo(2.0);
  cfg.time_gravity = 0.0;
  cfg.particles_count = 3;
  ParticleArrays p;
  p.add(-1.0, 0.6, 1.0, 1.0, 0);
  p.add(0.0, 0.9, 1.0, 1.0, 1);
  p.add(1.0, 0.6, 1.0, 1.0, 2);
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = vx;
  Simulation sim(cfg, p);
  sim.open_orifice();
  return sim;
}

TEST(ClogDetector, DeclaresAClogAfterTheWindowAtRestAndKicksTheRegion) {
  Simulation sim = resting_arch(0.0);
  const ClogDetector det(sim.config());
  ClogState st;
  int64_t declared = -1;
  for (int64_t k = 0; k < det.window_steps() + 10 && declared < 0; ++k) {
    sim.step();
    det.after_step(sim, st);
    if (st.clogged()) declared = sim.step_count();
  }
  ASSERT_EQ(declared, det.window_steps()) << "declared exactly when the window without exits has passed";
  ASSERT_EQ(st.clogs.size(), 1u);
  EXPECT_EQ(st.clogs[0].arch_grains, 3);
  EXPECT_EQ(st.clogs[0].kicks, 1);
  double max_speed = 0.0, sum_speed = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const double v = std::hypot(sim.particles().vx[i], sim.particles().vy[i]);
    max_speed = std::max(max_speed, v);
    sum_speed += v;
  }
  EXPECT_GT(sum_speed, 0.0) << "the kick moved the arch";
  EXPECT_LE(max_speed, sim.config().clog_kick_speed) << "within the kick's disk";
  // Deterministic: the same state kicked again gives the same velocities (the run's RNG).
  Simulation twin = resting_arch(0.0);
  ClogState st2;
  for (int64_t k = 0; k < declared; ++k) {
    twin.step();
    det.after_step(twin, st2);
  }
  EXPECT_EQ(twin.particles().vx, sim.particles().vx);
}

// An arch standing above an empty region (rolling resistance builds them on columns beside the orifice): the
// three grains of resting_arch lifted by `lift`, and one grain higher up, out of the arch's reach.
Simulation lifted_arch(double lift) {
  SimConfig cfg = clog_silo(2.0);
  cfg.time_gravity = 0.0;
  cfg.particles_count = 4;
  ParticleArrays p;
  p.add(-1.0, 0.6 + lift, 1.0, 1.0, 0);
  p.add(0.0, 0.9 + lift, 1.0, 1.0, 1);
  p.add(1.0, 0.6 + lift, 1.0, 1.0, 2);
  p.add(0.0, 0.9 + lift + 3.0, 1.0, 1.0, 3);
  Simulation sim(cfg, p);
  sim.open_orifice();
  return sim;
}

TEST(ClogDetector, AnArchAboveAnEmptyRegionIsAClogAndTheRegionReachesIt) {
  Simulation sim = lifted_arch(2.5);  // the nearest centre at ~3.2 from the orifice, beyond D/2 + clog.region = 2
  const ClogDetector det(sim.config());
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    ASSERT_FALSE(det.in_region(sim.particles().x[i], sim.particles().y[i])) << "the watched disk is empty";
  // Reaches clog.region beyond the nearest grain: the arch (centres 3.2 and 3.4 away), not the grain above it.
  const double reach = std::sqrt(det.region_radius_sq(sim.particles()));
  EXPECT_NEAR(reach, std::hypot(1.0, 3.1) + sim.config().clog_region, 1e-12);
  ClogState st;
  for (int64_t k = 0; k < det.window_steps() + 10 && !st.clogged(); ++k) {
    sim.step();
    det.after_step(sim, st);
  }
  ASSERT_TRUE(st.clogged()) << "an arch at rest with no exit for the window is a clog wherever it stands";
  EXPECT_EQ(st.clogs[0].arch_grains, 3);
  EXPECT_EQ(sim.step_count(), det.window_steps());
  const ParticleArrays& p = sim.particles();
  EXPECT_GT(std::hypot(p.vx[0], p.vy[0]) + std::hypot(p.vx[1], p.vy[1]) + std::hypot(p.vx[2], p.vy[2]), 0.0)
      << "the kick reached the arch";
  EXPECT_EQ(p.vx[3], 0.0) << "the grain above the arch is not kicked";
  EXPECT_EQ(p.vy[3], 0.0);
}

TEST(ClogDetector, AGrainInTheWatchedDiskKeepsItTheRegion) {
  Simulation sim = resting_arch(0.0);
  const ClogDetector det(sim.config());
  const SimConfig& cfg = sim.config();
  EXPECT_EQ(det.region_radius_sq(sim.particles()), std::pow(0.5 * cfg.silo_orifice_width + cfg.clog_region, 2));
}

// Steps the resting arch until `det` declares its clog (and kicks it), then stops the grains: the kick did not
// break the arch and it is at rest again, as damping would leave it.
ClogState declared_and_kicked_in_vain(Simulation& sim, const ClogDetector& det) {
  ClogState st;
  while (!st.clogged()) {
    sim.step();
    det.after_step(sim, st);
  }
  ParticleArrays& p = sim.particles_mut();
  for (std::size_t i = 0; i < p.size(); ++i) p.vx[i] = p.vy[i] = 0.0;
  return st;
}

// The detector's second kick of the resting arch: its velocity increments (vx then vy of each grain).
std::vector<double> second_kick(double growth, double max_speed) {
  Simulation sim = resting_arch(0.0);
  SimConfig cfg = sim.config();
  cfg.clog_kick_growth = growth;
  cfg.clog_kick_max = max_speed;
  const ClogDetector det(cfg);
  ClogState st = declared_and_kicked_in_vain(sim, det);
  const ParticleArrays& p = sim.particles();
  while (st.clogs[0].kicks < 2) {
    sim.step();
    det.after_step(sim, st);
  }
  std::vector<double> dv(p.vx.begin(), p.vx.end());
  dv.insert(dv.end(), p.vy.begin(), p.vy.end());
  return dv;
}

TEST(ClogDetector, EachFurtherKickOfTheSameClogIsFasterUpToTheCap) {
  const double speed = clog_silo(2.0).clog_kick_speed;
  const std::vector<double> same = second_kick(1.0, 8.0), doubled = second_kick(2.0, 8.0);
  const std::vector<double> capped = second_kick(2.0, 1.5 * speed);
  ASSERT_EQ(same.size(), 6u);
  double max_same = 0.0;
  for (std::size_t i = 0; i < same.size(); ++i) {
    EXPECT_EQ(doubled[i], 2.0 * same[i]) << "the same draws of the run's RNG, twice the speed";
    EXPECT_NEAR(capped[i], 1.5 * same[i], 1e-15) << "capped at clog.kick_max";
    max_same = std::max(max_same, std::abs(same[i]));
  }
  EXPECT_GT(max_same, 0.0);
  EXPECT_LE(max_same, speed);
}

TEST(ClogDetector, AfterMaxKicksTheRegionsGrainsAreMovedToTheTopWithoutAnExit) {
  Simulation sim = resting_arch(0.0);
  SimConfig cfg = sim.config();
  cfg.clog_max_kicks = 1;
  const ClogDetector det(cfg);
  ClogState st = declared_and_kicked_in_vain(sim, det);
  const ParticleArrays& p = sim.particles();
  const int64_t kicked = sim.step_count();
  while (st.clogs[0].removals == 0 && sim.step_count() < kicked + 2 * det.window_steps()) {
    sim.step();
    det.after_step(sim, st);
  }
  ASSERT_EQ(st.clogs[0].removals, 1) << "no removal a window after the last allowed kick";
  EXPECT_EQ(sim.step_count(), kicked + det.window_steps());
  EXPECT_EQ(st.clogs[0].kicks, 1) << "a removal instead of a second kick";
  EXPECT_EQ(st.clogs[0].removed, 3);
  EXPECT_TRUE(sim.exits().empty()) << "a moved grain is not an exit";
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.y[i], sim.band_lo()) << "grain " << i << " is in the insertion band at the top";
    EXPECT_FALSE(det.in_region(p.x[i], p.y[i]));
  }
}

TEST(ClogDetector, MovingGrainsAreNotAClog) {
  Simulation sim = resting_arch(0.2);  // KE 0.5 * pi/4 * 0.04 = 0.016 > clog.ke_threshold
  const ClogDetector det(sim.config());
  ClogState st;
  for (int64_t k = 0; k < det.window_steps() + 10; ++k) {
    sim.step();
    det.after_step(sim, st);
  }
  EXPECT_TRUE(st.clogs.empty());
}

TEST(ClogDetector, TheClogEndsAtTheFirstExitAfterIt) {
  Simulation sim = resting_arch(0.0);
  const ClogDetector det(sim.config());
  ClogState st;
  while (!st.clogged()) {
    sim.step();
    det.after_step(sim, st);
  }
  // The middle grain drops through the orifice (what the kick is for): it exits, and the clog ends then.
  sim.particles_mut().y[1] = -0.9;
  sim.particles_mut().vy[1] = -2.0;
  for (int k = 0; k < 2000 && st.clogged(); ++k) {
    sim.step();
    det.after_step(sim, st);
  }
  ASSERT_FALSE(st.clogged());
  ASSERT_EQ(sim.exits().size(), 1u);
  EXPECT_EQ(st.clogs[0].end_step, sim.exits()[0].step);
  EXPECT_EQ(avalanches_of(sim.exits(), st).size(), 2u) << "the flow after it is the next avalanche";
}

// The test silo with static friction: the tangential spring k_t = 2/7 k_n of configs/clogging.toml (docs/MODEL.md
// "Tangential spring with contact history"), so arches at rest hold, and 8 time units after the transient (~1 s).
constexpr double kTangentialToNormal = 2.0 / 7.0;
constexpr int64_t kFrictionSteps = 80000;

SimConfig friction_silo(double orifice_width) {
  SimConfig cfg = clog_silo(orifice_width);
  cfg.contact_k_t = kTangentialToNormal * cfg.contact_k_n;
  cfg.run_steps = kFrictionSteps;
  cfg.validate();
  return cfg;
}

// clogs.csv's columns (docs/MODEL.md "Clogging and avalanches").
enum ClogColumn {
  kClogTStart = 1, kClogTDeclared, kClogTEnd, kClogDuration, kClogKicks, kClogArch, kClogExitsBefore, kClogRemovals,
  kClogRemoved
};

// The exits of discharge.csv at times (since the opening) in (t0, t1].
std::size_t exits_between(const fs::path& dir, double t0, double t1) {
  std::size_t n = 0;
  for (const auto& row : csv_rows(dir / "discharge.csv")) n += row[0] > t0 && row[0] <= t1;
  return n;
}

std::size_t exits_after(const fs::path& dir, double t) {
  return exits_between(dir, t, std::numeric_limits<double>::infinity());
}

TEST(CloggingWithFriction, ATinySiloWithD2ClogsAlmostAtOnce) {
  const SimConfig cfg = friction_silo(2.4);
  const fs::path dir = test::fresh_dir("clog_friction_declared");
  const nlohmann::json s = run_plain(cfg, dir);
  EXPECT_GE(s["clogs"].get<int>(), 1);
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_GE(clogs.size(), 1u) << "no clog declared in a real run with D = 2.4 d and static friction";
  const auto& c = clogs[0];
  EXPECT_LE(c[kClogExitsBefore], 10) << "almost at once: a few grains of the 150 exit before the arch forms";
  EXPECT_LT(c[kClogTDeclared], 5.0) << "within a few time units of the opening";
  EXPECT_NEAR(c[kClogTDeclared] - c[kClogTStart], cfg.clog_window, 2 * cfg.time_dt)
      << "declared as soon as the window without exits has passed: the arch was at rest by then";
  EXPECT_GE(c[kClogArch], 2) << "grains of the arch in the region";
  EXPECT_EQ(exits_between(dir, c[kClogTStart], c[kClogTDeclared]), 0u) << "no exit during the window";
  fs::remove_all(dir);
}

TEST(CloggingWithFriction, TheKickRestartsTheFlow) {
  const SimConfig cfg = friction_silo(2.4);
  const fs::path dir = test::fresh_dir("clog_friction_restart");
  run_plain(cfg, dir);
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_GE(clogs.size(), 1u);
  const auto& c = clogs[0];
  EXPECT_GE(c[kClogKicks], 1);
  ASSERT_TRUE(std::isfinite(c[kClogTEnd])) << "the clog never ended: the kick did not restart the flow";
  EXPECT_GT(c[kClogTEnd], c[kClogTDeclared]);
  EXPECT_NEAR(c[kClogDuration], c[kClogTEnd] - c[kClogTStart], 1e-3);
  EXPECT_GE(exits_after(dir, c[kClogTDeclared]), 2u) << "grains exit after the kick: the flow is back";
  const auto avs = csv_rows(dir / kAvalanchesFileName);
  ASSERT_GE(avs.size(), 2u) << "the exits after the clog are the next avalanche";
  EXPECT_NEAR(avs[1][1], c[kClogTEnd], 1e-3) << "it starts at the clog's end";
  fs::remove_all(dir);
}

TEST(CloggingWithFriction, ANegligibleKickLeavesTheArchInPlace) {
  SimConfig cfg = friction_silo(2.4);
  cfg.clog_kick_speed = 1e-6;  // the key's lower bound: the arch is at rest, so the flow can only restart by a kick
  cfg.clog_kick_growth = 1.0;  // and it stays negligible
  cfg.clog_max_kicks = 0;      // kicks only
  const fs::path dir = test::fresh_dir("clog_friction_nokick");
  run_plain(cfg, dir);
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_EQ(clogs.size(), 1u);
  EXPECT_TRUE(std::isnan(clogs[0][kClogTEnd])) << "the run ends clogged";
  EXPECT_GT(clogs[0][kClogKicks], 2) << "re-kicked after every window at rest";
  EXPECT_EQ(exits_after(dir, clogs[0][kClogTDeclared]), 0u);
  fs::remove_all(dir);
}

TEST(CloggingWithFriction, MovingTheRegionToTheTopBreaksAnArchTheKicksCannot) {
  SimConfig cfg = friction_silo(2.4);
  cfg.clog_kick_speed = 1e-6;  // negligible kicks (above: they leave the arch in place) ...
  cfg.clog_kick_growth = 1.0;
  cfg.clog_max_kicks = 2;      // ... then the removal
  const fs::path dir = test::fresh_dir("clog_friction_removal");
  run_plain(cfg, dir);
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_GE(clogs.size(), 1u);
  const auto& c = clogs[0];
  EXPECT_EQ(c[kClogKicks], 2);
  EXPECT_GE(c[kClogRemovals], 1);
  EXPECT_GE(c[kClogRemoved], 2) << "the arch's grains were in the region";
  ASSERT_TRUE(std::isfinite(c[kClogTEnd])) << "the flow never came back after the removal";
  EXPECT_GE(exits_after(dir, c[kClogTDeclared]), 2u);
  // Stopped on the checkpoint grid after the removal (the at-rest region is kicked a window after the
  // declaration, then moved a window later) and resumed: the same outputs, the removal counts in the checkpoint.
  const double t_removed = c[kClogTDeclared] + 2 * cfg.clog_window;
  const double t_stop = std::ceil((t_removed + 0.05) / (1000 * cfg.time_dt)) * 1000 * cfg.time_dt;
  ASSERT_LT(t_stop, c[kClogTEnd]) << "the stop must fall between the removal and the clog's end";
  const int64_t open = nlohmann::json::parse(read_file(dir / "summary.json"))["fill_steps"].get<int64_t>();
  const fs::path resumed = dir.string() + "_resumed";
  EXPECT_THROW(run_plain(cfg, resumed, nullptr, open + static_cast<int64_t>(std::llround(t_stop / cfg.time_dt))),
               Interrupted);
  const CheckpointData ck = read_checkpoint(resumed / kCheckpointFileName);
  ASSERT_FALSE(ck.progress.clog.clogs.empty());
  EXPECT_EQ(ck.progress.clog.clogs[0].removals, 1) << "the checkpoint holds the removal";
  run_plain(cfg, resumed, &ck);
  test::expect_same_outputs(dir, resumed);
  fs::remove_all(dir);
  fs::remove_all(resumed);
}

TEST(CloggingWithFriction, ResumeInTheMiddleOfAClogIsBitwise) {
  const SimConfig cfg = friction_silo(2.4);
  const fs::path base = test::fresh_dir("clog_friction_resume");
  const nlohmann::json full = run_plain(cfg, base / "full");
  const auto clogs = csv_rows(base / "full" / kClogsFileName);
  ASSERT_GE(clogs.size(), 1u);
  // Stop on the checkpoint grid just after the first clog was declared (and kicked), before it ends.
  const double t_stop = std::ceil((clogs[0][kClogTDeclared] + 0.05) / (1000 * cfg.time_dt)) * 1000 * cfg.time_dt;
  ASSERT_LT(t_stop, clogs[0][kClogTEnd]) << "the stop must fall inside the clog";
  const int64_t open = full["fill_steps"].get<int64_t>();
  const int64_t stop = open + static_cast<int64_t>(std::llround(t_stop / cfg.time_dt));
  EXPECT_THROW(run_plain(cfg, base / "resumed", nullptr, stop), Interrupted);
  const CheckpointData c = read_checkpoint(base / "resumed" / kCheckpointFileName);
  run_plain(cfg, base / "resumed", &c);
  test::expect_same_outputs(base / "full", base / "resumed");
  fs::remove_all(base);
}

TEST(Clogging, FreeFlowIsNeverDeclaredClogged) {
  const fs::path dir = test::fresh_dir("clog_free");
  const nlohmann::json s = run_plain(clog_silo(6.0), dir);
  EXPECT_EQ(s["clogs"], 0);
  EXPECT_EQ(s["avalanches"], 0);
  EXPECT_TRUE(s["mean_avalanche_size"].is_null());
  const auto avs = csv_rows(dir / kAvalanchesFileName);
  ASSERT_EQ(avs.size(), 1u) << "one avalanche, cut by the end of the run";
  EXPECT_EQ(avs[0][5], 0) << "not complete";
  EXPECT_GT(avs[0][3], 20) << "it flowed";
  fs::remove_all(dir);
}

TEST(Clogging, AvalancheSizesAndMassesSumToTheExits) {
  const fs::path dir = test::fresh_dir("clog_sum");
  run_plain(clog_silo(2.4), dir);
  const auto exits = csv_rows(dir / "discharge.csv");
  const auto avs = csv_rows(dir / kAvalanchesFileName);
  ASSERT_GE(avs.size(), 1u);
  double size = 0, mass = 0;
  for (const auto& a : avs) size += a[3], mass += a[4];
  EXPECT_EQ(size, static_cast<double>(exits.size()));
  ASSERT_FALSE(exits.empty());
  EXPECT_NEAR(mass, exits.back()[5], 1e-6 * mass) << "mass_exited of discharge.csv's last row";
  fs::remove_all(dir);
}

TEST(Clogging, ResumeIsBitwiseWithCloggingOn) {
  const SimConfig cfg = clog_silo(2.4);
  const fs::path base = test::fresh_dir("clog_resume");
  const nlohmann::json full = run_plain(cfg, base / "full");
  ASSERT_GT(csv_rows(base / "full" / "discharge.csv").size(), 0u);
  const int64_t fill = full["fill_steps"].get<int64_t>();
  const int64_t stop = fill + cfg.run_transient_steps + cfg.run_steps / 2;
  EXPECT_THROW(run_plain(cfg, base / "resumed", nullptr, stop), Interrupted);
  const CheckpointData c = read_checkpoint(base / "resumed" / kCheckpointFileName);
  run_plain(cfg, base / "resumed", &c);
  test::expect_same_outputs(base / "full", base / "resumed");
  fs::remove_all(base);
}

TEST(Clogging, AvalanchesSplitTheExitsAtTheClogs) {
  std::vector<ExitEvent> exits;
  for (int k = 0; k < 7; ++k) exits.push_back({10 * k, k, 1.0 + k});
  ClogState st;
  st.clogs.push_back({20, 40, 41, 40, 1, 3, 0, 0, 3});   // after exits 0..2
  st.clogs.push_back({50, 70, -1, 70, 2, 4, 0, 0, 6});   // after exits 3..5, still open
  const auto avs = avalanches_of(exits, st);
  ASSERT_EQ(avs.size(), 2u) << "a run that ends clogged has no avalanche after the last clog";
  EXPECT_EQ(avs[0].size, 3);
  EXPECT_FALSE(avs[0].counted) << "the first avalanche starts from the fill";
  EXPECT_EQ(avs[1].size, 3);
  EXPECT_TRUE(avs[1].counted);
  EXPECT_DOUBLE_EQ(avs[1].mass, 4.0 + 5.0 + 6.0);
  EXPECT_EQ(avs[1].first_step, 30);
  EXPECT_EQ(avs[1].last_step, 50);
  st.clogs.back().end_step = 60;
  EXPECT_EQ(avalanches_of(exits, st).size(), 3u) << "resolved: the exits after it are the next avalanche";
}

TEST(Clogging, StatisticsAndPoolingOfMembers) {
  const std::vector<double> sizes{2, 4, 6, 8};
  const AvalancheStats s = avalanche_stats(sizes);
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.mean_se, std::sqrt(20.0 / 3.0 / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.probability, 0.2);
  EXPECT_NEAR(s.probability_se, s.mean_se / 25.0, 1e-15);
  EXPECT_TRUE(std::isnan(avalanche_stats(std::vector<double>{3}).mean_se));

  const fs::path base = test::fresh_dir("clog_pool");
  const std::string header = "avalanche,t_start,t_end,size,mass,complete,counted\n";
  fs::create_directories(base / "member-000");
  fs::create_directories(base / "member-001");
  write_file_atomic(base / "member-000" / kAvalanchesFileName, header + "0,1,2,9,9,1,0\n1,3,4,2,2,1,1\n2,5,6,4,4,1,1\n");
  write_file_atomic(base / "member-001" / kAvalanchesFileName, header + "0,1,2,6,6,1,1\n1,3,4,8,8,1,1\n5,6,7,100,100,0,0\n");
  nlohmann::json summary = nlohmann::json::object();
  analysis::pool_member_avalanches({base / "member-000", base / "member-001"}, base / "merged", summary);
  EXPECT_EQ(summary["avalanches"], 4) << "counted rows of both members";
  EXPECT_DOUBLE_EQ(summary["mean_avalanche_size"].get<double>(), 5.0);
  EXPECT_EQ(csv_rows(base / "merged" / kAvalanchesFileName).size(), 4u);
  write_file_atomic(base / "member-001" / kAvalanchesFileName, header + "0,1,2,six,6,1,1\n");
  EXPECT_THROW(analysis::pool_member_avalanches({base / "member-000", base / "member-001"}, base / "merged", summary),
               ConfigError);
  fs::remove_all(base);
}

TEST(ClogConfig, TheClogSectionIsWrittenOffOrOnAndReadsBack) {
  const SimConfig off;
  const std::string off_text = off.to_toml();
  EXPECT_NE(off_text.find("[clog]\nenabled = false\n"), std::string::npos) << "config.toml lists every key";
  EXPECT_EQ(parse_config(off_text, "round trip").to_toml(), off_text);
  const SimConfig on = clog_silo(2.0);
  const std::string text = on.to_toml();
  EXPECT_NE(text.find("[clog]"), std::string::npos);
  EXPECT_EQ(parse_config(text, "round trip").to_toml(), text);
}

TEST(ClogConfig, BadValuesAreRefusedNamingTheKey) {
  auto refused = [](const std::string& extra, const std::string& key) {
    try {
      parse_config(std::string(kClogSilo) + extra, "bad clog");
    } catch (const ConfigError& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  SimConfig cfg;
  EXPECT_TRUE(refused("ke_threshold = -1\n", "clog.ke_threshold"));
  EXPECT_TRUE(refused("kick_speed = 0\n", "clog.kick_speed"));
  EXPECT_TRUE(refused("region = -2\n", "clog.region"));
  EXPECT_TRUE(refused("kick_growth = 0.5\n", "clog.kick_growth"));
  EXPECT_TRUE(refused("kick_max = 0.1\n", "clog.kick_max")) << "below kick_speed (0.5)";
  EXPECT_TRUE(refused("max_kicks = -1\n", "clog.max_kicks"));
  EXPECT_TRUE(refused("windw = 1\n", "clog.windw"));
  EXPECT_THROW(apply_override(cfg, "clog.window=0"), ConfigError);
  cfg.clog_enabled = true;
  cfg.silo_orifice_width = 0.0;
  try {
    cfg.validate();
    ADD_FAILURE() << "clogging with a closed orifice was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("clog.enabled"), std::string::npos) << e.what();
  }
  cfg.silo_orifice_width = 4.0;
  cfg.clog_window = 5e-4;  // 5 steps
  EXPECT_THROW(cfg.validate(), ConfigError);
}

}  // namespace
}  // namespace dem
