// Owns: tests of clogging (run/clog_detector.hpp, run/avalanches.hpp, analysis/avalanche_merge.hpp): a clog is
// declared in a silo with D ~ 2 d and not in a freely flowing one, the kick restarts the flow (a negligible one
// does not), avalanche sizes sum to the exits, statistics and pooling, bitwise resume, the [clog] keys' checks.
// Not here: the checkpoint format's own tests (test_checkpoint.cpp).
#include <fstream>
#include <numeric>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/avalanche_merge.hpp"
#include "core/io.hpp"
#include "run/avalanches.hpp"
#include "run/checkpoint.hpp"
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
  return run_member(cfg, dir, o, {});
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

TEST(Clogging, SmallOrificeClogsAndTheKickRestartsTheFlow) {
  const fs::path dir = test::fresh_dir("clog_small");
  const nlohmann::json s = run_plain(clog_silo(2.0), dir);
  ASSERT_TRUE(s.contains("clogs"));
  ASSERT_GE(s["clogs"].get<int64_t>(), 2) << "D = 2 d clogs again and again";
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_EQ(clogs.size(), s["clogs"].get<std::size_t>());
  // The first clog comes almost at once: within a few windows of the opening.
  EXPECT_LT(clogs[0][2], 10.0) << "t_declared of the first clog";
  // Each clog but possibly the last was broken by the kick, and the flow went on: exits after its end.
  int resolved = 0;
  for (std::size_t k = 0; k + 1 < clogs.size(); ++k) {
    EXPECT_TRUE(std::isfinite(clogs[k][3])) << "clog " << k << " ended (t_end)";
    EXPECT_GE(clogs[k][5], 1) << "kicks";
    EXPECT_GT(clogs[k + 1][7], clogs[k][7]) << "exits between clog " << k << " and the next";
    ++resolved;
  }
  EXPECT_GE(resolved, 1);
  EXPECT_GE(s["avalanches"].get<int64_t>(), 1);
  EXPECT_TRUE(s["mean_avalanche_size"].is_number());
  fs::remove_all(dir);
}

TEST(Clogging, ANegligibleKickLeavesTheSiloClogged) {
  SimConfig cfg = clog_silo(2.0);
  cfg.clog_kick_speed = 1e-6;
  const fs::path dir = test::fresh_dir("clog_nokick");
  const nlohmann::json s = run_plain(cfg, dir);
  const auto clogs = csv_rows(dir / kClogsFileName);
  ASSERT_EQ(clogs.size(), 1u) << "the first clog is never broken";
  EXPECT_FALSE(std::isfinite(clogs[0][3])) << "it lasts to the end of the run";
  EXPECT_GT(clogs[0][5], 2) << "kicked again after each window at rest";
  fs::remove_all(dir);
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
  EXPECT_GT(avs[0][3], 50) << "it flowed";
  fs::remove_all(dir);
}

TEST(Clogging, AvalancheSizesAndMassesSumToTheExits) {
  const fs::path dir = test::fresh_dir("clog_sum");
  run_plain(clog_silo(2.4), dir);
  const auto exits = csv_rows(dir / "discharge.csv");
  const auto avs = csv_rows(dir / kAvalanchesFileName);
  ASSERT_GE(avs.size(), 2u);
  double size = 0, mass = 0;
  for (const auto& a : avs) size += a[3], mass += a[4];
  EXPECT_EQ(size, static_cast<double>(exits.size()));
  ASSERT_FALSE(exits.empty());
  EXPECT_NEAR(mass, exits.back()[5], 1e-6 * mass) << "mass_exited of discharge.csv's last row";
  fs::remove_all(dir);
}

TEST(Clogging, ResumeIsBitwiseWithClogsBeforeAndAfterTheStop) {
  const SimConfig cfg = clog_silo(2.4);
  const fs::path base = test::fresh_dir("clog_resume");
  const nlohmann::json full = run_plain(cfg, base / "full");
  const auto clogs = csv_rows(base / "full" / kClogsFileName);
  ASSERT_GE(clogs.size(), 2u);
  const int64_t fill = full["fill_steps"].get<int64_t>();
  const int64_t stop = fill + cfg.run_transient_steps + cfg.run_steps / 2;
  EXPECT_THROW(run_plain(cfg, base / "resumed", nullptr, stop), Interrupted);
  const CheckpointData c = read_checkpoint(base / "resumed" / kCheckpointFileName);
  EXPECT_FALSE(c.progress.clog.clogs.empty()) << "the checkpoint holds the clogs so far";
  EXPECT_LT(c.progress.clog.clogs.size(), clogs.size()) << "and clogs come after it";
  run_plain(cfg, base / "resumed", &c);
  test::expect_same_outputs(base / "full", base / "resumed");
  fs::remove_all(base);
}

TEST(Clogging, AvalanchesSplitTheExitsAtTheClogs) {
  std::vector<ExitEvent> exits;
  for (int k = 0; k < 7; ++k) exits.push_back({10 * k, k, 1.0 + k});
  ClogState st;
  st.clogs.push_back({20, 40, 41, 40, 1, 3, 3});   // after exits 0..2
  st.clogs.push_back({50, 70, -1, 70, 2, 4, 6});   // after exits 3..5, still open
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

TEST(ClogConfig, OffWritesNoClogSectionOnWritesItAndReadsBack) {
  const SimConfig off;
  EXPECT_EQ(off.to_toml().find("[clog]"), std::string::npos) << "config.toml as before the section existed";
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
