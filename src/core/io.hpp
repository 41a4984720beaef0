// Owns: atomic file output (temporary file, fsync, rename) and the run's plain outputs: discharge.csv,
// summary.json, config.toml. Not here: fields.h5 and tables (analysis/), checkpoints (checkpoint.hpp).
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
