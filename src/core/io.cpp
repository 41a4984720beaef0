// Owns: atomic writes, directory creation and sync, publishing a folder, sweeping stale temporaries, whole-file
// reads, each with clear errors. Not here: what is written.
#include "core/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>

namespace dem {

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(dir.string() + ": cannot create directory: " + ec.message());
}

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(path.string() + ": cannot write: " + std::strerror(errno));
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, data, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw OutputError(path.string() + ": cannot write: " + std::strerror(err));
    }
    data += w;
    left -= static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path.string() + ": cannot flush: " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path.string() + ": cannot rename into place: " + std::strerror(err));
  }
  // The rename lives in the directory: sync it too, or a power loss can bring back the old file (or none).
  sync_directory(path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path(),
                 "after writing " + path.filename().string());
}

void sync_directory(const std::filesystem::path& dir, std::string_view after) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw OutputError(dir.string() + ": cannot open directory to sync it: " + std::strerror(errno));
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0 && err != EINVAL && err != EROFS)  // EINVAL/EROFS: a file system without directory sync
    throw OutputError(dir.string() + ": cannot sync directory " + std::string(after) + ": " + std::strerror(err));
}

void publish_folder(const std::filesystem::path& tmp, const std::filesystem::path& final_dir, std::string_view what) {
  std::filesystem::remove_all(final_dir);
  std::error_code ec;
  std::filesystem::rename(tmp, final_dir, ec);
  if (ec) throw OutputError(final_dir.string() + ": cannot rename " + std::string(what) + " into place: " + ec.message());
  sync_directory(final_dir.parent_path().empty() ? std::filesystem::path(".") : final_dir.parent_path(),
                 "after renaming " + final_dir.filename().string() + " into place");
}

void remove_stale_temporaries(const std::filesystem::path& dir) {
  static const std::regex kTmp(R"(.*\.tmp\.[0-9]+)");
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && std::regex_match(e.path().filename().string(), kTmp))
      std::filesystem::remove(e.path(), ec);
}

std::optional<std::string> try_read_file(const std::filesystem::path& path, std::string_view what, std::string& error) {
  // open + read rather than an ifstream: an ifstream reads a directory or an unreadable file as empty.
  const std::string name = path.string() + ": ";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = name + "cannot open " + std::string(what) + ": " + std::strerror(errno);
    return std::nullopt;
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    error = name + "is a directory, not a " + std::string(what);
    return std::nullopt;
  }
  std::string text;
  char buf[65536];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      error = name + "cannot read " + std::string(what) + ": " + std::strerror(err);
      return std::nullopt;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

}  // namespace dem
