// Owns: pool_member_avalanches (avalanche_merge.hpp).
// Not here: the statistics (run/avalanches.cpp), the rest of the merge (ensemble_merge.cpp).
#include "analysis/avalanche_merge.hpp"

#include "core/csv.hpp"
#include "core/io.hpp"
#include "run/avalanches.hpp"

namespace dem::analysis {

bool member_has_avalanches(const nlohmann::json& member_summary) { return member_summary.contains("avalanches"); }

void pool_member_avalanches(const std::vector<std::filesystem::path>& member_dirs,
                            const std::filesystem::path& merged_dir, nlohmann::json& summary) {
  std::vector<std::vector<double>> per_member;
  for (const auto& dir : member_dirs) per_member.push_back(counted_avalanche_sizes(dir / kAvalanchesFileName));
  std::vector<double> pooled;
  CsvWriter table({"member", "size"}, 10);
  for (std::size_t m = 0; m < per_member.size(); ++m)
    for (double s : per_member[m]) {
      pooled.push_back(s);
      table.row({static_cast<double>(m), s});
    }
  ensure_directory(merged_dir);
  write_file_atomic(merged_dir / kAvalanchesFileName, table.str());
  const nlohmann::json keys = avalanche_summary_keys(avalanche_stats(pooled), -1);
  for (const auto& [key, value] : keys.items()) summary[key] = value;
}

}  // namespace dem::analysis
