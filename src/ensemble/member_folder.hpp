// Owns: the life of one member's folder in an ensemble: DIR/member-NNN.tmp while it runs (its input.toml, its
// checkpoint, its log), resumable or started afresh, then renamed whole into DIR/member-NNN. Not here: running
// it (member_process.hpp, rank_scheduler.cpp), the ensemble's own files (ensemble_identity.hpp).
#pragma once
#include <filesystem>
#include <optional>

#include "ensemble/ensemble.hpp"
#include "run/checkpoint.hpp"

namespace dem::ensemble_detail {

inline constexpr const char* kMemberInputFileName = "input.toml";  // the member's config, as its process reads it
inline constexpr const char* kMemberLogFileName = "log.txt";       // the member process's stdout and stderr

std::filesystem::path member_dir(const std::filesystem::path& dir, int k);  // DIR/member-NNN
std::filesystem::path member_tmp(const std::filesystem::path& dir, int k);  // DIR/member-NNN.tmp
inline std::filesystem::path member_log(const std::filesystem::path& dir, int k) {
  return member_tmp(dir, k) / kMemberLogFileName;
}

// Member k's config: member_config(base, k), or in an ensemble of chains its chain's (chain_blocks.hpp).
SimConfig config_of_member(const SimConfig& base, int k, int chains);
// An interrupted attempt that left a checkpoint (and the very input it was started from) is continued.
bool resumable(const SimConfig& base, const std::filesystem::path& dir, int k, int chains);
// A fresh start of member k: its input.toml, and with a shared pile its start checkpoint (the pile with its
// config), or for a chain's later block the end of the block before (chain_blocks.hpp), which `silodem run
// --resume` continues like any checkpoint. Returns that checkpoint (nullopt: its own fill).
std::optional<CheckpointData> start_member(const SimConfig& base, const std::filesystem::path& dir, int k,
                                           const EnsembleOptions& opts);
// Moves a complete member into place: the folder appears with its summary.json or not at all. A chain's block
// gets its chain and block keys first, and its predecessor's end state goes once it is in place.
void publish_member(const std::filesystem::path& dir, int k, int chains);
// Drops member k's checkpoint (one that cannot be continued), so its next start is a fresh one.
void drop_member_checkpoint(const std::filesystem::path& dir, int k);

}  // namespace dem::ensemble_detail
