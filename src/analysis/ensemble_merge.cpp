// Owns: merge_members and analyze_directory (ensemble_merge.hpp), and write_analysis_outputs
// (run_outputs.hpp). Not here: the arithmetic of fields and tables.
#include "analysis/ensemble_merge.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "analysis/avalanche_merge.hpp"
#include "analysis/block_autocorrelation.hpp"
#include "analysis/field_errors.hpp"
#include "analysis/fields_vti.hpp"
#include "analysis/paper_quantities.hpp"
#include "analysis/run_outputs.hpp"
#include "core/config.hpp"
#include "core/io.hpp"
#include "core/provenance.hpp"
#include "run/run_summary.hpp"

namespace dem::analysis {

void write_analysis_outputs(const std::filesystem::path& dir, const StoredFields& stored) {
  AnalysisSet set;
  set.params = stored.params;
  set.merged = derive_fields(stored.acc, stored.params);
  if (stored.members > 1) set.members = stored.member_fields;
  else set.members = {member_fields(set.merged, stored.acc.grid)};
  ensure_directory(dir);
  write_fields_h5(dir / "fields.h5", stored, set.merged);
  // The same fields for ParaView, with a merge's standard errors.
  write_fields_vti(dir / "fields.vti", set.merged, stored.field_se ? &*stored.field_se : nullptr);
  write_tables(dir, set);
}

namespace {

double summary_number(const nlohmann::json& j, const char* key, const std::filesystem::path& file) {
  if (!j.contains(key) || !j[key].is_number()) throw ConfigError(file.string() + ": no number '" + key + "'");
  return j[key].get<double>();
}

double optional_number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

// What the merge takes from each member folder, read and checked before anything is written.
struct MemberRecords {
  std::vector<StoredFields> fields;
  std::vector<double> rates, mass_rates, overheads;
  nlohmann::json resumes = nlohmann::json::object();  // member folder name -> the steps it resumed from
  bool clogging = false;  // the members ran with clogging on: their avalanches are pooled
  std::vector<BlockPlace> blocks;  // each member's chain and block, when every member is a chain's block
};

// A chain's block (ensemble/chain_blocks.hpp) has integer "chain" and "block" keys in its summary.json.
bool read_block_place(const nlohmann::json& j, BlockPlace& at) {
  if (!j.contains("chain") || !j.contains("block") || !j["chain"].is_number_integer() ||
      !j["block"].is_number_integer())
    return false;
  at = {j["chain"].get<int>(), j["block"].get<int>()};
  return true;
}

MemberRecords read_members(const std::vector<std::filesystem::path>& member_dirs) {
  MemberRecords rec;
  bool all_blocks = true;
  for (const auto& dir : member_dirs) {
    rec.fields.push_back(read_fields_h5(dir / "fields.h5"));
    if (rec.fields.back().members != 1)
      throw ConfigError((dir / "fields.h5").string() + ": holds a merged ensemble, not one member");
    const auto summary_path = dir / kSummaryFileName;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(summary_path));
    } catch (const std::exception& e) {
      throw ConfigError(summary_path.string() + ": missing or not valid JSON (" + e.what() + ")");
    }
    rec.rates.push_back(summary_number(j, "discharge_rate", summary_path));
    rec.mass_rates.push_back(optional_number(j, "discharge_mass_rate"));
    rec.overheads.push_back(optional_number(j, "sampling_overhead"));
    rec.resumes[dir.filename().string()] = j.contains("resumes") ? j["resumes"] : nlohmann::json::array();
    rec.clogging = rec.clogging || member_has_avalanches(j);
    BlockPlace at;
    all_blocks = all_blocks && read_block_place(j, at);
    rec.blocks.push_back(at);
  }
  if (!all_blocks) rec.blocks.clear();
  return rec;
}

