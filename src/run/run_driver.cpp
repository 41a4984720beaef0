// Owns: the phase sequence of one member (fill, open, transient, recorded), resuming it from a checkpoint or starting
// it from a settled pile, a pile's fill, the checkpoint and physics-guard schedules, stop requests, its plain outputs.
// Not here: the step pipeline (simulation.cpp), the checkpoint format (checkpoint.cpp), the analysis.
#include "run/run_driver.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <sstream>

#include "run/checkpoint.hpp"
#include "run/fill.hpp"
#include "sim/guards.hpp"
#include "engine/insertion.hpp"
#include "core/csv.hpp"
#include "core/io.hpp"
#include "core/provenance.hpp"
#include "run/progress.hpp"
#include "run/signals.hpp"
#include "sim/state_hash.hpp"

namespace dem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr int kDischargeDigits = 10;  // significant digits of discharge.csv (steps and counts stay exact to 1e10)

std::string discharge_csv(const Simulation& sim) {
  CsvWriter s({"t", "step", "exited", "id", "mass", "mass_exited"}, kDischargeDigits);  // t: since opening
  double mass = 0.0;
  int64_t count = 0;
  for (const ExitEvent& e : sim.exits()) {
    ++count;
    mass += e.mass;
    s.row({static_cast<double>(e.step - sim.open_step()) * sim.config().time_dt, static_cast<double>(e.step),
           static_cast<double>(count), static_cast<double>(e.id), e.mass, mass});
  }
  return s.str();
}

// Everything that happens between two steps: guards, checkpoints, stop requests.
class StepHooks {
 public:
  StepHooks(Simulation& sim, RunProgressState& st, const std::vector<std::unique_ptr<RunObserver>>& observers,
            const std::filesystem::path& out_dir, const RunOptions& opts)
      : sim_(sim), st_(st), observers_(observers), out_dir_(out_dir), opts_(opts), last_checkpoint_(Clock::now()) {}

  // phase_t0: when this session's part of the current phase began (its wall time goes into a checkpoint).
  void after_step(Clock::time_point phase_t0) {
    const SimConfig& cfg = sim_.config();
    const int64_t step = sim_.step_count();
    if (step % cfg.run_max_overlap_check_every == 0) guard();
    if (step % kCheckpointGridSteps != 0) return;
    sim_.force_rebuild();  // every run, so a resumed one (which rebuilds first) stays bitwise equal
    const int sig = pending_stop_signal();
    const bool stop_here = sig != 0 || (opts_.stop_at_step >= 0 && step >= opts_.stop_at_step);
    bool due = stop_here;
    if (cfg.run_checkpoint_every > 0)
      due = due || step / cfg.run_checkpoint_every != (step - kCheckpointGridSteps) / cfg.run_checkpoint_every;
    else
      due = due || seconds_since(last_checkpoint_) >= kCheckpointWallSeconds;
    if (due && opts_.checkpoints) write(seconds_since(phase_t0));
    if (stop_here) {
      std::ostringstream s;
      s << (sig ? std::string(sig == SIGINT ? "SIGINT" : "SIGTERM") : "stop_at_step") << ": stopped at step " << step
        << " (" << phase_name(st_.phase) << " phase)";
      if (opts_.checkpoints)
        s << "; checkpoint " << (out_dir_ / kCheckpointFileName).string() << "; continue with: silodem run --resume "
          << out_dir_.string();
      throw Interrupted(s.str(), sig);
    }
  }

 private:
  void guard() {
    if (auto v = check_physics(sim_, st_.domain_top)) {
      std::string msg = v->message();
      try {
        msg += "; state dumped to " + write_state_dump(sim_, *v, out_dir_).string();
      } catch (const OutputError& e) {
        msg += std::string("; the state dump failed too: ") + e.what();
      }
      throw RunError(msg);
    }
  }

