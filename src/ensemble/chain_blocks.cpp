// Owns: chain_blocks.hpp: block starts from a predecessor's end state, the summary keys, the identity text.
// Not here: the run of a block (run_driver.cpp: a block start is a checkpoint like any other), scheduling.
#include "ensemble/chain_blocks.hpp"

#include <nlohmann/json.hpp>

#include "core/io.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/member_folder.hpp"

namespace dem::ensemble_detail {
namespace fs = std::filesystem;

std::string ensemble_identity(const SimConfig& base, int chains) {
  std::string text = base.to_toml();
  if (chains > 0) text += "\n[ensemble]\nprotocol = \"chains\"\nchains = " + std::to_string(chains) + "\n";
  return text;
}

CheckpointData block_start_from(const fs::path& dir, int k, int chains, const SimConfig& block_cfg) {
  const int prev = chain_predecessor(k, chains);
  const fs::path file = member_dir(dir, prev) / kFinalStateFileName;
  CheckpointData c = read_checkpoint(file);
  if (c.config_toml != block_cfg.to_toml())
    throw CheckpointError(file.string() + ": the end state of another config (" +
                          config_differences(c.config_toml, block_cfg.to_toml(), "the end state") + ")");
  if (c.progress.phase != RunPhase::kRecorded || c.progress.phase_steps != block_cfg.run_steps)
    throw CheckpointError(file.string() + ": not the end state of a finished block");
  RunProgressState& g = c.progress;
  g.phase = RunPhase::kTransient;
  g.phase_steps = block_cfg.run_transient_steps;
  g.fill_source = std::string(kBlockSourcePrefix) + member_name(prev);
  g.resumes.clear();
  g.exits_before_recording = 0;
  g.wall_fill = g.wall_transient = g.wall_recorded = 0.0;
  g.neighbor_builds = 0;
  // The previous blocks' exits but the last (the clog detector measures the time since the last exit); an open
  // clog keeps its place after it.
  if (c.exits.size() > 1) c.exits.erase(c.exits.begin(), c.exits.end() - 1);
  std::vector<ClogRecord> open;
  if (g.clog.clogged()) {
    open.push_back(g.clog.clogs.back());
    open.back().exits_at = c.exits.size();
  }
  g.clog.clogs = std::move(open);
  c.observer_states.clear();
  return c;
}

void stamp_block(const fs::path& summary_file, int k, int chains) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(summary_file));
  } catch (const std::exception& e) {
    throw RunError(summary_file.string() + ": not valid JSON (" + e.what() + ")");
  }
  const BlockPlace at = block_place(k, chains);
  j["chain"] = at.chain;
  j["block"] = at.block;
  write_file_atomic(summary_file, j.dump(2) + "\n");
}

void retire_predecessor_state(const fs::path& dir, int k, int chains) {
  const int prev = chain_predecessor(k, chains);
  if (prev < 0) return;
  std::error_code ec;
  fs::remove(member_dir(dir, prev) / kFinalStateFileName, ec);
}

}  // namespace dem::ensemble_detail
