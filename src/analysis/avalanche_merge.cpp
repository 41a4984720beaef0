// Owns: pool_member_avalanches and censored_mean_avalanche (avalanche_merge.hpp).
// Not here: one run's avalanches and their table (run/avalanches.cpp), the rest of the merge (ensemble_merge.cpp).
#include "analysis/avalanche_merge.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/csv.hpp"
#include "core/errors.hpp"
#include "core/io.hpp"
#include "run/avalanches.hpp"

namespace dem::analysis {

namespace {

// The size of the avalanche still open when the member's run ended: the last row of its avalanches.csv when that
// row is not complete and not the first avalanche (which starts from the fill); 0 when the run ended clogged or
// never clogged. The file's form is checked by counted_avalanche_sizes first.
double open_avalanche_size(const std::filesystem::path& file) {
  std::istringstream in(read_file<ConfigError>(file, "avalanches table"));
  std::string line, last;
  std::getline(in, line);  // the header
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::vector<std::string> cells;
  std::stringstream ls(last);
  for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
  // avalanche,t_start,t_end,size,mass,complete,counted
  if (cells.size() != 7 || cells[0] == "0" || cells[5] != "0") return 0.0;
  return std::strtod(cells[3].c_str(), nullptr);
}

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

bool member_has_avalanches(const nlohmann::json& member_summary) { return member_summary.contains("avalanches"); }

CensoredMean censored_mean_avalanche(std::span<const MemberAvalanches> members) {
  CensoredMean c;
  double clogs = 0.0;
  for (const MemberAvalanches& m : members) {
    c.exits += m.exits;
    clogs += static_cast<double>(m.clogs);
  }
  if (clogs == 0.0) return c;
  c.mean = c.exits / clogs;
  const double n = static_cast<double>(members.size());
  if (members.size() < 2) return c;
  // The ratio of two totals over n independent members, linearised (delta method):
  // var(R) = n / (n - 1) * sum_m (E_m - R C_m)^2 / (sum_m C_m)^2.
  double ss = 0.0;
  for (const MemberAvalanches& m : members) {
    const double r = m.exits - c.mean * static_cast<double>(m.clogs);
    ss += r * r;
  }
  c.se = std::sqrt(n / (n - 1.0) * ss) / clogs;
  return c;
}

void pool_member_avalanches(const std::vector<std::filesystem::path>& member_dirs,
                            const std::filesystem::path& merged_dir, nlohmann::json& summary) {
  std::vector<std::vector<double>> per_member;
  std::vector<MemberAvalanches> exposure;
  for (const auto& dir : member_dirs) {
    per_member.push_back(counted_avalanche_sizes(dir / kAvalanchesFileName));
    MemberAvalanches m{open_avalanche_size(dir / kAvalanchesFileName), static_cast<int64_t>(per_member.back().size())};
    for (double s : per_member.back()) m.exits += s;
    exposure.push_back(m);
  }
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
  const CensoredMean c = censored_mean_avalanche(exposure);
  summary["avalanche_exits"] = c.exits;
  summary["mean_avalanche_size_censored"] = number_or_null(c.mean);
  summary["mean_avalanche_size_censored_se"] = number_or_null(c.se);
}

}  // namespace dem::analysis
