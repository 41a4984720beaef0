// Owns: lock_folder (flock on a folder or a lock file, held until exit, once per path per process).
// Not here: which folders are locked (cli/run.cpp, ensemble/ensemble.cpp, ensemble/piles.cpp).
#include "core/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <vector>

#include "core/errors.hpp"

namespace dem {

void lock_folder(const std::filesystem::path& target, const std::string& who) {
  static std::mutex m;
  static std::vector<std::string> held;  // a study locks its piles folder once per case: the first one holds
  const std::lock_guard<std::mutex> g(m);
  const std::string key = std::filesystem::absolute(target).lexically_normal().string();
  for (const auto& h : held)
    if (h == key) return;
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(target, ec);
  const int fd = folder ? ::open(target.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)
                        : ::open(target.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(target.string() + ": cannot open to lock: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    const std::filesystem::path where = folder ? target : target.parent_path();
    if (err == EWOULDBLOCK) throw ConfigError(where.string() + ": another silodem " + who + " in this folder");
    throw OutputError(target.string() + ": cannot lock: " + std::strerror(err));
  }
  held.push_back(key);  // fd stays open (and locked) until exit
}

}  // namespace dem
