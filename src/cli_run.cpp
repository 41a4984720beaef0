// Owns: `silodem run CONFIG [--out DIR] [--set k=v]... [--seed S] [--threads N] [--kernel K]`.
// Not here: the run itself (run_driver.cpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "config.hpp"
#include "contact_kernel.hpp"
#include "run_driver.hpp"

namespace dem::cli {

void register_run(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("run", "Run one silo discharge member from a TOML config");
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>("out");
  auto sets = std::make_shared<std::vector<std::string>>();
  auto seed = std::make_shared<int64_t>(-1);
  auto threads = std::make_shared<int64_t>(0);
  auto kernel = std::make_shared<std::string>();
  cmd->add_option("config", *config_path, "TOML config file")->required();
  cmd->add_option("--out", *out_dir, "output directory (created)");
  cmd->add_option("--set", *sets, "override a key: section.key=value (repeatable)");
  cmd->add_option("--seed", *seed, "run.seed");
  cmd->add_option("--threads", *threads, "run.threads");
  cmd->add_option("--kernel", *kernel, "run.kernel: auto or a name from `silodem kernels`");
  cmd->callback([=, &action] {
    action = [=] {
      SimConfig cfg = load_config(*config_path);
      for (const auto& s : *sets) apply_override(cfg, s);
      if (*seed >= 0) apply_override(cfg, "run.seed=" + std::to_string(*seed));
      if (*threads > 0) apply_override(cfg, "run.threads=" + std::to_string(*threads));
      if (!kernel->empty()) apply_override(cfg, "run.kernel=" + *kernel);
      cfg.validate();
      select_kernel(cfg.run_kernel);  // bad kernel names fail before anything is written
      const auto summary = run_member(cfg, *out_dir, RunOptions{}, default_observers(cfg));
      std::printf("discharge_rate = %.4g grains per unit time, %.3g particle-steps/s, state_hash %s -> %s\n",
                  summary["discharge_rate"].get<double>(), summary["particle_steps_per_second"].get<double>(),
                  summary["state_hash"].get<std::string>().c_str(), out_dir->c_str());
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
