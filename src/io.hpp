// Owns: atomic file output (temporary file, fsync, rename) and the run's plain outputs: discharge.csv,
// summary.json, config.toml. Not here: fields.h5 and tables (analysis/), checkpoints (checkpoint.hpp).
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>

namespace dem {

// An output that could not be written (full disk, unwritable directory). Callers exit with status 1.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path` through `path.tmp.<pid>`, fsyncs, renames: a reader sees the old file or the
// whole new one, never a torn one. Throws OutputError naming the file and the reason.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
// Creates `dir` (and parents); throws OutputError when it cannot.
void ensure_directory(const std::filesystem::path& dir);
std::string read_file(const std::filesystem::path& path);  // throws std::runtime_error naming the file

}  // namespace dem
