// Owns: tests of a study's chains protocol (ensemble/chain_blocks.hpp): blocks as member folders of their chains, a
// chain bitwise one long run, the keys' refusals, --plan's one fill per chain, the lag-1 autocorrelation of blocks.
// Not here: killing a chains study (tests/ensemble/kill_study.sh with PROTOCOL=chains), shared fills, members.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/block_autocorrelation.hpp"
#include "core/io.hpp"
#include "ensemble/ensemble.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// The tiny silo (configs/silo_tiny.toml's physics) at D = 8: 2 chains of 2 blocks of 5000 steps after a 20000-step
// transient (grains exit from ~2 time units on). ~1 s per block on one core.
const char* kChainStudy = R"(
[study]
runs = 4
steps = 5000
protocol = "chains"
chains = 2
orifice_widths = [8]
orifice_sweep_height = 20
heights = [20]
particle_counts = [400]
height_sweep_orifice = 8
snapshots_per_member = 0

[silo]
width = 20.0
exit_depth = 2.0

[fill]
min_steps = 5000

[run]
seed = 7
transient_steps = 20000

[analysis]
sample_every = 50
)";

nlohmann::json json_of(const fs::path& file) { return nlohmann::json::parse(read_file(file)); }

fs::path write_study(const std::string& name, const std::string& text) {
  const fs::path dir = test::fresh_dir(name);
  ensure_directory(dir);
  write_file_atomic(dir / "study.toml", text);
  return dir;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Chains, BlocksAreMemberFoldersOfTheirChainAndAChainIsBitwiseOneLongRun) {
  const fs::path dir = write_study("chains_blocks", kChainStudy);
  const fs::path study = dir / "study", ens = study / "D8-H20";
  const auto r = test::run_silodem("study " + (dir / "study.toml").string() + " --no-figures --jobs 2 --out " +
                                   study.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("lag-1 autocorrelation r1 of 4 block means (2 chains)"), std::string::npos) << r.output;
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE(member_name(k));
    const auto s = json_of(ens / member_name(k) / "summary.json");
    EXPECT_EQ(s.at("chain").get<int>(), k % 2);
    EXPECT_EQ(s.at("block").get<int>(), k / 2);
    EXPECT_EQ(s.at("resumes"), nlohmann::json::array()) << "a block's start is no resume";
    EXPECT_EQ(s.at("fill_source").get<std::string>(), k < 2 ? "own" : "chain:" + member_name(k - 2));
    const auto first = json_of(ens / member_name(k % 2) / "summary.json");
    EXPECT_EQ(s.at("seed"), first.at("seed")) << "a chain's blocks share its seed";
    EXPECT_EQ(fs::exists(ens / member_name(k) / "final_state.bin"), k >= 2)
        << "an end state stays only until the chain's next block is in place";
  }
  EXPECT_NE(json_of(ens / "member-000" / "summary.json").at("seed"),
            json_of(ens / "member-001" / "summary.json").at("seed"));
  const auto merged = json_of(ens / "merged" / "summary.json");
  EXPECT_EQ(merged.at("members").get<int>(), 4);
  const auto& ac = merged.at("block_autocorrelation");
  EXPECT_EQ(ac.at("blocks").get<int>(), 4);
  EXPECT_EQ(ac.at("chains").get<int>(), 2);
  EXPECT_DOUBLE_EQ(ac.at("threshold").get<double>(), 1.0);
  EXPECT_GT(ac.at("v").at("bins").get<int>(), 50);
  EXPECT_TRUE(fs::exists(ens / "merged" / "tables" / "block_autocorrelation.csv"));
  EXPECT_EQ(json_of(study / "study.json").at("chains").at("blocks_per_chain").get<int>(), 2);

  // Chain 0 (blocks 0 and 2) is one run of 2 x 5000 recorded steps from the same config: the same end state and
  // the same exits, split between the blocks.
  const fs::path long_run = dir / "long";
  const auto l = test::run_silodem("run " + (ens / "member-000" / "config.toml").string() +
                                   " --set run.steps=10000 --out " + long_run.string());
  ASSERT_EQ(l.status, 0) << l.output;
  const auto whole = json_of(long_run / "summary.json");
  const auto b0 = json_of(ens / "member-000" / "summary.json"), b1 = json_of(ens / "member-002" / "summary.json");
  EXPECT_EQ(b1.at("state_hash"), whole.at("state_hash"));
  EXPECT_EQ(b0.at("exits_recorded").get<int64_t>() + b1.at("exits_recorded").get<int64_t>(),
            whole.at("exits_recorded").get<int64_t>());
  EXPECT_GT(whole.at("exits_recorded").get<int64_t>(), 10) << "too few exits for the split to mean anything";
  fs::remove_all(dir);
}

