// Owns: ProgressLine and stopped_by_signal (ensemble_progress.hpp).
// Not here: scheduling (local_scheduler.cpp, rank_scheduler.cpp).
#include "ensemble/ensemble_progress.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <sstream>

namespace dem::ensemble_detail {
namespace {

constexpr double kProgressEverySeconds = 30.0;  // [s] heartbeat line while members run (non-tty logs)

double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

ProgressLine::ProgressLine(std::string label, int total, int reused, int jobs, bool quiet)
    : label_(std::move(label)), total_(total), done_(reused), jobs_(jobs), quiet_(quiet), start_(Clock::now()),
      last_(start_) {}

void ProgressLine::member_finished(double seconds) {
  ++done_;
  ++finished_here_;
  member_seconds_ += seconds;
}

void ProgressLine::print(int running, bool force) {
  const auto now = Clock::now();
  if (quiet_ || (!force && seconds_between(last_, now) < kProgressEverySeconds)) return;
  last_ = now;
  std::ostringstream s;
  s << "ensemble" << (label_.empty() ? "" : " " + label_) << ": " << done_ << "/" << total_ << " members done, "
    << running << " running";
  if (finished_here_ > 0) {
    // Remaining members run `jobs_` at a time, each taking the mean time of those finished so far.
    const double mean = member_seconds_ / finished_here_;
    const double eta = mean * static_cast<double>(total_ - done_) / std::max(1, jobs_);
    s << ", " << static_cast<int>(mean) << " s per member, ETA " << static_cast<int>(eta) << " s";
  } else {
    s << ", ETA after the first member";
  }
  s << " (" << static_cast<int>(seconds_between(start_, now)) << " s elapsed)";
  std::fprintf(stderr, "%s\n", s.str().c_str());
  std::fflush(stderr);
}

std::string stopped_by_signal(int sig) {
  return std::string("stopped by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
         "; finished members are kept and interrupted ones resume from their checkpoints: rerun the same command";
}

}  // namespace dem::ensemble_detail
