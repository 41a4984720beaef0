// Owns: `silodem run [CONFIG] [--out DIR] [--resume DIR] [--set k=v]... [--seed S] [--threads N] [--kernel K]
// [--stop-at-step S] [--final-state FILE]`: resolving and checking the config (and the checkpoint) before anything
// is written. One process per run folder (core/folder_lock.hpp). Not here: the run itself (run_driver.cpp), the
// checkpoint format.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "run/checkpoint.hpp"
#include "cli/cli.hpp"
#include "core/config.hpp"
#include "core/folder_lock.hpp"
#include "core/io.hpp"
#include "kernels/contact_kernel.hpp"
#include "cli/default_observers.hpp"
#include "run/run_driver.hpp"
#include "run/signals.hpp"

namespace dem::cli {
namespace fs = std::filesystem;

namespace {

// The command line of `silodem run`, as given.
struct RunFlags {
  std::string config_path, out_dir = "out", resume, kernel, final_state;
  bool out_given = false;
  std::vector<std::string> sets;
  int64_t seed = -1, threads = 0, stop_at = -1;
};

// What the run goes on from: the resolved config, the checkpoint when resuming, the folder it writes.
struct ResolvedRun {
  SimConfig cfg;
  std::optional<CheckpointData> ck;
  fs::path out;
};

// --resume DIR: the checkpoint (refusing a finished run, or --out elsewhere), and the run folder it continues in.
void read_resume(const RunFlags& f, ResolvedRun& r, std::string& ck_name) {
  const fs::path file = checkpoint_path(f.resume);
  ck_name = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec) && fs::exists(fs::path(f.resume) / kSummaryFileName, ec))
    throw ConfigError(f.resume + ": the run has finished (" + kSummaryFileName +
                      " is there, its checkpoint is removed); nothing to resume");
  r.ck = read_checkpoint(file);
  const fs::path run_dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (f.out_given && !fs::equivalent(fs::path(f.out_dir), run_dir, ec))
    throw ConfigError("--out " + f.out_dir + ": a resumed run continues in its own directory " + run_dir.string() +
                      "; drop --out");
  r.out = run_dir;
}

// The config (the file given, else the checkpoint's own) with every override, checked against the checkpoint.
// Everything here happens before anything is written.
ResolvedRun resolve_run(const RunFlags& f) {
  ResolvedRun r;
  r.out = f.out_dir;
  std::string ck_name;
  if (!f.resume.empty()) read_resume(f, r, ck_name);
  if (!f.config_path.empty()) r.cfg = load_config(f.config_path);
  else if (r.ck) r.cfg = parse_config(r.ck->config_toml, ck_name + " (its embedded config)");
  else throw ConfigError("run: give a CONFIG file, or --resume DIR");
  std::vector<std::string> all_sets = f.sets;  // the flags are overrides too, applied after --set
  if (f.seed >= 0) all_sets.push_back("run.seed=" + std::to_string(f.seed));
  if (f.threads > 0) all_sets.push_back("run.threads=" + std::to_string(f.threads));
  if (!f.kernel.empty()) all_sets.push_back("run.kernel=" + f.kernel);
  const KernelInfo& k = resolve_config(r.cfg, all_sets);
  if (r.ck) {
    check_checkpoint_config(*r.ck, r.cfg, ck_name);
    if (r.ck->kernel != k.name)
      std::fprintf(stderr,
                   "silodem: warning: the checkpoint ran kernel %s, this run uses %s: the result will not be "
                   "bitwise identical to an uninterrupted run\n",
                   r.ck->kernel.c_str(), std::string(k.name).c_str());
  }
  return r;
}

int run_resolved(const ResolvedRun& r, const RunFlags& f) {
  // One process per run folder: a second run (or resume) there would interleave its files with this one's.
  ensure_directory(r.out);
  lock_folder(r.out, "run is writing");
  if (r.ck) remove_stale_temporaries(r.out);
  RunOptions opts;
  opts.resume = r.ck ? &*r.ck : nullptr;
  opts.stop_at_step = f.stop_at;
  opts.final_state = f.final_state;
  const StopSignalScope signals;
  try {
    const RunSummary summary = run_member(r.cfg, r.out, opts, default_observers(r.cfg));
    std::printf("discharge_rate = %.4g grains per unit time, %.3g particle-steps/s, state_hash %s -> %s\n",
                summary.discharge_rate, summary.particle_steps_per_second, summary.state_hash.c_str(), r.out.c_str());
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "silodem: %s\n", e.what());
    return exit_status_of(e);
  }
  return kExitOk;
}

}  // namespace

void register_run(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("run", "Run one silo discharge member from a TOML config, or resume one");
  auto f = std::make_shared<RunFlags>();
  cmd->add_option("config", f->config_path, "TOML config file (optional with --resume: the checkpoint's own)");
  auto* out_opt = cmd->add_option("--out", f->out_dir, "output directory (created)");
  cmd->add_option("--resume", f->resume,
                  "continue the run in DIR from DIR/checkpoint.bin (or from the checkpoint FILE given)");
  cmd->add_option("--set", f->sets, "override a key: section.key=value (repeatable)");
  cmd->add_option("--seed", f->seed, "run.seed");
  cmd->add_option("--threads", f->threads, "run.threads");
  cmd->add_option("--kernel", f->kernel, "run.kernel: auto or a name from `silodem kernels`");
  cmd->add_option("--stop-at-step", f->stop_at,
                  "checkpoint at the first step >= S on the 1000-step checkpoint grid, then stop (exit 3)");
  cmd->add_option("--final-state", f->final_state,
                  "also write the run's end state as a checkpoint FILE (a study chain's next block starts from it)");
  cmd->callback([=, &action] {
    f->out_given = out_opt->count() > 0;
    action = [f] { return run_resolved(resolve_run(*f), *f); };
  });
}

}  // namespace dem::cli
