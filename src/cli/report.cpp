// Owns: `silodem report DIR [--out FILE]`: one self-contained report.html for a study (python3 -m silodem.report).
// Not here: the page (python/silodem/report.py), finding Python (ensemble/python_tools).
#include <memory>
#include <string>

#include "cli/cli.hpp"
#include "ensemble/python_tools.hpp"

namespace dem::cli {

void register_report(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "report",
      "Write DIR/report.html: every figure embedded, the case table with wall times and discharge rates +- s.e., "
      "the fits and the provenance, readable offline (draws missing figures first; python3 -m silodem.report)");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "study folder (from `silodem study`)")->required();
  cmd->add_option("--out", *out, "the HTML file (default DIR/report.html)");
  cmd->callback([=, &action] {
    action = [=] {
      write_report(*dir, *out);
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
