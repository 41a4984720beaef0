// Owns: `silodem study --plan`: the calibration on this machine and the projection of a study's wall time, each
// distinct pile counted once. Not here: running the study (study.cpp), which members share (study_fills), run/fill.hpp.
#include <algorithm>
#include <chrono>
#include <map>
#include <cmath>
#include <thread>

#include "ensemble/ensemble.hpp"
#include "ensemble/piles.hpp"
#include "ensemble/study.hpp"
#include "run/fill.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

// [grains] the calibration silo: the first case's W, D and config at this N (a pile ~ 40 d tall at W = 40)
constexpr int64_t kCalibrationGrains = 1500;
constexpr int64_t kCalibrationFlowSteps = 5000;  // [steps] after opening, timed
// Cost of the analysis sampling on top of the step (summary.json's sampling_overhead at the defaults, D = 14:
// median 0.031 of five runs on Zen 5 after issue 21's sampling work, docs/ANALYSIS.md Cost; 0.07 before)
constexpr double kSamplingOverhead = 0.031;

struct CalibrationRun {
  double fill_seconds = 0, flow_seconds = 0;
  int64_t fill_steps = 0;
};

// One calibration member: the config's own fill (timed), then kCalibrationFlowSteps of discharge (timed).
CalibrationRun calibrate_one(SimConfig cfg) {
  CalibrationRun r;
  Simulation sim(cfg);
  const auto t0 = Clock::now();
  r.fill_steps = settle_fill(sim, /*quiet=*/true);
  const auto t1 = Clock::now();
  sim.open_orifice();
  for (int64_t s = 0; s < kCalibrationFlowSteps; ++s) sim.step();
  const auto t2 = Clock::now();
  r.fill_seconds = std::chrono::duration<double>(t1 - t0).count();
  r.flow_seconds = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

// Calibration: `jobs` members side by side, as the study runs them (one thread each): pr's seconds per
// particle-step of one member while `jobs` members share the machine.
void calibrate(const StudyPlan& plan, const StudyCase& first, StudyProjection& pr) {
  SimConfig cal = member_config(plan.case_config(first), 0);
  cal.particles_count = std::min<int64_t>(cal.particles_count, kCalibrationGrains);
  cal.validate();
  std::vector<CalibrationRun> runs(pr.jobs);
  const auto t0 = Clock::now();
  {
    std::vector<std::thread> threads;
    for (int j = 0; j < pr.jobs; ++j) {
      SimConfig c = cal;
      c.run_seed = cal.run_seed + j;
      threads.emplace_back([&runs, j, c] { runs[j] = calibrate_one(c); });
    }
    for (auto& t : threads) t.join();
  }
  pr.calibration_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  double fill_ps = 0, flow_ps = 0, fill_s = 0, flow_s = 0;
  for (const auto& r : runs) {
    fill_ps += static_cast<double>(r.fill_steps * cal.particles_count);
    flow_ps += static_cast<double>(kCalibrationFlowSteps * cal.particles_count);
    fill_s += r.fill_seconds;
    flow_s += r.flow_seconds;
  }
  pr.fill_seconds_per_particle_step = fill_s / fill_ps;
  pr.flow_seconds_per_particle_step = flow_s / flow_ps * (1.0 + kSamplingOverhead);
}

struct CaseFills {
  int own = 0, shared_here = 0;  // own fills of this case's fillers; shared piles this case fills first
  int todo = 0;                  // fillers (members, or chains' first blocks) still to run
};

// Case i's unfinished fillers (members, or each chain's first block: member k = chain k) and the fills they need:
// each distinct pile is filled once (study_fills), a shared one in the first case that needs it (unless finished in
// out/piles), an own one by its filler; each is appended to pr.fills (fill_of: pile id -> pr.fills), the fills
// spared count as saved.
CaseFills count_case_fills(const StudyPlan& plan, std::size_t i, const SimConfig& cfg, const StudyFills& fills,
                           const fs::path* out, std::map<std::string, std::size_t>& fill_of, PlanCase& pc,
                           StudyProjection& pr) {
  const StudyCase& c = pc.c;
  const double n = static_cast<double>(c.particles);
  const int64_t pile_particle_steps = static_cast<int64_t>(n * static_cast<double>(pc.fill_steps));
  CaseFills f;
  for (int k = 0; k < plan.case_fillers(pr.chains); ++k) {
    if (out && member_finished(*out / c.name(), k)) continue;
    ++f.todo;
    const std::string& id = fills.member_piles[i][k];
    if (id.empty()) {
      ++f.own;
      pr.fills.push_back({pile_id(pile_key_of(member_config(cfg, k))), c.name(), c.particles, 1, false,
                          pc.fill_steps, pile_particle_steps});
      continue;
    }
    if (out && pile_finished(*out / kPilesDirName, id)) {  // filled by an earlier invocation
      pr.fill_particle_steps_saved += pile_particle_steps;
      continue;
    }
    auto [it, fresh] = fill_of.try_emplace(id, pr.fills.size());
    if (fresh) {
      ++f.shared_here;
      pr.fills.push_back({id, c.name(), c.particles, 0, true, pc.fill_steps, pile_particle_steps});
    } else {
      pr.fill_particle_steps_saved += pile_particle_steps;
    }
    ++pr.fills[it->second].members;
  }
  return f;
}

// The case's particle-steps and projected wall time with members: the shared piles first, `jobs` at a time; then
// the members, `jobs` at a time: ceil(members / jobs) rounds of their mean time (the own-fill members fill, the
// others start from a pile).
void project_member_case(const SimConfig& cfg, const CaseFills& f, const StudyProjection& pr, PlanCase& pc) {
  const double n = static_cast<double>(pc.c.particles);
  pc.members = f.todo;
  pc.fills = f.own + f.shared_here;
  const double flow_steps = static_cast<double>(cfg.run_transient_steps + cfg.run_steps);
  const double fill_ps = static_cast<double>(pc.fill_steps);
  pc.particle_steps = static_cast<int64_t>(n * (pc.fills * fill_ps + pc.members * flow_steps));
  const double fill_seconds = n * fill_ps * pr.fill_seconds_per_particle_step;
  const double flow_seconds = n * flow_steps * pr.flow_seconds_per_particle_step;
  const int pile_rounds = (f.shared_here + pr.jobs - 1) / pr.jobs;
  const int rounds = (pc.members + pr.jobs - 1) / pr.jobs;
  const double mean_member = pc.members > 0 ? flow_seconds + fill_seconds * f.own / pc.members : 0.0;
  pc.seconds = pile_rounds * fill_seconds + rounds * mean_member;
}

// The same with chains: the shared piles, then the chains `jobs` at a time, each its own fill (unless from a pile)
// and transient (unless its first block is done) and its unfinished blocks one after another; a round lasts as
// long as its longest chain.
void project_chain_case(const StudyPlan& plan, const SimConfig& cfg, std::size_t i, const StudyFills& fills,
                        const fs::path* out, const CaseFills& f, const StudyProjection& pr, PlanCase& pc) {
  const double n = static_cast<double>(pc.c.particles);
  const double fill_ps = static_cast<double>(pc.fill_steps);
  pc.fills = f.own + f.shared_here;
  pc.members = 0;
  double steps = pc.fills * fill_ps, longest = 0.0;
  for (int c = 0; c < pr.chains; ++c) {
    int blocks = 0;
    for (int k = c; k < plan.case_members(pr.chains); k += pr.chains)
      blocks += !(out && member_finished(*out / pc.c.name(), k));
    const bool started = out && member_finished(*out / pc.c.name(), c);
    const bool own_fill = !started && fills.member_piles[i][c].empty();
    const double flow = (started ? 0.0 : static_cast<double>(cfg.run_transient_steps)) +
                        static_cast<double>(blocks) * static_cast<double>(cfg.run_steps);
    pc.members += blocks;
    steps += flow;
    longest = std::max(longest, n * ((own_fill ? fill_ps : 0.0) * pr.fill_seconds_per_particle_step +
                                     flow * pr.flow_seconds_per_particle_step));
  }
  pc.particle_steps = static_cast<int64_t>(n * steps);
  const int pile_rounds = (f.shared_here + pr.jobs - 1) / pr.jobs;
  const int rounds = (pr.chains + pr.jobs - 1) / pr.jobs;
  pc.seconds = pile_rounds * n * fill_ps * pr.fill_seconds_per_particle_step + rounds * longest;
}

// Every case of `plan` under its own protocol, with the calibration of `calibrated`.
StudyProjection project_cases(const StudyPlan& plan, const fs::path* out, const StudyProjection& calibrated) {
  StudyProjection pr = calibrated;
  pr.protocol = plan.protocol;
  pr.chains = plan.chain_count(pr.jobs);
  const auto cases = plan.cases();
  const StudyFills fills = study_fills(plan, pr.chains);
  std::map<std::string, std::size_t> fill_of;  // pile id -> pr.fills
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const SimConfig cfg = plan.case_config(cases[i]);
    PlanCase pc;
    pc.c = cases[i];
    pc.fill_steps = expected_fill_steps(cfg);
    const CaseFills f = count_case_fills(plan, i, cfg, fills, out, fill_of, pc, pr);
    if (pr.chains > 0)
      project_chain_case(plan, cfg, i, fills, out, f, pr, pc);
    else
      project_member_case(cfg, f, pr, pc);
    pr.projected_seconds += pc.seconds;
    pr.particle_steps += pc.particle_steps;
    pr.cases.push_back(pc);
  }
  return pr;
}

}  // namespace

std::vector<StudyProjection> project_study(const StudyPlan& plan, const fs::path* out, int jobs) {
  StudyProjection calibrated;
  calibrated.jobs = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  calibrate(plan, plan.cases().front(), calibrated);
  StudyPlan other = plan;
  other.protocol = plan.protocol == StudyProtocol::kChains ? StudyProtocol::kMembers : StudyProtocol::kChains;
  return {project_cases(plan, out, calibrated), project_cases(other, out, calibrated)};
}

}  // namespace dem