// Under mpirun chain c's blocks run on rank c % size, one after another: the result is the local study's. 3 chains of
// 2 blocks on 2 ranks: rank 0 runs chains 0 and 2, rank 1 chain 1 (a split by member index would part a chain).
TEST(Chains, MpiChainsStudyEqualsTheLocalOne) {
#ifndef SILODEM_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not on PATH";
  const fs::path dir = write_study("chains_mpi", kChainStudy);
  const std::string args =
      " study " + (dir / "study.toml").string() + " --runs 6 --chains 3 --no-figures --quiet --out ";
  const auto local = test::run_silodem(args + (dir / "local").string() + " --jobs 2");
  ASSERT_EQ(local.status, 0) << local.output;
  const auto mpi = test::run_shell("mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SILODEM_BINARY) +
                                   args + (dir / "mpi").string() + " 2>&1");
  ASSERT_EQ(mpi.status, 0) << mpi.output;
  for (int k = 0; k < 6; ++k) {
    SCOPED_TRACE(member_name(k));
    const fs::path a = dir / "mpi" / "D8-H20" / member_name(k), b = dir / "local" / "D8-H20" / member_name(k);
    const auto sa = json_of(a / "summary.json"), sb = json_of(b / "summary.json");
    for (const char* key : {"chain", "block", "fill_source", "state_hash", "exits_recorded"})
      EXPECT_EQ(sa.at(key), sb.at(key)) << key;
    EXPECT_EQ(read_file(a / "discharge.csv"), read_file(b / "discharge.csv"));
  }
  EXPECT_EQ(json_of(dir / "mpi" / "D8-H20" / "merged" / "summary.json").at("block_autocorrelation"),
            json_of(dir / "local" / "D8-H20" / "merged" / "summary.json").at("block_autocorrelation"));
  fs::remove_all(dir);
#endif
}

TEST(Chains, BadKeysAndAFolderOfTheOtherProtocolAreRefusedByName) {
  struct Bad {
    std::string from, to, names;
  };
  const std::vector<Bad> bad = {{"protocol = \"chains\"", "protocol = \"chainz\"", "study.protocol"},
                                {"protocol = \"chains\"", "protocol = 3", "study.protocol"},
                                {"chains = 2", "chains = 0", "study.chains"},
                                {"chains = 2", "chains = 1.5", "study.chains"},
                                {"protocol = \"chains\"", "protocol = \"members\"", "study.chains"}};
  for (const auto& b : bad) {
    SCOPED_TRACE(b.to);
    const fs::path dir = write_study("chains_bad", replaced(kChainStudy, b.from, b.to));
    const auto r = test::run_silodem("study " + (dir / "study.toml").string() + " --plan");
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.output.find(b.names), std::string::npos) << r.output;
    fs::remove_all(dir);
  }
  // A case folder of members is not continued as chains.
  const fs::path dir = write_study("chains_other", replaced(kChainStudy, "runs = 4", "runs = 1"));
  const std::string study = (dir / "study.toml").string(), out = " --no-figures --quiet --out " + (dir / "s").string();
  ASSERT_EQ(test::run_silodem("study " + study + " --protocol members" + out).status, 0);
  const auto r = test::run_silodem("study " + study + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("ensemble.protocol"), std::string::npos) << r.output;
  EXPECT_NE(test::run_silodem("study " + study + " --protocol members --chains 2 --plan").status, 0);
  fs::remove_all(dir);
}

TEST(Chains, PlanCountsOneFillAndOneTransientPerChainAndShowsTheMembersCost) {
  const fs::path dir = write_study("chains_plan", kChainStudy);
  const auto r = test::run_silodem("study " + (dir / "study.toml").string() + " --plan --json --jobs 1");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("protocol"), "chains");
  EXPECT_EQ(j.at("chains").get<int>(), 2);
  const auto& c = j.at("cases").at(0);
  EXPECT_EQ(c.at("fills").get<int>(), 2) << "one fill per chain";
  EXPECT_EQ(c.at("members").get<int>(), 4) << "the blocks";
  const int64_t n = 400, fill = c.at("fill_steps").get<int64_t>(), transient = 20000, steps = 5000;
  EXPECT_EQ(c.at("particle_steps").get<int64_t>(), n * (2 * fill + 2 * transient + 4 * steps));
  const auto& other = j.at("other_protocol");
  EXPECT_EQ(other.at("protocol"), "members");
  EXPECT_EQ(other.at("fills").get<int>(), 4);
  EXPECT_EQ(other.at("particle_steps").get<int64_t>(), n * (4 * fill + 4 * (transient + steps)));
  EXPECT_LT(j.at("projected_seconds").get<double>(), other.at("projected_seconds").get<double>());
  fs::remove_all(dir);
}

