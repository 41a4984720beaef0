// An example program against the installed silodem library: reads a run config with the library's own
// parser, prints what the silo holds and which build of silodem it links.
//   silodem_consumer configs/quick.toml
#include <cstdio>
#include <exception>

#include "core/config.hpp"
#include "core/provenance.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CONFIG\n", argv[0]);
    return 2;
  }
  try {
    const dem::SimConfig cfg = dem::load_config(argv[1]);
    std::printf("silodem %s (%s): W = %g, D = %g, N = %lld, dt = %g\n", dem::build_info().version.c_str(),
                dem::build_info().git_commit.c_str(), cfg.silo_width, cfg.silo_orifice_width,
                static_cast<long long>(cfg.particles_count), cfg.time_dt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
