// Owns: the mapping of exception types to exit status and message.
// Not here: the commands.
#include <cstdio>
#include <stdexcept>

#include "cli.hpp"
#include "config.hpp"
#include "io.hpp"
#include "run_driver.hpp"

namespace dem::cli {

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "silodem: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "silodem: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const RunError& e) {
    std::fprintf(stderr, "silodem: run failed: %s\n", e.what());
    return kExitRunFailure;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "silodem: output failed: %s\n", e.what());
    return kExitRunFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silodem: failed: %s\n", e.what());
    return kExitRunFailure;
  }
}

}  // namespace dem::cli