// By hand: chain 0 = 1, 2, 3 and chain 1 = 3, 1, 2: m = 2, deviations -1 0 1 | 1 -1 0, sum of squares 4, lag-1
// products (-1)(0) + (0)(1) + (1)(-1) + (-1)(0) = -1: r1 = -0.25. Listed out of order, the places still pair them.
TEST(BlockAutocorrelation, Lag1OfAHandComputedPairOfChains) {
  using analysis::BlockPlace;
  const std::vector<double> x = {1, 3, 2, 1, 3, 2};
  const std::vector<BlockPlace> at = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0, 2}, {1, 2}};
  EXPECT_DOUBLE_EQ(analysis::lag1_autocorrelation(x, at), -0.25);
  const std::vector<double> shuffled = {3, 1, 2, 3, 1, 2};
  const std::vector<BlockPlace> shuffled_at = {{0, 2}, {1, 1}, {0, 1}, {1, 0}, {0, 0}, {1, 2}};
  EXPECT_DOUBLE_EQ(analysis::lag1_autocorrelation(shuffled, shuffled_at), -0.25);
  // A trend within each chain is correlated: 1 2 3 4 | 1 2 3 4 -> m = 2.5, den 2 x 5, num 2 x 1.25: r1 = 0.25.
  const std::vector<double> trend = {1, 2, 3, 4, 1, 2, 3, 4};
  const std::vector<BlockPlace> trend_at = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 0}, {1, 1}, {1, 2}, {1, 3}};
  EXPECT_DOUBLE_EQ(analysis::lag1_autocorrelation(trend, trend_at), 0.25);
  const std::vector<BlockPlace> one_chain = {{0, 0}, {0, 1}, {0, 2}, {0, 3}};
  EXPECT_TRUE(std::isnan(analysis::lag1_autocorrelation(std::vector<double>{1, NAN, 2, 3}, one_chain)));
  EXPECT_TRUE(std::isnan(analysis::lag1_autocorrelation(std::vector<double>{2, 2, 2, 2}, one_chain)));
  EXPECT_THROW(analysis::lag1_autocorrelation(std::vector<double>{1, 2, 3}, trend_at), std::invalid_argument)
      << "a value per block";
  const std::vector<BlockPlace> one_block_each = {{0, 0}, {1, 0}, {2, 0}};
  EXPECT_TRUE(std::isnan(analysis::lag1_autocorrelation(std::vector<double>{1, 2, 3}, one_block_each)));
}

// Two bins of 8 blocks in 2 chains of 4: bin 0 is 0 0 0 0 | 1 1 1 1 (r1 = 0.75, above 2/sqrt(8) = 0.707; of the
// 8! orderings of its values 2/70 = 0.0286 are above), bin 1 is 1 2 3 4 | 5 6 7 8 (m = 4.5, num 26.5, den 42: r1 =
// 0.631, below; of its orderings 24/40320 are above, counted by enumeration). The chance count is the sum of those
// shares, each estimated from 200 random orderings (s.e. about 0.012).
TEST(BlockAutocorrelation, CountsTheBinsAboveTheThresholdAndHowManyChanceWouldGive) {
  using analysis::BlockPlace;
  analysis::BinGrid grid;
  grid.nx = 2;
  grid.ny = 1;
  std::vector<analysis::MemberFields> blocks(8);
  std::vector<BlockPlace> at;
  for (int j = 0; j < 8; ++j) {
    blocks[j].v = {j < 4 ? 0.0 : 1.0, static_cast<double>(j + 1)};
    blocks[j].I = blocks[j].v;
    at.push_back({j / 4, j % 4});
  }
  const std::vector<double> rates = {1, 2, 3, 4, 5, 6, 7, 8};
  const auto ac = analysis::block_autocorrelation(grid, blocks, rates, at);
  const auto& v = ac.summary.at("v");
  EXPECT_NEAR(ac.summary.at("threshold").get<double>(), 2.0 / std::sqrt(8.0), 1e-15);
  EXPECT_EQ(v.at("bins").get<int>(), 2);
  EXPECT_EQ(v.at("beyond").get<int>(), 1);
  EXPECT_NEAR(v.at("median").get<double>(), (0.75 + 26.5 / 42) / 2, 1e-12);
  EXPECT_NEAR(v.at("expected_beyond").get<double>(), 2.0 / 70 + 24.0 / 40320, 0.05);
  EXPECT_EQ(ac.summary.at("I"), v);
  EXPECT_DOUBLE_EQ(ac.summary.at("discharge_rate").get<double>(), analysis::lag1_autocorrelation(rates, at));
  EXPECT_EQ(ac.table_csv.substr(0, ac.table_csv.find('\n')), "x,y,v,I");
  EXPECT_EQ(std::count(ac.table_csv.begin(), ac.table_csv.end(), '\n'), 3);
}

}  // namespace
}  // namespace dem
