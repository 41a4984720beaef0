// Owns: the phase sequence of one member and the writing of its plain outputs.
// Not here: the step pipeline (simulation.cpp), the analysis (analysis/), checkpoints.
#include "run_driver.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>

#include "insertion.hpp"
#include "io.hpp"
#include "progress.hpp"
#include "state_hash.hpp"

namespace dem {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string discharge_csv(const Simulation& sim) {
  std::ostringstream s;
  s << "t,step,exited,id,mass,mass_exited\n";  // t: time since the orifice opened
  s.precision(10);
  double mass = 0.0;
  int64_t count = 0;
  for (const ExitEvent& e : sim.exits()) {
    ++count;
    mass += e.mass;
    s << static_cast<double>(e.step - sim.open_step()) * sim.config().time_dt << ',' << e.step << ',' << count << ',' << e.id << ','
      << e.mass << ',' << mass << '\n';
  }
  return s.str();
}

// Runs `steps` steps with a progress line; returns wall seconds.
double run_phase(Simulation& sim, int64_t steps, const char* label, bool quiet) {
  Progress progress(label, steps, sim.particles().size(), sim.config().run_progress_every);
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t k = 0; k < steps; ++k) {
    sim.step();
    if (!quiet && (k & 255) == 0) progress.update(k);
  }
  if (!quiet) progress.finish();
  return seconds_since(t0);
}

}  // namespace

int64_t settle_fill(Simulation& sim, bool quiet) {
  const SimConfig& cfg = sim.config();
  Progress progress("fill", cfg.fill_max_steps, sim.particles().size(), cfg.run_progress_every);
  int64_t k = 0;
  while (true) {
    for (int64_t j = 0; j < cfg.fill_check_every; ++j, ++k) sim.step();
    if (!quiet) progress.update(k);
    if (k >= cfg.fill_min_steps && sim.mean_kinetic_energy() < cfg.fill_ke_threshold) break;
    if (k >= cfg.fill_max_steps) {
      std::ostringstream s;
      s << "fill: not settled after fill.max_steps = " << cfg.fill_max_steps << " steps (mean kinetic energy "
        << sim.mean_kinetic_energy() << " > fill.ke_threshold = " << cfg.fill_ke_threshold << ")";
      throw RunError(s.str());
    }
  }
  if (!quiet) progress.finish();
  return k;
}

nlohmann::json run_member(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
                          std::vector<std::unique_ptr<RunObserver>> observers) {
  ensure_directory(out_dir);
  Simulation sim(cfg);
  if (!opts.quiet)
    std::fprintf(stderr, "silodem: N = %zu, W = %g, D = %g, dt = %g, kernel = %s, threads = %lld, seed = %lld\n",
                 sim.particles().size(), cfg.silo_width, cfg.silo_orifice_width, cfg.time_dt,
                 std::string(sim.kernel().name).c_str(), static_cast<long long>(cfg.run_threads),
                 static_cast<long long>(cfg.run_seed));
  nlohmann::json summary;
  try {
    const auto t_fill = std::chrono::steady_clock::now();
    const int64_t fill_steps = settle_fill(sim, opts.quiet);
    const double fill_seconds = seconds_since(t_fill);
    sim.open_orifice();
    const double transient_seconds = run_phase(sim, cfg.run_transient_steps, "transient", opts.quiet);
    const std::size_t exits_before = sim.exits().size();
    for (auto& o : observers) o->on_recording_start(sim);
    if (!observers.empty())
      sim.set_sampler(cfg.analysis_sample_every, [&observers](const SampleView& v) {
        for (auto& o : observers) o->on_sample(v);
      });
    const double recorded_seconds = run_phase(sim, cfg.run_steps, "recorded", opts.quiet);
    const double recorded_time = static_cast<double>(cfg.run_steps) * cfg.time_dt;
    const std::size_t exits_recorded = sim.exits().size() - exits_before;
    double mass_recorded = 0.0;
    for (std::size_t k = exits_before; k < sim.exits().size(); ++k) mass_recorded += sim.exits()[k].mass;
    const double steps_after_fill = static_cast<double>(cfg.run_transient_steps + cfg.run_steps);
    summary = {
        {"particles", sim.particles().size()},
        {"steps", cfg.run_steps},
        {"transient_steps", cfg.run_transient_steps},
        {"fill_steps", fill_steps},
        {"dt", cfg.time_dt},
        {"seed", cfg.run_seed},
        {"kernel", std::string(sim.kernel().name)},
        {"threads", cfg.run_threads},
        {"orifice_width", cfg.silo_orifice_width},
        {"width", cfg.silo_width},
        {"exits_recorded", exits_recorded},
        {"discharge_rate", recorded_time > 0 ? static_cast<double>(exits_recorded) / recorded_time : 0.0},
        {"discharge_mass_rate", recorded_time > 0 ? mass_recorded / recorded_time : 0.0},
        {"particle_steps_per_second",
         steps_after_fill * static_cast<double>(sim.particles().size()) / (transient_seconds + recorded_seconds)},
        {"wall_seconds", {{"fill", fill_seconds}, {"transient", transient_seconds}, {"recorded", recorded_seconds}}},
        {"neighbor_builds", sim.neighbor_list().builds},
        {"insertion_band_lo", sim.band_lo()},
        {"state_hash", hash_hex(state_hash(sim.particles()))},
    };
  } catch (const InsertionError& e) {
    throw RunError(e.what());
  }
  for (auto& o : observers) o->on_finish(sim, out_dir, summary);
  write_file_atomic(out_dir / "config.toml", cfg.to_toml());
  write_file_atomic(out_dir / "discharge.csv", discharge_csv(sim));
  write_file_atomic(out_dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace dem