  void write(double phase_seconds_this_session) {
    guard();  // a checkpoint never holds a broken state
    CheckpointData c = capture_checkpoint(sim_);
    c.progress = st_;
    c.progress.neighbor_builds += sim_.neighbor_list().builds;
    double* wall = st_.phase == RunPhase::kFill        ? &c.progress.wall_fill
                   : st_.phase == RunPhase::kTransient ? &c.progress.wall_transient
                                                       : &c.progress.wall_recorded;
    *wall += phase_seconds_this_session;
    if (st_.phase == RunPhase::kRecorded) save_observer_states(c, observers_);
    write_checkpoint(out_dir_ / kCheckpointFileName, c);
    last_checkpoint_ = Clock::now();
  }

  Simulation& sim_;
  RunProgressState& st_;
  const std::vector<std::unique_ptr<RunObserver>>& observers_;
  const std::filesystem::path& out_dir_;
  const RunOptions& opts_;
  Clock::time_point last_checkpoint_;
};

// Runs the current phase's remaining steps (transient, recorded; the fill is fill_loop). Adds wall time.
void run_phase(Simulation& sim, RunProgressState& st, int64_t total, double& wall, StepHooks& hooks, bool quiet) {
  const int64_t start = st.phase_steps;
  Progress progress(phase_name(st.phase), total - start, sim.particles().size(), sim.config().run_progress_every);
  const auto t0 = Clock::now();
  while (st.phase_steps < total) {
    sim.step();
    ++st.phase_steps;
    hooks.after_step(t0);
    if (!quiet && (st.phase_steps & 255) == 0) progress.update(st.phase_steps - start);
  }
  if (!quiet) progress.finish();
  wall += seconds_since(t0);
}

std::string fill_failure(const Simulation& sim) {
  const SimConfig& cfg = sim.config();
  std::ostringstream s;
  s << "fill: not settled after fill.max_steps = " << cfg.fill_max_steps << " steps (mean kinetic energy "
    << sim.mean_kinetic_energy() << " > fill.ke_threshold = " << cfg.fill_ke_threshold << ")";
  return s.str();
}

bool fill_settled_at(const Simulation& sim, const FillSchedule& schedule, int64_t k) {
  const SimConfig& cfg = sim.config();
  return k % cfg.fill_check_every == 0 && k >= cfg.fill_min_steps && k >= schedule.settled_from() &&
         sim.mean_kinetic_energy() < cfg.fill_ke_threshold;
}

// The fill loop, written once (run_member's fill phase and settle_fill): steps the orifice-closed pile from
// fill step `done` under the fill schedule (run/fill.hpp) until it is settled (fill_settled_at) or
// fill.max_steps have passed (then RunError); the run's gravity and contacts are back when it returns.
// after_step(k) runs after every step that did not settle it (the run's guards and checkpoints); progress
// lines (with FillEstimate's total) unless quiet. Returns the fill's steps.
template <class AfterStep>
int64_t fill_loop(Simulation& sim, int64_t done, bool quiet, AfterStep after_step) {
  const SimConfig& cfg = sim.config();
  const FillSchedule schedule = FillSchedule::of(cfg);
  sim.set_contact_params(fill_contact_params(cfg));
  sim.set_gravity(cfg.time_gravity * schedule.gravity_factor(done));
  FillEstimate estimate(cfg);
  Progress progress("fill", estimate.to_go(done), sim.particles().size(), cfg.run_progress_every);
  int64_t k = done;
  while (k < cfg.fill_max_steps) {
    sim.step();
    ++k;
    if (schedule.damped_after(k)) damp_velocities(sim.particles_mut(), schedule.damping_factor);
    if (fill_settled_at(sim, schedule, k)) {
      if (!quiet) progress.finish();
      sim.set_gravity(cfg.time_gravity);
      sim.set_contact_params(make_contact_params(cfg));
      return k;
    }
    sim.set_gravity(cfg.time_gravity * schedule.gravity_factor(k));
    if (!quiet && k % cfg.fill_check_every == 0) estimate.observe(k, sim.mean_kinetic_energy());
    after_step(k);
    if (!quiet && (k & 255) == 0) progress.update(k - done, k - done + estimate.to_go(k));
  }
  throw RunError(fill_failure(sim));
}

}  // namespace

int64_t settle_fill(Simulation& sim, bool quiet) {
  return fill_loop(sim, 0, quiet, [](int64_t) {});
}

