// Owns: `silodem study STUDY_CONFIG [--runs N] [--steps S] [--jobs J] [--out DIR] [--set k=v]... [--no-figures]`.
// Not here: the case list and running it (study.cpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "cli/default_observers.hpp"
#include "kernels/contact_kernel.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "ensemble/study.hpp"

namespace dem::cli {

void register_study(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("study", "Run the paper's D and H sweeps (one ensemble per case), then the figures");
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>("study");
  auto sets = std::make_shared<std::vector<std::string>>();
  auto runs = std::make_shared<int>(0);
  auto steps = std::make_shared<int64_t>(0);
  auto jobs = std::make_shared<int>(0);
  auto quiet = std::make_shared<bool>(false);
  auto no_figures = std::make_shared<bool>(false);
  cmd->add_option("config", *config_path, "study config: a run config plus a [study] table (configs/paper.toml)")
      ->required();
  cmd->add_option("--runs", *runs, "members per case (default: study.runs, the paper's 50)");
  cmd->add_option("--steps", *steps, "recorded steps per member (default: study.steps, the paper's 1e6)");
  cmd->add_option("--jobs", *jobs, "members at a time on this machine (default: one per core)");
  cmd->add_option("--out", *out_dir, "study folder: one ensemble folder per case, figures/ (rerun resumes)");
  cmd->add_option("--set", *sets, "override a key for every member: section.key=value (repeatable)");
  cmd->add_flag("--quiet", *quiet, "no progress lines");
  cmd->add_flag("--no-figures", *no_figures, "skip rendering (run `silodem figures DIR` later)");
  cmd->callback([=, &action] {
    action = [=] {
      StudyPlan plan = load_study(*config_path);
      resolve_config(plan.base, *sets);
      apply_study_overrides(plan, {}, *runs, *steps);  // --runs/--steps on top; validates every case
      StudyOptions opts;
      opts.jobs = *jobs;
      opts.quiet = *quiet;
      opts.world = mpi_world();
      opts.observers = default_observers;
      opts.figures = !*no_figures;
      run_study(plan, *out_dir, opts);
      if (opts.world.rank == 0)
        std::printf("study: %zu cases of %d members -> %s%s\n", plan.cases().size(), plan.runs, out_dir->c_str(),
                    opts.figures ? " (figures in figures/)" : "");
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