// The members' kernels, in first-seen order ("avx2" or "avx2, scalar").
std::string kernels_of(const std::vector<StoredFields>& members) {
  std::vector<std::string> kernels;
  for (const auto& m : members)
    if (std::find(kernels.begin(), kernels.end(), m.kernel) == kernels.end()) kernels.push_back(m.kernel);
  std::string out;
  for (const auto& k : kernels) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// The summed accumulators, and the per-member fields and standard errors that come from each member's own sums.
StoredFields pool_members(const MemberRecords& rec, const std::vector<std::filesystem::path>& member_dirs) {
  const auto& members = rec.fields;
  StoredFields merged;
  merged.acc = members.front().acc;
  merged.params = members.front().params;
  merged.config_toml = members.front().config_toml;
  merged.kernel = kernels_of(members);
  for (std::size_t k = 1; k < members.size(); ++k) {
    const auto& m = members[k];
    if (!merged.acc.grid.compatible(m.acc.grid) || m.params.min_samples != merged.params.min_samples ||
        m.params.diameter != merged.params.diameter || m.params.density != merged.params.density ||
        m.params.gravity != merged.params.gravity)
      throw ConfigError((member_dirs[k] / "fields.h5").string() +
                        ": grid or parameters differ from " + (member_dirs[0] / "fields.h5").string());
    merged.acc.merge(m.acc);
  }
  merged.members = static_cast<int64_t>(members.size());
  std::vector<DerivedFields> own;  // each member's fields from its own sums
  for (const auto& m : members) {
    own.push_back(derive_fields(m.acc, m.params));
    merged.member_fields.push_back(member_fields(own.back(), merged.acc.grid));
  }
  merged.field_se = field_standard_errors(own, merged.acc.grid);
  merged.member_discharge_rates = rec.rates;
  return merged;
}

nlohmann::json merged_summary(const MemberRecords& rec, const StoredFields& merged,
                              const std::vector<std::filesystem::path>& member_dirs) {
  const MeanSe rate = mean_se(rec.rates), mass = mean_se(rec.mass_rates), over = mean_se(rec.overheads);
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json summary = {{"members", rec.fields.size()},
                            {"discharge_rate", num(rate.mean)},
                            {"discharge_rate_se", num(rate.se)},
                            {"discharge_mass_rate", num(mass.mean)},
                            {"discharge_mass_rate_se", num(mass.se)},
                            {"sampling_overhead", num(over.mean)},
                            {"samples", merged.acc.samples}};
  // Folder names only, relative to the ensemble folder: a study can be moved or copied and re-analysed.
  nlohmann::json dirs = nlohmann::json::array();
  for (const auto& d : member_dirs) dirs.push_back(d.filename().string());
  summary["member_dirs"] = dirs;
  summary["kernel"] = merged.kernel;
  for (const auto& [key, value] : provenance_fields()) summary[key] = value;  // the merging process's
  summary["resumes"] = rec.resumes;
  return summary;
}

}  // namespace

void merge_members(const std::vector<std::filesystem::path>& member_dirs, const std::filesystem::path& merged_dir) {
  if (member_dirs.empty()) throw ConfigError(merged_dir.string() + ": no members to merge");
  // Read and check everything first: a bad member leaves nothing written.
  const MemberRecords rec = read_members(member_dirs);
  const StoredFields merged = pool_members(rec, member_dirs);
  nlohmann::json pooled = nlohmann::json::object();  // before the fields: a bad avalanches.csv writes nothing else
  if (rec.clogging) pool_member_avalanches(member_dirs, merged_dir, pooled);
  write_analysis_outputs(merged_dir, merged);
  nlohmann::json summary = merged_summary(rec, merged, member_dirs);
  for (const auto& [key, value] : pooled.items()) summary[key] = value;
  if (!rec.blocks.empty() && rec.fields.size() > 1) {  // blocks of chains: are they independent samples?
    const BlockAutocorrelation ac =
        block_autocorrelation(merged.acc.grid, merged.member_fields, rec.rates, rec.blocks);
    write_file_atomic(merged_dir / "tables" / kBlockAutocorrelationTable, ac.table_csv);
    summary["block_autocorrelation"] = ac.summary;
  }
  write_file_atomic(merged_dir / kSummaryFileName, summary.dump(2) + "\n");
}

void analyze_directory(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw ConfigError(dir.string() + ": not a directory");
  std::vector<std::filesystem::path> member_dirs;
  // Finished members only: member-<digits>, never an unfinished member-NNN.tmp.
  auto is_member = [](const std::string& name) {
    return name.size() > 7 && name.rfind("member-", 0) == 0 &&
           std::all_of(name.begin() + 7, name.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_directory() && is_member(e.path().filename().string())) member_dirs.push_back(e.path());
  std::sort(member_dirs.begin(), member_dirs.end());
  if (!member_dirs.empty()) {
    merge_members(member_dirs, dir / kMergedDirName);
    return;
  }
  const StoredFields stored = read_fields_h5(dir / "fields.h5");
  write_analysis_outputs(dir, stored);
}

}  // namespace dem::analysis