nlohmann::json run_member(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
                          std::vector<std::unique_ptr<RunObserver>> observers) {
  RunProgressState st;
  std::optional<Simulation> sim_slot;
  if (opts.resume) {  // refuses a checkpoint it cannot step before anything is written
    sim_slot.emplace(restore_simulation(cfg, *opts.resume, (out_dir / kCheckpointFileName).string()));
    st = opts.resume->progress;
    // A start from a shared pile (ensemble/piles.hpp) is not a resume: the member has done nothing yet.
    if (!settled_pile(st)) st.resumes.push_back(sim_slot->step_count());
    if (st.phase == RunPhase::kRecorded) load_observer_states(*opts.resume, observers);
  } else {
    sim_slot.emplace(cfg);
    st.domain_top = sim_slot->pile_top();
  }
  Simulation& sim = *sim_slot;
  ensure_directory(out_dir);
  // The resolved config first: a run dir always says what it is running.
  write_file_atomic(out_dir / "config.toml", cfg.to_toml());
  for (auto& o : observers) o->on_start(out_dir);
  if (!opts.quiet) {
    std::fprintf(stderr, "silodem: N = %zu, W = %g, D = %g, dt = %g, kernel = %s, threads = %lld, seed = %lld\n",
                 sim.particles().size(), cfg.silo_width, cfg.silo_orifice_width, cfg.time_dt,
                 std::string(sim.kernel().name).c_str(), static_cast<long long>(cfg.run_threads),
                 static_cast<long long>(cfg.run_seed));
    if (opts.resume && settled_pile(st))
      std::fprintf(stderr, "silodem: starting from the settled pile %s (%lld fill steps)\n",
                   st.fill_source.empty() ? "of the checkpoint" : st.fill_source.c_str(),
                   static_cast<long long>(st.fill_steps));
    else if (opts.resume)
      std::fprintf(stderr, "silodem: resuming at step %lld (%s phase, %lld steps into it)\n",
                   static_cast<long long>(sim.step_count()), phase_name(st.phase),
                   static_cast<long long>(st.phase_steps));
  }
  StepHooks hooks(sim, st, observers, out_dir, opts);
  auto start_recording = [&] {
    if (!observers.empty())
      sim.set_sampler(cfg.analysis_sample_every, [&observers](const SampleView& v) {
        for (auto& o : observers) o->on_sample(v);
      });
  };
  nlohmann::json summary;
  try {
    if (st.phase == RunPhase::kFill) {
      if (!settled_pile(st)) {  // else it starts from a settled pile: its fill_steps and wall_fill are the pile's
        const auto t0 = Clock::now();
        st.fill_steps = fill_loop(sim, st.phase_steps, opts.quiet, [&](int64_t k) {
          st.phase_steps = k;
          hooks.after_step(t0);
        });
        st.wall_fill += seconds_since(t0);
        st.phase_steps = st.fill_steps;
      }
      // Both ways the next step rebuilds the neighbour list (the opening changes the walls; a restored
      // Simulation rebuilds first), so a member started from a pile steps bitwise as one that filled it.
      sim.open_orifice();
      st.domain_top = std::max(st.domain_top, sim.band_lo() + cfg.insertion_band_height);
      st.phase = RunPhase::kTransient;
      st.phase_steps = 0;
    }
    if (st.phase == RunPhase::kTransient) {
      run_phase(sim, st, cfg.run_transient_steps, st.wall_transient, hooks, opts.quiet);
      st.exits_before_recording = sim.exits().size();
      for (auto& o : observers) o->on_recording_start(sim);
      st.phase = RunPhase::kRecorded;
      st.phase_steps = 0;
    }  // else resumed inside the recorded phase: the observers continue from their saved state (loaded above)
    start_recording();
    run_phase(sim, st, cfg.run_steps, st.wall_recorded, hooks, opts.quiet);
    const double recorded_time = static_cast<double>(cfg.run_steps) * cfg.time_dt;
    const std::size_t exits_before = st.exits_before_recording;
    const std::size_t exits_recorded = sim.exits().size() - exits_before;
    double mass_recorded = 0.0;
    for (std::size_t k = exits_before; k < sim.exits().size(); ++k) mass_recorded += sim.exits()[k].mass;
    const double steps_after_fill = static_cast<double>(cfg.run_transient_steps + cfg.run_steps);
    summary = {
        {"particles", sim.particles().size()},
        {"steps", cfg.run_steps},
        {"transient_steps", cfg.run_transient_steps},
        {"fill_steps", st.fill_steps},
        {"fill_source", st.fill_source.empty() ? std::string("own") : st.fill_source},
        {"dt", cfg.time_dt},
        {"seed", cfg.run_seed},
        {"kernel", std::string(sim.kernel().name)},
        {"threads", cfg.run_threads},
        {"orifice_width", cfg.silo_orifice_width},
        {"width", cfg.silo_width},
        {"exits_recorded", exits_recorded},
        {"discharge_rate", recorded_time > 0 ? static_cast<double>(exits_recorded) / recorded_time : 0.0},
        {"discharge_mass_rate", recorded_time > 0 ? mass_recorded / recorded_time : 0.0},
        {"particle_steps_per_second", steps_after_fill * static_cast<double>(sim.particles().size()) /
                                          (st.wall_transient + st.wall_recorded)},
        {"wall_seconds", {{"fill", st.wall_fill}, {"transient", st.wall_transient}, {"recorded", st.wall_recorded}}},
        {"neighbor_builds", st.neighbor_builds + sim.neighbor_list().builds},
        {"insertion_band_lo", sim.band_lo()},
        {"state_hash", hash_hex(state_hash(sim.particles()))},
        {"resumes", st.resumes},  // steps this run resumed from a checkpoint at; [] if never interrupted
    };
  } catch (const InsertionError& e) {
    throw RunError(e.what());
  }
  // What made this result (`silodem --version`, the machine, the invocation); kernel and threads are above.
  for (const auto& [key, value] : provenance_fields()) summary[key] = value;
  for (auto& o : observers) o->on_finish(sim, out_dir, summary);
  write_file_atomic(out_dir / "discharge.csv", discharge_csv(sim));
  write_file_atomic(out_dir / "summary.json", summary.dump(2) + "\n");
  // The results are whole now; the checkpoint (up to MBs per member) is of no further use.
  std::error_code ec;
  std::filesystem::remove(out_dir / kCheckpointFileName, ec);
  return summary;
}

