// Owns: the API that merges members' stored accumulators and recomputes derived tables (used by
// `silodem analyze` and `silodem ensemble`). Not here: the accumulators or derived fields themselves.
#pragma once
#include <filesystem>
#include <vector>

namespace dem::analysis {

inline constexpr const char* kMergedDirName = "merged";  // an ensemble's merged results: DIR/merged

// Merges the accumulators stored in each member folder (fields.h5, summary.json) into merged_dir:
// fields.h5, tables/*.csv, summary.json with `members`, `discharge_rate`, `discharge_rate_se`.
// Per-member quantities (h_e, v_e, ...) get their mean and standard error across members.
// Throws std::runtime_error naming the file when a member's results are missing or corrupt.
void merge_members(const std::vector<std::filesystem::path>& member_dirs, const std::filesystem::path& merged_dir);

// `silodem analyze DIR`: when DIR holds member-*/ folders, (re)merges them into DIR/merged; otherwise
// recomputes DIR/tables and DIR/fields.h5's derived datasets from DIR's stored accumulators.
void analyze_directory(const std::filesystem::path& dir);

}  // namespace dem::analysis
