// Owns: `silodem kernels`: every kernel with its description, whether this CPU runs it, and which auto picks.
// Not here: the table (kernels/registry.cpp).
#include <algorithm>
#include <cstdio>
#include <string>

#include "cli/cli.hpp"
#include "kernels/contact_kernel.hpp"

namespace dem::cli {

void register_kernels(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("kernels", "List the contact kernels, their support here, and the selected one");
  cmd->callback([&action] {
    action = [] {
      const KernelInfo& chosen = select_kernel("auto");
      int width = 4;  // the name column fits the longest name, so the columns stay aligned as rows are added
      for (const auto& k : available_kernels()) width = std::max(width, static_cast<int>(k.name.size()));
      std::printf("%-*s %-10s %-9s %-8s %s\n", width, "name", "supported", "selected", "history", "description");
      for (const auto& k : available_kernels())
        std::printf("%-*s %-10s %-9s %-8s %s\n", width, std::string(k.name).c_str(), kernel_supported(k) ? "yes" : "no",
                    &k == &chosen ? "*" : "", k.contact_history() ? "yes" : "no", std::string(k.description).c_str());
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
