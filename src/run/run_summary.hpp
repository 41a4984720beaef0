// Owns: RunSummary, what one finished member reports (typed, for its observers and callers), and its one
// conversion to summary.json. Not here: computing it (run_driver.cpp), the keys observers add (their on_finish).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace dem {

inline constexpr const char* kSummaryFileName = "summary.json";

struct RunWallSeconds {
  double fill = 0.0, transient = 0.0, recorded = 0.0;  // [s] summed over the run's sessions
};

// One finished member. Each field is the summary.json key of the same name.
struct RunSummary {
  std::size_t particles = 0;
  int64_t steps = 0, transient_steps = 0, fill_steps = 0;
  std::string fill_source;  // "own", or the shared pile's id
  double dt = 0.0;
  int64_t seed = 0;
  std::string kernel;
  int64_t threads = 1;
  double orifice_width = 0.0, width = 0.0;
  double mean_diameter = 0.0;  // [d] number mean of particles.distribution's diameters (core/particle_sizes.hpp)
  std::size_t exits_recorded = 0;
  double discharge_rate = 0.0, discharge_mass_rate = 0.0;  // [1/t], [m/t] over the recorded steps
  double particle_steps_per_second = 0.0;                 // over the transient and recorded steps
  RunWallSeconds wall_seconds;
  int64_t neighbor_builds = 0;
  double insertion_band_lo = 0.0;
  std::string state_hash;
  std::vector<int64_t> resumes;  // steps this run resumed from a checkpoint at; [] if never interrupted
  std::vector<std::pair<std::string, std::string>> provenance;  // core/provenance.hpp provenance_fields()
};

// summary.json's object: the run's keys, its provenance, and the keys its observers added (a key of theirs that
// is one of the run's is a logic_error: an observer never rewrites the run's values).
nlohmann::json summary_json(const RunSummary& s, const nlohmann::json& observer_keys);

}  // namespace dem
