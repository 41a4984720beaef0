// Owns: `silodem figures DIR`: renders a study folder's figures into DIR/figures/.
// Not here: the figures themselves (study_figures.cpp).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/cli.hpp"
#include "study_figures.hpp"

namespace dem::cli {

void register_figures(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "figures", "Render the paper's Figs. 1-10, S1-S2 (and Beverloo, mu(I)) from a study folder with gnuplot");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "study folder (from `silodem study`): D<D>-H<H>/merged/ case folders and study.json")->required();
  cmd->callback([=, &action] {
    action = [=] {
      const auto made = render_figures(*dir);
      std::printf("figures: %zu PNGs in %s/figures\n", made.size(), dir->c_str());
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
