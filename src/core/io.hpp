// Owns: atomic file output (temporary file, fsync, rename), publishing a finished folder, sweeping a killed
// writer's temporaries, and whole-file reads. Not here: fields.h5 and tables (analysis/), checkpoints (checkpoint.hpp).
#pragma once
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "core/errors.hpp"

namespace dem {

// Writes `content` to `path` through `path.tmp.<pid>`, fsyncs, renames: a reader sees the old file or the
// whole new one, never a torn one. Throws OutputError naming the file and the reason.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// Creates `dir` (and parents); throws OutputError when it cannot.
void ensure_directory(const std::filesystem::path& dir);
// fsyncs the directory `dir`, so a rename inside it survives a power loss; throws OutputError saying what it
// followed (`after`: "after writing summary.json"), except on a file system that cannot sync directories.
void sync_directory(const std::filesystem::path& dir, std::string_view after);
// Publishes the finished folder `tmp` as `final_dir` by one rename (replacing an unfinished `final_dir`, the only
// kind that can be there), durable (sync_directory) before the folder counts as finished. `what` names it in the
// OutputError ("member", "the pile").
void publish_folder(const std::filesystem::path& tmp, const std::filesystem::path& final_dir, std::string_view what);
// Removes the temporary files a killed process left in `dir` (write_file_atomic's NAME.tmp.PID, never a result),
// before a resume writes there again.
void remove_stale_temporaries(const std::filesystem::path& dir);
// The one whole-file read: the regular file `path` in full, or `error` set to "<path>: <reason>" naming
// `what` it is (cannot open, with the system's reason; a directory; a read error) and nullopt.
std::optional<std::string> try_read_file(const std::filesystem::path& path, std::string_view what, std::string& error);
// As try_read_file, throwing E(error) instead (ConfigError for inputs, CheckpointError for checkpoints).
template <class E = std::runtime_error>
std::string read_file(const std::filesystem::path& path, std::string_view what = "file") {
  std::string error;
  auto content = try_read_file(path, what, error);
  if (!content) throw E(error);
  return std::move(*content);
}

}  // namespace dem
