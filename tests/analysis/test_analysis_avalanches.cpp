// Owns: checks of the censored mean avalanche size of a merge (avalanche_merge.hpp) on avalanches.csv files
// written by hand. Not here: one run's avalanches (tests/run/test_clogging.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "analysis/avalanche_merge.hpp"
#include "core/io.hpp"
#include "support/test_support.hpp"

namespace dem::analysis {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHeader = "avalanche,t_start,t_end,size,mass,complete,counted\n";

// Three members (avalanche: size, complete, counted; the first avalanche, from the fill, is never counted):
//  0: 5 c, 10 c+, 20 c+, then 7 still open at the end: exits after its first clog 10 + 20 + 7 = 37, 2 clogs;
//  1: 3 c, 8 c+, 12 c+, ended clogged: 20 exits, 2 clogs;
//  2: never clogged (one open avalanche from the fill): 0 exits, 0 clogs.
// The complete counted avalanches 10, 20, 8, 12: mean 12.5 (mean_avalanche_size, as before).
// Censored: <s> = 57 / 4 = 14.25; residuals E_m - <s> C_m = 8.5, -8.5, 0: se = sqrt(3/2 * 144.5) / 4.
TEST(CensoredAvalanches, TheMeanCountsTheOpenAvalancheAndItsErrorComesFromTheMembers) {
  const fs::path dir = test::fresh_dir("censored_avalanches");
  const char* tables[3] = {"0,0,1,5,5,1,0\n1,2,3,10,10,1,1\n2,4,5,20,20,1,1\n3,6,7,7,7,0,0\n",
                           "0,0,1,3,3,1,0\n1,2,3,8,8,1,1\n2,4,5,12,12,1,1\n", "0,0,9,50,50,0,0\n"};
  std::vector<fs::path> members;
  for (int m = 0; m < 3; ++m) {
    members.push_back(dir / ("member-00" + std::to_string(m)));
    fs::create_directories(members.back());
    write_file_atomic(members.back() / "avalanches.csv", std::string(kHeader) + tables[m]);
  }
  nlohmann::json summary;
  pool_member_avalanches(members, dir / "merged", summary);
  EXPECT_EQ(summary["avalanches"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(summary["mean_avalanche_size"].get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(summary["avalanche_exits"].get<double>(), 57.0);
  EXPECT_DOUBLE_EQ(summary["mean_avalanche_size_censored"].get<double>(), 14.25);
  EXPECT_NEAR(summary["mean_avalanche_size_censored_se"].get<double>(), std::sqrt(1.5 * 144.5) / 4.0, 1e-12);
  fs::remove_all(dir);
}

TEST(CensoredAvalanches, NoClogGivesNoMeanAndOneMemberNoError) {
  const MemberAvalanches none[] = {{120.0, 0}, {80.0, 0}};
  EXPECT_TRUE(std::isnan(censored_mean_avalanche(none).mean));
  const MemberAvalanches one[] = {{30.0, 4}};
  const CensoredMean c = censored_mean_avalanche(one);
  EXPECT_DOUBLE_EQ(c.mean, 7.5);
  EXPECT_TRUE(std::isnan(c.se));
}

}  // namespace
}  // namespace dem::analysis
