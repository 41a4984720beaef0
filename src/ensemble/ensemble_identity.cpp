// Owns: claim_ensemble_folder (ensemble_identity.hpp) and check_ensemble_config (ensemble.hpp).
// Not here: the lock itself (core/folder_lock.cpp), members.
#include "ensemble/ensemble_identity.hpp"

#include "core/folder_lock.hpp"
#include "core/io.hpp"
#include "ensemble/chain_blocks.hpp"
#include "ensemble/ensemble.hpp"

namespace dem {
namespace fs = std::filesystem;

void check_ensemble_config(const SimConfig& base, const fs::path& dir, int chains) {
  const fs::path path = dir / ensemble_detail::kEnsembleConfigFileName;
  if (!fs::exists(path)) return;
  const std::string mine = ensemble_detail::ensemble_identity(base, chains);
  const std::string stored = read_file<ConfigError>(path, "ensemble config");
  if (stored != mine)
    throw ConfigError(dir.string() + " holds an ensemble of another config (" +
                      config_differences(stored, mine, std::string("stored in ") + ensemble_detail::kEnsembleConfigFileName) +
                      "): use another --out, or delete the folder");
}

void ensemble_detail::claim_ensemble_folder(const SimConfig& base, const fs::path& dir, bool lock, int chains) {
  ensure_directory(dir);
  // Two local ensembles in one folder would race.
  if (lock) lock_folder(dir / kLockFileName, "ensemble is running");
  // The ensemble's identity: the base config. Resuming with another config would mix members of two studies.
  if (fs::exists(dir / kEnsembleConfigFileName)) return check_ensemble_config(base, dir, chains);
  write_file_atomic(dir / kEnsembleConfigFileName, ensemble_identity(base, chains));
}

}  // namespace dem
