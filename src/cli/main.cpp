// Owns: the silodem command line entry point: subcommand dispatch and exit status.
// Not here: any subcommand's work (cli_*.cpp).
#include <csignal>
#include <cstdio>

#include "cli/cli.hpp"
#include "core/provenance.hpp"

int main(int argc, char** argv) {
  // A write past the file-size limit (ulimit -f) fails with EFBIG, an OutputError naming the file, instead of
  // killing the process with SIGXFSZ (which would leave its temporary files behind), in every command.
  std::signal(SIGXFSZ, SIG_IGN);
  dem::record_invocation(argc, argv);
  CLI::App app{"silodem: 2-D silo discharge DEM and its coarse-grained analysis"};
  app.set_version_flag("--version", dem::version_text(), "print the version, git commit, compiler and flags");
  app.require_subcommand(1);
  dem::cli::Action action;
  dem::cli::register_run(app, action);
  dem::cli::register_kernels(app, action);
  dem::cli::register_ensemble(app, action);
  dem::cli::register_study(app, action);
  dem::cli::register_figures(app, action);
  dem::cli::register_analyze(app, action);
  dem::cli::register_report(app, action);
  dem::cli::register_config(app, action);
  if (argc > 1 && argv[1][0] != '-') {  // name the word when it is not a subcommand
    bool known = false;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) known |= sub->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr, "silodem: error: unknown command '%s' (see silodem --help)\n", argv[1]);
      return dem::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : dem::kExitBadInput;
  }
  return dem::cli::guarded(action);
}
