// Owns: `silodem figures DIR`: a study folder's figures into DIR/figures/ (python3 -m silodem.figures).
// Not here: the figures themselves (python/silodem/figures/), finding Python (ensemble/python_tools).
#include <memory>
#include <string>

#include "cli/cli.hpp"
#include "ensemble/python_tools.hpp"

namespace dem::cli {

void register_figures(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "figures",
      "Draw the paper's Figs. 1-10, S1-S2 (and Beverloo, mu(I)) of a study folder with matplotlib: figX.png, "
      "figX.pdf, figX.csv and fits.json in DIR/figures (runs python3 -m silodem.figures; SILODEM_PYTHON and "
      "SILODEM_PYTHONPATH override the interpreter and the package)");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "study folder (from `silodem study`): D<D>-H<H>/merged/ case folders and study.json")->required();
  cmd->callback([=, &action] {
    action = [=] {
      render_figures(*dir);
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
