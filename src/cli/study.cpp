// Owns: `silodem study STUDY_CONFIG [--runs N] [--steps S] [--jobs J] [--out DIR] [--set k=v]... [--no-figures]
// [--protocol members|chains] [--chains C] [--plan [--json]]`.
// Not here: the case list and running it (study.cpp).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli.hpp"
#include "cli/default_observers.hpp"
#include "kernels/contact_kernel.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "ensemble/study.hpp"

namespace dem::cli {
namespace {

// `--plan --json`: the projection as one JSON object.
nlohmann::json plan_json(const StudyProjection& pr) {
  nlohmann::json j = {{"jobs", pr.jobs},
                      {"projected_seconds", pr.projected_seconds},
                      {"particle_steps", pr.particle_steps},
                      {"calibration",
                       {{"seconds", pr.calibration_seconds},
                        {"fill_seconds_per_particle_step", pr.fill_seconds_per_particle_step},
                        {"flow_seconds_per_particle_step", pr.flow_seconds_per_particle_step}}},
                      {"cases", nlohmann::json::array()}};
  for (const auto& c : pr.cases) {
    j["cases"].push_back({{"name", c.c.name()},
                          {"D", c.c.orifice_width},
                          {"H", c.c.height},
                          {"N", c.c.particles},
                          {"members", c.members},
                          {"fill_steps", c.fill_steps},
                          {"fills", c.fills},
                          {"particle_steps", c.particle_steps},
                          {"projected_seconds", c.seconds}});
    if (!c.c.sweep_key.empty())
      j["cases"].back()["sweep"] = {{"key", c.c.sweep_key}, {"value", c.c.sweep_value.label}};
  }
  j["fills"] = nlohmann::json::array();
  for (const auto& f : pr.fills)
    j["fills"].push_back({{"id", f.id},
                          {"case", f.first_case},
                          {"N", f.particles},
                          {"members", f.members},
                          {"shared", f.shared},
                          {"fill_steps", f.fill_steps},
                          {"particle_steps", f.particle_steps}});
  j["fill_particle_steps_saved"] = pr.fill_particle_steps_saved;
  j["protocol"] = protocol_name(pr.protocol);
  if (pr.chains > 0) j["chains"] = pr.chains;
  return j;
}

int total_fills(const StudyProjection& pr) {
  int n = 0;
  for (const auto& c : pr.cases) n += c.fills;
  return n;
}

// The line that sets the plan's protocol against the other one (the same calibration).
void print_other_protocol(const StudyProjection& mine, const StudyProjection& other) {
  const auto name = [](const StudyProjection& p) {
    return p.chains > 0 ? std::to_string(p.chains) + " chains per case" : std::string("members");
  };
  const double ratio = other.particle_steps > 0 ? static_cast<double>(mine.particle_steps) / other.particle_steps : 0;
  std::printf("protocol: %s, %.3e particle-steps, %d fills, %.2f h; with %s (study.protocol = \"%s\"): %.3e "
              "particle-steps, %d fills, %.2f h (this plan %+.1f %% of its particle-steps)\n",
              name(mine).c_str(), static_cast<double>(mine.particle_steps), total_fills(mine),
              mine.projected_seconds / 3600.0, name(other).c_str(), protocol_name(other.protocol),
              static_cast<double>(other.particle_steps), total_fills(other), other.projected_seconds / 3600.0,
              100.0 * (ratio - 1.0));
}

void print_plan(const std::vector<StudyProjection>& both, const StudyPlan& plan, bool json) {
  const StudyProjection& pr = both[0];
  if (json) {
    nlohmann::json j = plan_json(pr);
    nlohmann::json other = plan_json(both[1]);
    j["other_protocol"] = {{"protocol", other["protocol"]}, {"particle_steps", other["particle_steps"]},
                           {"projected_seconds", other["projected_seconds"]}, {"fills", total_fills(both[1])},
                           {"cases", other["cases"]}};
    if (both[1].chains > 0) j["other_protocol"]["chains"] = both[1].chains;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("calibration: %.1f s (%d members of the first case at N <= 1500 side by side); per member, "
              "%.3g s per particle-step in the fill, %.3g after the opening\n",
              pr.calibration_seconds, pr.jobs, pr.fill_seconds_per_particle_step, pr.flow_seconds_per_particle_step);
  int name_width = 10;  // the paper's case names fit; a sweep's case (sweep-contact.mu_p-0.2) widens the column
  for (const auto& c : pr.cases) name_width = std::max(name_width, static_cast<int>(c.c.name().size()));
  std::printf("%-*s %5s %5s %7s %8s %6s %10s %14s %10s\n", name_width, "case", "D", "H", "N",
              pr.chains > 0 ? "blocks" : "members", "fills",
              "fill steps", "particle-steps", "projected");
  for (const auto& c : pr.cases)
    std::printf("%-*s %5g %5g %7lld %8d %6d %10lld %14.3e %9.2f h\n", name_width, c.c.name().c_str(), c.c.orifice_width,
                c.c.height, static_cast<long long>(c.c.particles), c.members, c.fills,
                static_cast<long long>(c.fill_steps), static_cast<double>(c.particle_steps), c.seconds / 3600.0);
  int shared = 0, from_shared = 0;
  for (const auto& f : pr.fills)
    if (f.shared) {
      ++shared;
      from_shared += f.members;
    }
  std::printf("fills: %zu distinct piles to fill, %d of them shared by %d members (each filled once in DIR/piles/); "
              "%.3e particle-steps of fills saved\n",
              pr.fills.size(), shared, from_shared, static_cast<double>(pr.fill_particle_steps_saved));
  if (pr.chains > 0)
    std::printf("study: %zu cases, %d chains each (one fill and %lld transient steps per chain, then %d blocks of %lld "
                "recorded steps), %.3e particle-steps to run; projected wall time %.2f h with %d jobs at a time\n",
                pr.cases.size(), pr.chains, static_cast<long long>(plan.base.run_transient_steps),
                plan.case_members(pr.chains) / pr.chains, static_cast<long long>(plan.steps),
                static_cast<double>(pr.particle_steps), pr.projected_seconds / 3600.0, pr.jobs);
  else
    std::printf("study: %zu cases, %d members each (%lld recorded + %lld transient steps), %.3e particle-steps to run; "
                "projected wall time %.2f h with %d jobs at a time\n",
                pr.cases.size(), plan.runs, static_cast<long long>(plan.steps),
                static_cast<long long>(plan.base.run_transient_steps), static_cast<double>(pr.particle_steps),
                pr.projected_seconds / 3600.0, pr.jobs);
  print_other_protocol(pr, both[1]);
}

}  // namespace

void register_study(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "study", "Run the paper's D and H sweeps and any [study.sweeps] (one ensemble per case), then the figures");
  auto config_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>("study");
  auto sets = std::make_shared<std::vector<std::string>>();
  auto runs = std::make_shared<int>(0);
  auto steps = std::make_shared<int64_t>(0);
  auto jobs = std::make_shared<int>(0);
  auto quiet = std::make_shared<bool>(false);
  auto no_figures = std::make_shared<bool>(false);
  auto protocol = std::make_shared<std::string>();
  auto chains = std::make_shared<int>(0);
  cmd->add_option("config", *config_path, "study config: a run config plus a [study] table (configs/paper.toml)")
      ->required();
  cmd->add_option("--runs", *runs, "members per case (default: study.runs, the paper's 50)");
  cmd->add_option("--steps", *steps, "recorded steps per member (default: study.steps, the paper's 1e6)");
  cmd->add_option("--jobs", *jobs, "members at a time on this machine (default: one per core)");
  cmd->add_option("--out", *out_dir, "study folder: one ensemble folder per case, figures/ (rerun resumes)");
  cmd->add_option("--set", *sets, "override a key for every member: section.key=value (repeatable)");
  cmd->add_option("--protocol", *protocol, "members or chains (default: study.protocol, members)");
  cmd->add_option("--chains", *chains, "chains per case with the chains protocol (default: study.chains, or --jobs)");
  cmd->add_flag("--quiet", *quiet, "no progress lines");
  cmd->add_flag("--no-figures", *no_figures, "skip rendering (run `silodem figures DIR` later)");
  auto plan_only = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);
  auto* out_opt = cmd->get_option("--out");
  cmd->add_flag("--plan", *plan_only,
                "run nothing but a short calibration: print each case's cost and the projected wall time with the "
                "jobs it would use (with --out: only what remains of that study)");
  cmd->add_flag("--json", *json, "with --plan: print the projection as JSON");
  cmd->callback([=, &action] {
    action = [=] {
      StudyPlan plan = load_study(*config_path);
      resolve_config(plan.base, *sets);
      apply_study_overrides(plan, {}, *runs, *steps);  // --runs/--steps on top; validates every case
      apply_protocol_overrides(plan, *protocol, *chains);
      if (*plan_only) {
        const std::filesystem::path out = *out_dir;
        print_plan(project_study(plan, out_opt->count() > 0 ? &out : nullptr, *jobs), plan, *json);
        return kExitOk;
      }
      StudyOptions opts;
      opts.jobs = *jobs;
      opts.quiet = *quiet;
      opts.world = mpi_world();
      opts.observers = default_observers;
      opts.figures = !*no_figures;
      run_study(plan, *out_dir, opts);
      if (opts.world.rank == 0)
        std::printf("study: %zu cases of %d %s -> %s%s\n", plan.cases().size(), plan.runs,
                    plan.protocol == StudyProtocol::kChains ? "samples (blocks of chains)" : "members",
                    out_dir->c_str(), opts.figures ? " (figures in figures/)" : "");
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
