// Owns: pooling the avalanches of an ensemble's members (every member's counted avalanche sizes into one sample)
// and the censored mean avalanche size, for the merged summary.json and merged/avalanches.csv.
// Not here: one run's avalanches (run/avalanches.hpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::analysis {

// True when the member's summary.json says it ran with clogging on (it has the key "avalanches").
bool member_has_avalanches(const nlohmann::json& member_summary);

// One member's (or block's) exposure to clogging: the grains that exited after its first clog, the avalanche
// still open at the end of its run included, and the clogs that ended those avalanches (its counted avalanches).
struct MemberAvalanches {
  double exits = 0.0;  // [grains]
  int64_t clogs = 0;
};
// The censored mean avalanche size <s> = sum exits / sum clogs over the members: the open avalanche's grains count
// though no clog ended it (the maximum-likelihood mean of an exponential, or geometric, law with a cut-off last
// interval; the mean of complete avalanches alone leaves the longest ones out). se: the ratio's delta-method
// standard error over the members, sqrt(n / (n - 1) sum_m (E_m - <s> C_m)^2) / sum_m C_m. mean NaN without a
// clog, se NaN with fewer than 2 members.
struct CensoredMean {
  double exits = 0.0;  // sum of the members' exits [grains]
  double mean = NAN, se = NAN;
};
CensoredMean censored_mean_avalanche(std::span<const MemberAvalanches> members);

// Reads every member's avalanches.csv (ConfigError naming a missing or malformed one, before anything is
// written), writes merged_dir/avalanches.csv (member,size: the pooled counted sizes, member by member) and adds
// to `summary` the pooled statistics' keys (run/avalanches.hpp avalanche_summary_keys, `clogs` left out: the mean
// of the complete counted avalanches, as before) and the censored mean's: avalanche_exits,
// mean_avalanche_size_censored, mean_avalanche_size_censored_se (null where NaN).
void pool_member_avalanches(const std::vector<std::filesystem::path>& member_dirs,
                            const std::filesystem::path& merged_dir, nlohmann::json& summary);

}  // namespace dem::analysis
