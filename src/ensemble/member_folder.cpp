// Owns: member folders (member_folder.hpp) and the member names, configs and "finished" test of ensemble.hpp.
// Not here: the processes that run members (member_process.cpp), the ensemble folder's identity.
#include "ensemble/member_folder.hpp"

#include <cstdio>
#include <string>

#include "core/io.hpp"
#include "core/rng.hpp"
#include "ensemble/chain_blocks.hpp"
#include "ensemble/piles.hpp"
#include "run/run_summary.hpp"

namespace dem {
namespace fs = std::filesystem;

SimConfig member_config(const SimConfig& base, int k) {
  SimConfig cfg = base;
  cfg.run_seed = static_cast<int64_t>(member_seed(static_cast<uint64_t>(base.run_seed), static_cast<uint64_t>(k)));
  cfg.run_threads = 1;
  return cfg;
}

std::string member_name(int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "member-%03d", k);
  return buf;
}

bool member_finished(const fs::path& dir, int k) {
  return fs::exists(ensemble_detail::member_dir(dir, k) / kSummaryFileName);
}

namespace ensemble_detail {
namespace {

void write_member_input(const SimConfig& cfg, const fs::path& dir, int k) {
  const fs::path tmp = member_tmp(dir, k);
  fs::remove_all(tmp);  // a crashed attempt's leftovers
  ensure_directory(tmp);
  write_file_atomic(tmp / kMemberInputFileName, cfg.to_toml());
}

const std::string& pile_of(const EnsembleOptions& opts, int k) {
  static const std::string own;
  return k < static_cast<int>(opts.member_piles.size()) ? opts.member_piles[k] : own;
}

}  // namespace

SimConfig config_of_member(const SimConfig& base, int k, int chains) {
  return member_config(base, chains > 0 ? block_place(k, chains).chain : k);
}

fs::path member_dir(const fs::path& dir, int k) { return dir / member_name(k); }
fs::path member_tmp(const fs::path& dir, int k) { return dir / (member_name(k) + ".tmp"); }

bool resumable(const SimConfig& base, const fs::path& dir, int k, int chains) {
  const fs::path tmp = member_tmp(dir, k);
  if (!fs::exists(tmp / kCheckpointFileName) || !fs::exists(tmp / kMemberInputFileName)) return false;
  try {
    return read_file(tmp / kMemberInputFileName) == config_of_member(base, k, chains).to_toml();
  } catch (const std::exception&) {
    return false;
  }
}

std::optional<CheckpointData> start_member(const SimConfig& base, const fs::path& dir, int k,
                                           const EnsembleOptions& opts) {
  const SimConfig cfg = config_of_member(base, k, opts.chains);
  const std::string& pile = pile_of(opts, k);
  if (pile.empty() && chain_predecessor(k, opts.chains) < 0) {
    write_member_input(cfg, dir, k);
    return std::nullopt;
  }
  // Refuses a bad pile or end state before anything is written.
  CheckpointData c = pile.empty() ? block_start_from(dir, k, opts.chains, cfg)
                                  : member_start_from_pile(opts.piles_dir, pile, cfg);
  write_member_input(cfg, dir, k);
  write_checkpoint(member_tmp(dir, k) / kCheckpointFileName, c);
  return c;
}

void publish_member(const fs::path& dir, int k, int chains) {
  const fs::path tmp = member_tmp(dir, k);
  if (!fs::exists(tmp / kSummaryFileName))
    throw RunError(member_name(k) + ": finished without " + kSummaryFileName + " (log: " + member_log(dir, k).string() +
                   ")");
  if (chains > 0 && !fs::exists(tmp / kFinalStateFileName))
    throw RunError(member_name(k) + ": a chain block finished without " + kFinalStateFileName);
  if (chains > 0) stamp_block(tmp / kSummaryFileName, k, chains);
  fs::remove(tmp / kMemberInputFileName);
  fs::remove(tmp / kCheckpointFileName);  // a resume point, not a result
  publish_folder(tmp, member_dir(dir, k), "member");  // durable before the member counts as finished
  retire_predecessor_state(dir, k, chains);
}

void drop_member_checkpoint(const fs::path& dir, int k) { fs::remove(member_tmp(dir, k) / kCheckpointFileName); }

}  // namespace ensemble_detail
}  // namespace dem
