// Owns: what every command shares: config resolution (--set, validation, kernel) and the one place an
// escaping exception becomes a message and an exit status. Not here: the commands, the taxonomy (core/errors.hpp).
#include <cstdio>
#include <stdexcept>

#include "cli/cli.hpp"
#include "core/errors.hpp"
#include "kernels/contact_kernel.hpp"
#include "sim/simulation.hpp"

namespace dem::cli {

const KernelInfo& resolve_config(SimConfig& cfg, const std::vector<std::string>& sets) {
  for (const auto& s : sets) apply_override(cfg, s);
  cfg.validate();
  return kernel_for(cfg);  // run.kernel, or auto's first kernel here, for the run's contact law
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    const int status = exit_status_of(e);
    const char* what = status == kExitBadInput                   ? "error"
                       : dynamic_cast<const RunError*>(&e)       ? "run failed"
                       : dynamic_cast<const OutputError*>(&e)    ? "output failed"
                                                                 : "failed";
    std::fprintf(stderr, "silodem: %s: %s\n", what, e.what());
    return status;
  }
}

}  // namespace dem::cli
