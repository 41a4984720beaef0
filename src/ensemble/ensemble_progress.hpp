// Owns: ProgressLine, the ensemble's progress lines on stderr (members done and running, mean time per member,
// ETA), and the message of an ensemble stopped by a signal. Not here: what the members do.
#pragma once
#include <chrono>
#include <string>

namespace dem::ensemble_detail {

class ProgressLine {
 public:
  ProgressLine(std::string label, int total, int reused, int jobs, bool quiet);
  void member_finished(double seconds);
  // A line now (force) or when the last one is kProgressEverySeconds old; nothing when quiet.
  void print(int running, bool force);

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  int total_, done_, jobs_;
  bool quiet_;
  Clock::time_point start_, last_;
  int finished_here_ = 0;
  double member_seconds_ = 0.0;
};

// "stopped by SIGINT; finished members are kept and interrupted ones resume ...: rerun the same command"
std::string stopped_by_signal(int sig);

}  // namespace dem::ensemble_detail
