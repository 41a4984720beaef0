// Owns: an ensemble folder's identity and lock: DIR/ensemble.toml (the base config; another config is refused) and
// DIR/.lock (a second local ensemble in the folder is refused). Not here: its members (member_folder.hpp).
#pragma once
#include <filesystem>

#include "core/config.hpp"

namespace dem::ensemble_detail {

inline constexpr const char* kEnsembleConfigFileName = "ensemble.toml";

// Creates dir, locks it (when `lock`: a local ensemble; MPI ranks share theirs), and stores base's config (with
// chains > 0 also the protocol, chain_blocks.hpp ensemble_identity) there or checks it against the stored one. Throws
// ConfigError (another ensemble runs there, or holds another config or protocol) or OutputError.
void claim_ensemble_folder(const SimConfig& base, const std::filesystem::path& dir, bool lock, int chains);

}  // namespace dem::ensemble_detail
