// Owns: lock_folder, the one exclusive lock that keeps a second silodem process out of a folder it is writing
// (a run's --out, an ensemble's folder, a study's piles). Not here: what each of them writes there.
#pragma once
#include <filesystem>
#include <string>

namespace dem {

inline constexpr const char* kLockFileName = ".lock";  // an ensemble's and a piles folder's lock file

// Takes an exclusive flock on `target` for the rest of this process's life (taking it again in the same process
// is a no-op): an existing folder is locked itself (nothing is written into it); any other path is a lock file,
// created. The lock goes with the process (exit, crash, kill); close-on-exec, so children never hold it.
// Throws ConfigError("<folder>: another silodem <who> in this folder") when another process holds it,
// OutputError naming the path when it cannot be opened.
void lock_folder(const std::filesystem::path& target, const std::string& who);

}  // namespace dem
