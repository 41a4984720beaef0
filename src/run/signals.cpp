// Owns: the async-signal-safe handler and the installation/restoration of dispositions.
// Not here: polling the flag (run_driver.cpp).
#include "run/signals.hpp"

#include <csignal>

namespace dem {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;  // process-wide by nature: signals are
struct sigaction g_old_int, g_old_term, g_old_xfsz;
int g_depth = 0;  // scopes alive (main thread only)

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal != 0) {  // second request: stop now, as the default action would
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}

}  // namespace

StopSignalScope::StopSignalScope() {
  if (g_depth++ > 0) return;
  g_stop_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // the run's blocking writes just continue
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGXFSZ, &ign, &g_old_xfsz);
}

StopSignalScope::~StopSignalScope() {
  if (--g_depth > 0) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  sigaction(SIGXFSZ, &g_old_xfsz, nullptr);
}

int pending_stop_signal() { return g_stop_signal; }

}  // namespace dem
