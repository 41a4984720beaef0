// Owns: `silodem ensemble CONFIG --runs N [--jobs J] [--out DIR] [--set k=v]... [--quiet]`.
// Not here: the scheduling and resume (ensemble.cpp), the merge (analysis/).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "cli/default_observers.hpp"
#include "core/config.hpp"
#include "kernels/contact_kernel.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/ensemble_mpi.hpp"

namespace dem::cli {

void register_ensemble(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "ensemble", "Run N independent members of a config (resumable; MPI ranks under mpirun) and merge them");
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>("ensemble");
  auto sets = std::make_shared<std::vector<std::string>>();
  auto runs = std::make_shared<int>(0);
  auto jobs = std::make_shared<int>(0);
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("config", *config_path, "TOML config file")->required();
  cmd->add_option("--runs", *runs, "number of members (seeds derived from run.seed)")->required();
  cmd->add_option("--jobs", *jobs, "members at a time on this machine (default: one per core)");
  cmd->add_option("--out", *out_dir, "ensemble folder: member-NNN/, merged/ (created; rerun resumes)");
  cmd->add_option("--set", *sets, "override a key for every member: section.key=value (repeatable)");
  cmd->add_flag("--quiet", *quiet, "no progress lines");
  cmd->callback([=, &action] {
    action = [=] {
      SimConfig cfg = load_config(*config_path);
      resolve_config(cfg, *sets);
      EnsembleOptions opts;
      opts.runs = *runs;
      opts.jobs = *jobs;
      opts.quiet = *quiet;
      opts.world = mpi_world();
      opts.observers = default_observers;
      const EnsembleResult r = run_ensemble(cfg, *out_dir, opts);
      if (opts.world.rank == 0)
        std::printf("ensemble: %d members (%d computed here, %d reused) in %.1f s -> %s/merged\n", r.members,
                    r.computed, r.reused, r.wall_seconds, out_dir->c_str());
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
