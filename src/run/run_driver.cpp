// Owns: the phase sequence of one member (fill, open, transient, recorded), resuming it from a checkpoint or starting
// it from a settled pile, a pile's fill, the checkpoint and physics-guard schedules, stop requests, its plain outputs.
// Not here: the step pipeline (simulation.cpp), the checkpoint format (checkpoint.cpp), the analysis.
#include "run/run_driver.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>
#include <sstream>

#include "run/avalanches.hpp"
#include "run/checkpoint.hpp"
#include "run/clog_detector.hpp"
#include "run/fill.hpp"
#include "sim/guards.hpp"
#include "engine/insertion.hpp"
#include "core/csv.hpp"
#include "core/io.hpp"
#include "core/particle_sizes.hpp"
#include "core/provenance.hpp"
#include "run/progress.hpp"
#include "run/run_summary.hpp"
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
      : sim_(sim), st_(st), observers_(observers), out_dir_(out_dir), opts_(opts), last_checkpoint_(Clock::now()),
        clog_(sim.config()) {}

  // phase_t0: when this session's part of the current phase began (its wall time goes into a checkpoint).
  void after_step(Clock::time_point phase_t0) {
    const SimConfig& cfg = sim_.config();
    const int64_t step = sim_.step_count();
    if (cfg.clog_enabled && sim_.geometry().orifice_open) clog_.after_step(sim_, st_.clog);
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
    CheckpointData c = capture_checkpoint(sim_, st_);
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
  const ClogDetector clog_;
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

// The one place a phase begins: its counter of steps starts again at 0.
void begin_phase(RunProgressState& st, RunPhase phase) {
  st.phase = phase;
  st.phase_steps = 0;
}

// The fill phase from st.phase_steps on (fill_loop), under the hooks' guards and checkpoints: sets fill_steps,
// adds the wall time. Written once for a member (MemberRun::fill) and a shared pile (fill_pile).
void fill_with_hooks(Simulation& sim, RunProgressState& st, StepHooks& hooks, bool quiet) {
  const auto t0 = Clock::now();
  st.fill_steps = fill_loop(sim, st.phase_steps, quiet, [&](int64_t k) {
    st.phase_steps = k;
    hooks.after_step(t0);
  });
  st.wall_fill += seconds_since(t0);
  st.phase_steps = st.fill_steps;
}

// One member's run, phase by phase (run_member calls them in order): restore_or_create, announce, fill,
// transient (skipped when resumed in the recorded phase), recorded, finish.
class MemberRun {
 public:
  MemberRun(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
            std::vector<std::unique_ptr<RunObserver>> observers)
      : cfg_(cfg), out_dir_(out_dir), opts_(opts), observers_(std::move(observers)), sim_(restore_or_create()),
        hooks_(sim_, st_, observers_, out_dir_, opts_) {}

  // The resolved config first: a run dir always says what it is running. Then the observers, the banner.
  void announce() {
    ensure_directory(out_dir_);
    write_file_atomic(out_dir_ / kRunConfigFileName, cfg_.to_toml());
    for (auto& o : observers_) o->on_start(out_dir_);
    if (opts_.quiet) return;
    std::fprintf(stderr, "silodem: N = %zu, W = %g, D = %g, dt = %g, kernel = %s, threads = %lld, seed = %lld\n",
                 sim_.particles().size(), cfg_.silo_width, cfg_.silo_orifice_width, cfg_.time_dt,
                 std::string(sim_.kernel().name).c_str(), static_cast<long long>(cfg_.run_threads),
                 static_cast<long long>(cfg_.run_seed));
    if (opts_.resume && settled_pile(st_))
      std::fprintf(stderr, "silodem: starting from the settled pile %s (%lld fill steps)\n",
                   st_.fill_source.empty() ? "of the checkpoint" : st_.fill_source.c_str(),
                   static_cast<long long>(st_.fill_steps));
    else if (opts_.resume && block_start(st_))
      std::fprintf(stderr, "silodem: a chain block from the end of %s (step %lld), recording at once\n",
                   st_.fill_source.c_str() + kBlockSourcePrefix.size(), static_cast<long long>(sim_.step_count()));
    else if (opts_.resume)
      std::fprintf(stderr, "silodem: resuming at step %lld (%s phase, %lld steps into it)\n",
                   static_cast<long long>(sim_.step_count()), phase_name(st_.phase),
                   static_cast<long long>(st_.phase_steps));
  }

  void fill() {
    if (st_.phase != RunPhase::kFill) return;
    // A start from a settled pile has its fill done: its fill_steps and wall_fill are the pile's.
    if (!settled_pile(st_)) fill_with_hooks(sim_, st_, hooks_, opts_.quiet);
    // Both ways the next step rebuilds the neighbour list (the opening changes the walls; a restored
    // Simulation rebuilds first), so a member started from a pile steps bitwise as one that filled it.
    sim_.open_orifice();
    st_.domain_top = std::max(st_.domain_top, sim_.band_lo() + cfg_.insertion_band_height);
    begin_phase(st_, RunPhase::kTransient);
  }

  // The transient steps, then the observers start recording; a run resumed in its recorded phase has its
  // observers' saved state already loaded (restore_or_create).
  void transient() {
    if (st_.phase != RunPhase::kTransient) return;
    run_phase(sim_, st_, cfg_.run_transient_steps, st_.wall_transient, hooks_, opts_.quiet);
    st_.exits_before_recording = sim_.exits().size();
    for (auto& o : observers_) o->on_recording_start(sim_);
    begin_phase(st_, RunPhase::kRecorded);
  }

  void recorded() {
    if (!observers_.empty())
      sim_.set_sampler(cfg_.analysis_sample_every, [this](const SampleView& v) {
        for (auto& o : observers_) o->on_sample(v);
      });
    run_phase(sim_, st_, cfg_.run_steps, st_.wall_recorded, hooks_, opts_.quiet);
  }

  // The observers' outputs, discharge.csv and summary.json; then the checkpoint (up to MBs per member) is of
  // no further use. Returns the run's summary (summary.json holds it and the observers' keys).
  RunSummary finish() {
    const RunSummary run = summarize();
    nlohmann::json added = nlohmann::json::object();
    for (auto& o : observers_) o->on_finish(sim_, out_dir_, run, added);
    if (cfg_.clog_enabled) write_clog_outputs(out_dir_, sim_, st_.clog, added);
    const nlohmann::json summary = summary_json(run, added);
    // Before summary.json, which marks the run finished: a chain's next block never misses its start.
    if (!opts_.final_state.empty()) write_checkpoint(opts_.final_state, capture_checkpoint(sim_, st_));
    write_file_atomic(out_dir_ / kDischargeFileName, discharge_csv(sim_));
    write_file_atomic(out_dir_ / kSummaryFileName, summary.dump(2) + "\n");
    std::error_code ec;
    std::filesystem::remove(out_dir_ / kCheckpointFileName, ec);
    return run;
  }

 private:
  // From the checkpoint (refusing one it cannot step before anything is written) or from the config.
  Simulation& restore_or_create() {
    if (opts_.resume) {
      sim_slot_.emplace(restore_simulation(cfg_, *opts_.resume, (out_dir_ / kCheckpointFileName).string()));
      st_ = opts_.resume->progress;
      // A start from a shared pile (ensemble/piles.hpp) or a chain block's start (ensemble/chain_blocks.hpp) is
      // not a resume: the member has done nothing yet.
      if (!settled_pile(st_) && !block_start(st_)) st_.resumes.push_back(sim_slot_->step_count());
      // Resumed inside the recorded phase: the observers continue from their saved state, refused (CheckpointError)
      // before anything is written.
      if (st_.phase == RunPhase::kRecorded) load_observer_states(*opts_.resume, observers_);
    } else {
      sim_slot_.emplace(cfg_);
      st_.domain_top = sim_slot_->pile_top();
    }
    return *sim_slot_;
  }

  RunSummary summarize() const {
    RunSummary r;
    const double recorded_time = static_cast<double>(cfg_.run_steps) * cfg_.time_dt;
    const std::size_t exits_before = st_.exits_before_recording;
    r.exits_recorded = sim_.exits().size() - exits_before;
    double mass_recorded = 0.0;
    for (std::size_t k = exits_before; k < sim_.exits().size(); ++k) mass_recorded += sim_.exits()[k].mass;
    const double steps_after_fill = static_cast<double>(cfg_.run_transient_steps + cfg_.run_steps);
    r.particles = sim_.particles().size();
    r.steps = cfg_.run_steps;
    r.transient_steps = cfg_.run_transient_steps;
    r.fill_steps = st_.fill_steps;
    r.fill_source = st_.fill_source.empty() ? std::string("own") : st_.fill_source;
    r.dt = cfg_.time_dt;
    r.seed = cfg_.run_seed;
    r.kernel = std::string(sim_.kernel().name);
    r.threads = cfg_.run_threads;
    r.orifice_width = cfg_.silo_orifice_width;
    r.width = cfg_.silo_width;
    r.mean_diameter = mean_diameter(cfg_);
    r.discharge_rate = recorded_time > 0 ? static_cast<double>(r.exits_recorded) / recorded_time : 0.0;
    r.discharge_mass_rate = recorded_time > 0 ? mass_recorded / recorded_time : 0.0;
    r.particle_steps_per_second =
        steps_after_fill * static_cast<double>(sim_.particles().size()) / (st_.wall_transient + st_.wall_recorded);
    r.wall_seconds = {st_.wall_fill, st_.wall_transient, st_.wall_recorded};
    r.neighbor_builds = st_.neighbor_builds + sim_.neighbor_list().builds;
    r.insertion_band_lo = sim_.band_lo();
    r.state_hash = hash_hex(state_hash(sim_.particles()));
    r.resumes = st_.resumes;
    r.provenance = provenance_fields();
    return r;
  }

  const SimConfig& cfg_;
  const std::filesystem::path& out_dir_;
  const RunOptions& opts_;
  std::vector<std::unique_ptr<RunObserver>> observers_;
  RunProgressState st_;
  std::optional<Simulation> sim_slot_;
  Simulation& sim_;
  StepHooks hooks_;
};

}  // namespace

int64_t settle_fill(Simulation& sim, bool quiet) {
  return fill_loop(sim, 0, quiet, [](int64_t) {});
}

RunSummary run_member(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
                      std::vector<std::unique_ptr<RunObserver>> observers) {
  MemberRun run(cfg, out_dir, opts, std::move(observers));
  run.announce();
  try {
    run.fill();
    run.transient();
    run.recorded();
  } catch (const InsertionError& e) {
    throw RunError(e.what());
  }
  return run.finish();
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
  try {
    fill_with_hooks(sim, st, hooks, opts.quiet);
  } catch (const InsertionError& e) {
    throw RunError(e.what());
  }
  if (auto v = check_physics(sim, st.domain_top)) throw RunError("settled pile: " + v->message());
  const CheckpointData c = capture_checkpoint(sim, st);
  write_checkpoint(pile_file, c);
  std::error_code ec;
  std::filesystem::remove(work_dir / kCheckpointFileName, ec);  // the fill's resume point, superseded
  return c.progress;
}

}  // namespace dem
