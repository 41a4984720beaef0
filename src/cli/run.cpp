// Owns: `silodem run [CONFIG] [--out DIR] [--resume DIR] [--set k=v]... [--seed S] [--threads N] [--kernel K]
// [--stop-at-step S]`: resolving and checking the config (and the checkpoint) before anything is written.
// One process per run folder (core/folder_lock.hpp). Not here: the run itself (run_driver.cpp), the checkpoint format.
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

void register_run(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("run", "Run one silo discharge member from a TOML config, or resume one");
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>("out");
  auto resume = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto seed = std::make_shared<int64_t>(-1);
  auto threads = std::make_shared<int64_t>(0);
  auto kernel = std::make_shared<std::string>();
  auto stop_at = std::make_shared<int64_t>(-1);
  cmd->add_option("config", *config_path, "TOML config file (optional with --resume: the checkpoint's own)");
  auto* out_opt = cmd->add_option("--out", *out_dir, "output directory (created)");
  cmd->add_option("--resume", *resume,
                  "continue the run in DIR from DIR/checkpoint.bin (or from the checkpoint FILE given)");
  cmd->add_option("--set", *sets, "override a key: section.key=value (repeatable)");
  cmd->add_option("--seed", *seed, "run.seed");
  cmd->add_option("--threads", *threads, "run.threads");
  cmd->add_option("--kernel", *kernel, "run.kernel: auto or a name from `silodem kernels`");
  cmd->add_option("--stop-at-step", *stop_at,
                  "checkpoint at the first step >= S on the 1000-step checkpoint grid, then stop (exit 3)");
  cmd->callback([=, &action] {
    action = [=] {
      std::optional<CheckpointData> ck;
      std::string ck_name;
      fs::path out = *out_dir;
      if (!resume->empty()) {
        const fs::path file = checkpoint_path(*resume);
        ck_name = file.string();
        std::error_code ec;
        if (!fs::exists(file, ec) && fs::exists(fs::path(*resume) / kSummaryFileName, ec))
          throw ConfigError(*resume + ": the run has finished (" + kSummaryFileName +
                            " is there, its checkpoint is removed); nothing to resume");
        ck = read_checkpoint(file);
        const fs::path run_dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
        if (out_opt->count() > 0 && !fs::equivalent(fs::path(*out_dir), run_dir, ec))
          throw ConfigError("--out " + *out_dir + ": a resumed run continues in its own directory " +
                            run_dir.string() + "; drop --out");
        out = run_dir;
      }
      SimConfig cfg;
      if (!config_path->empty()) cfg = load_config(*config_path);
      else if (ck) cfg = parse_config(ck->config_toml, ck_name + " (its embedded config)");
      else throw ConfigError("run: give a CONFIG file, or --resume DIR");
      std::vector<std::string> all_sets = *sets;  // the flags are overrides too, applied after --set
      if (*seed >= 0) all_sets.push_back("run.seed=" + std::to_string(*seed));
      if (*threads > 0) all_sets.push_back("run.threads=" + std::to_string(*threads));
      if (!kernel->empty()) all_sets.push_back("run.kernel=" + *kernel);
      const KernelInfo& k = resolve_config(cfg, all_sets);
      if (ck) {
        check_checkpoint_config(*ck, cfg, ck_name);
        if (ck->kernel != k.name)
          std::fprintf(stderr,
                       "silodem: warning: the checkpoint ran kernel %s, this run uses %s: the result will not be "
                       "bitwise identical to an uninterrupted run\n",
                       ck->kernel.c_str(), std::string(k.name).c_str());
      }
      // One process per run folder: a second run (or resume) there would interleave its files with this one's.
      ensure_directory(out);
      lock_folder(out, "run is writing");
      if (ck) remove_stale_temporaries(out);
      RunOptions opts;
      opts.resume = ck ? &*ck : nullptr;
      opts.stop_at_step = *stop_at;
      const StopSignalScope signals;
      try {
        const auto summary = run_member(cfg, out, opts, default_observers(cfg));
        std::printf("discharge_rate = %.4g grains per unit time, %.3g particle-steps/s, state_hash %s -> %s\n",
                    summary.discharge_rate, summary.particle_steps_per_second, summary.state_hash.c_str(), out.c_str());
      } catch (const Interrupted& e) {
        std::fprintf(stderr, "silodem: %s\n", e.what());
        return exit_status_of(e);
      }
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
