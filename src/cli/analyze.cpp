// Owns: `silodem analyze DIR`: recompute fields.h5's derived datasets and tables/ from stored sums.
// Not here: the analysis itself (analysis/ensemble_merge.hpp).
#include <cstdio>
#include <memory>
#include <string>

#include "analysis/ensemble_merge.hpp"
#include "cli/cli.hpp"

namespace dem::cli {

void register_analyze(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "analyze", "Recompute every derived table of a run folder (or re-merge an ensemble's member-*/ folders)");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "run folder holding fields.h5, or an ensemble folder holding member-*/")->required();
  cmd->callback([=, &action] {
    action = [=] {
      analysis::analyze_directory(*dir);
      std::printf("analyze: tables recomputed in %s\n", dir->c_str());
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
