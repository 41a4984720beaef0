// Owns: the progress report of a long phase: a live line (percent, ETA, particle-steps/s) on a terminal,
// plain periodic log lines otherwise. Not here: what the phase does.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace dem {

class Progress {
 public:
  Progress(std::string label, int64_t total_steps, std::size_t particles, int64_t log_every);
  void update(int64_t done);  // cheap; prints at most a few times per second
  void update(int64_t done, int64_t total);  // the same with a new estimate of the total (the fill's)
  void finish();
  double elapsed_seconds() const;

 private:
  std::string label_;
  int64_t total_;
  std::size_t particles_;
  int64_t log_every_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
  int64_t last_logged_ = 0;
};

}  // namespace dem