RunProgressState fill_pile(const SimConfig& cfg, const std::filesystem::path& work_dir,
                           const std::filesystem::path& pile_file, const RunOptions& opts) {
  RunProgressState st;
  std::optional<Simulation> sim_slot;
  const std::string source = (work_dir / kCheckpointFileName).string();
  if (opts.resume) {
    if (opts.resume->progress.phase != RunPhase::kFill || settled_pile(opts.resume->progress))
      throw CheckpointError(source + ": not the checkpoint of an unfinished fill");
    sim_slot.emplace(restore_simulation(cfg, *opts.resume, source));
    st = opts.resume->progress;
    st.resumes.push_back(sim_slot->step_count());
  } else {
    sim_slot.emplace(cfg);
    st.domain_top = sim_slot->pile_top();
  }
  Simulation& sim = *sim_slot;
  ensure_directory(work_dir);
  const std::vector<std::unique_ptr<RunObserver>> no_observers;
  StepHooks hooks(sim, st, no_observers, work_dir, opts);
  const auto t0 = Clock::now();
  try {
    st.fill_steps = fill_loop(sim, st.phase_steps, opts.quiet, [&](int64_t k) {
      st.phase_steps = k;
      hooks.after_step(t0);
    });
  } catch (const InsertionError& e) {
    throw RunError(e.what());
  }
  st.wall_fill += seconds_since(t0);
  st.phase_steps = st.fill_steps;
  if (auto v = check_physics(sim, st.domain_top)) throw RunError("settled pile: " + v->message());
  CheckpointData c = capture_checkpoint(sim);
  c.progress = st;
  c.progress.neighbor_builds += sim.neighbor_list().builds;
  write_checkpoint(pile_file, c);
  std::error_code ec;
  std::filesystem::remove(work_dir / kCheckpointFileName, ec);  // the fill's resume point, superseded
  return c.progress;
}

}  // namespace dem
