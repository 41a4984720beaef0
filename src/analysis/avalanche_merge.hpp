// Owns: pooling the avalanches of an ensemble's members (every member's counted avalanche sizes into one sample)
// for the merged summary.json and merged/avalanches.csv. Not here: one run's avalanches (run/avalanches.hpp).
#pragma once
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem::analysis {

// True when the member's summary.json says it ran with clogging on (it has the key "avalanches").
bool member_has_avalanches(const nlohmann::json& member_summary);

// Reads every member's avalanches.csv (ConfigError naming a missing or malformed one, before anything is
// written), writes merged_dir/avalanches.csv (member,size: the pooled counted sizes, member by member) and adds
// the pooled statistics' summary keys (run/avalanches.hpp avalanche_summary_keys, `clogs` left out) to `summary`.
void pool_member_avalanches(const std::vector<std::filesystem::path>& member_dirs,
                            const std::filesystem::path& merged_dir, nlohmann::json& summary);

}  // namespace dem::analysis
