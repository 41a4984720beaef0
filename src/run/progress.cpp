// Owns: formatting and pacing of progress lines on stderr.
// Not here: the loop that calls update().
#include "run/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace dem {

Progress::Progress(std::string label, int64_t total_steps, std::size_t particles, int64_t log_every)
    : label_(std::move(label)),
      total_(total_steps),
      particles_(particles),
      log_every_(log_every),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(int64_t done, int64_t total) {
  total_ = total;
  update(done);
}

void Progress::update(int64_t done) {
  const bool due_log = !tty_ && done - last_logged_ >= log_every_;
  if (!tty_ && !due_log) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_ && std::chrono::duration<double>(now - last_print_).count() < 0.25) return;
  last_print_ = now;
  last_logged_ = done;
  const double t = elapsed_seconds();
  const double rate = t > 0 ? static_cast<double>(done) / t : 0.0;
  const double eta = rate > 0 && total_ > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const double pct = total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 0.0;
  std::fprintf(stderr, "%s%s: %5.1f%% (%lld/%lld steps)  ETA %6.0f s  %.3g particle-steps/s%s", tty_ ? "\r" : "",
               label_.c_str(), pct, static_cast<long long>(done), static_cast<long long>(total_), eta,
               rate * static_cast<double>(particles_), tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void Progress::finish() {
  const double t = elapsed_seconds();
  std::fprintf(stderr, "%s%s: done in %.1f s%s\n", tty_ ? "\r" : "", label_.c_str(), t,
               tty_ ? "                                                  " : "");
}

}  // namespace dem
