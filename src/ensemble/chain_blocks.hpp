// Owns: a study chain's blocks (EnsembleOptions::chains): which member is which block of which chain, a block's
// config, its start from the end of the chain's previous block, the chain and block keys of its summary.json.
// Not here: scheduling blocks (local_scheduler.cpp, rank_scheduler.cpp), member folders (member_folder.hpp).
#pragma once
#include <filesystem>
#include <string>

#include "analysis/block_autocorrelation.hpp"
#include "core/config.hpp"
#include "run/checkpoint.hpp"

namespace dem::ensemble_detail {

// A finished block's end state (its member folder), kept until the chain's next block is finished.
inline constexpr const char* kFinalStateFileName = "final_state.bin";

using analysis::BlockPlace;  // a block's chain and block, as the merge reads them back from summary.json
// Member k of an ensemble of `chains` chains (> 0): block k / chains of chain k % chains.
inline BlockPlace block_place(int k, int chains) { return {k % chains, k / chains}; }
// The member whose end state member k starts from: k - chains, or -1 (independent members, a chain's first block).
inline int chain_predecessor(int k, int chains) { return chains > 0 && k >= chains ? k - chains : -1; }
// The ensemble's identity text (ensemble.toml): the base config, and with chains the protocol.
std::string ensemble_identity(const SimConfig& base, int chains);

// The start of block k (> 0 in its chain) from its predecessor's end state (DIR/member-<k - chains>/final_state.bin):
// the same config, the transient done (block_start in run/checkpoint.hpp), the exits but the last and the closed
// clogs dropped (they are the previous blocks': discharge.csv and the avalanches are each block's own, the last exit
// kept before recording as the clog detector's reference; an open clog stays open), wall times from 0. Throws
// CheckpointError (missing, corrupt, another config).
CheckpointData block_start_from(const std::filesystem::path& dir, int k, int chains, const SimConfig& block_cfg);

// Adds "chain" and "block" to a finished block's summary.json (in its tmp folder), atomically.
void stamp_block(const std::filesystem::path& summary_file, int k, int chains);
// After block k is published: its predecessor's end state is no longer needed.
void retire_predecessor_state(const std::filesystem::path& dir, int k, int chains);

}  // namespace dem::ensemble_detail
