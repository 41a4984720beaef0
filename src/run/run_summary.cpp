// Owns: summary_json, the one place a RunSummary becomes summary.json's keys.
// Not here: the summary's values (run_driver.cpp), writing the file (run_driver.cpp finish).
#include "run/run_summary.hpp"

#include <stdexcept>

namespace dem {

nlohmann::json summary_json(const RunSummary& s, const nlohmann::json& observer_keys) {
  nlohmann::json j = {
      {"particles", s.particles},
      {"steps", s.steps},
      {"transient_steps", s.transient_steps},
      {"fill_steps", s.fill_steps},
      {"fill_source", s.fill_source},
      {"dt", s.dt},
      {"seed", s.seed},
      {"kernel", s.kernel},
      {"threads", s.threads},
      {"orifice_width", s.orifice_width},
      {"width", s.width},
      {"mean_diameter", s.mean_diameter},
      {"exits_recorded", s.exits_recorded},
      {"discharge_rate", s.discharge_rate},
      {"discharge_mass_rate", s.discharge_mass_rate},
      {"particle_steps_per_second", s.particle_steps_per_second},
      {"wall_seconds",
       {{"fill", s.wall_seconds.fill}, {"transient", s.wall_seconds.transient}, {"recorded", s.wall_seconds.recorded}}},
      {"neighbor_builds", s.neighbor_builds},
      {"insertion_band_lo", s.insertion_band_lo},
      {"state_hash", s.state_hash},
      {"resumes", s.resumes},
  };
  // What made this result (`silodem --version`, the machine, the invocation); kernel and threads are above.
  for (const auto& [key, value] : s.provenance) j[key] = value;
  for (const auto& [key, value] : observer_keys.items()) {
    if (j.contains(key)) throw std::logic_error("summary.json: an observer's key '" + key + "' is one of the run's");
    j[key] = value;
  }
  return j;
}

}  // namespace dem
