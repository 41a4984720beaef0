// Owns: the paper's study as data (the D sweep at one H, the H sweep at one D, the paper's N per H, and the
// [study.sweeps] of any other key around the base case) read from a study config's [study] table, and running
// it: one ensemble per case, then the figures.
// Not here: an ensemble (ensemble.hpp), the figures (python_tools.hpp).
#pragma once
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "ensemble/ensemble.hpp"

namespace dem {

// One value of a [study.sweeps] entry: the TOML text applied to the config, and the label that names its case.
struct SweepValue {
  std::string toml;   // "0.1", "3", "true", "\"drop\"" (a float in its shortest round-trip decimal form)
  std::string label;  // "0.1", "3", "true", "drop" (file-system safe: [A-Za-z0-9._+-] only)
};
// One [study.sweeps] entry: a config key and its values, each a case at the study's base case (D =
// height_sweep_orifice, H = orifice_sweep_height, its N) with that one key changed (study_sweeps.cpp).
struct StudySweep {
  std::string key;                  // "contact.mu_p"
  std::vector<SweepValue> values;   // in the config's order
};
// The keys a sweep may not vary, each with the reason (the study sets them itself).
const std::vector<std::pair<std::string, std::string>>& keys_the_study_sets();

struct StudyCase {
  double orifice_width;  // D [d]
  double height;         // H [d], the fill height the paper names the case by
  int64_t particles;     // N for that H (the paper's table)
  std::string sweep_key;    // a sweep's case: the key it changes from the base ("" for the D and H sweeps' cases)
  SweepValue sweep_value;   // ... and its value
  std::string name() const;  // "D14-H250"; a sweep's case "sweep-<key>-<label>", e.g. "sweep-contact.mu_p-0.2"
};

// Where each value of a sweep is: its own case, or a case of the same config (the base case, for the base's value).
struct SweepPoint {
  SweepValue value;
  std::string case_name;
};
struct SweepCases {
  std::string key;
  SweepValue base;                   // the base case's value of the key
  std::string base_case;             // the base case's name (D<height_sweep_orifice>-H<orifice_sweep_height>)
  std::vector<SweepPoint> points;    // one per value, in the config's order
};

// How a case gets its samples: `runs` independent members, each filled and through the transient (the default), or
// a few long chains, each filled and through the transient once and then recorded block after block.
enum class StudyProtocol { kMembers, kChains };
const char* protocol_name(StudyProtocol p);  // "members", "chains" (study.protocol)

struct StudyPlan {
  SimConfig base;                     // every key but the [study] table; cases set D and N on top
  int runs = 50;                      // members per case (chains: blocks per case, at least)
  StudyProtocol protocol = StudyProtocol::kMembers;  // study.protocol
  int chains = 0;                     // study.chains (chains only; 0: the jobs the study runs at once)
  int64_t steps = 1000000;            // recorded steps per member (run.steps)
  std::vector<double> orifice_widths; // D sweep ...
  double orifice_sweep_height = 250;  // ... at this H
  std::vector<double> heights;        // H sweep ...
  std::vector<int64_t> particle_counts;  // ... with N per height (same order)
  double height_sweep_orifice = 14;   // ... at this D
  int snapshots_per_member = 1;       // output.snapshot_every = steps / this, unless set explicitly (0: none)
  std::vector<StudySweep> sweeps;     // [study.sweeps], in key order
  // The D sweep, then the heights not already in it, then each sweep's values whose config is no case's yet.
  std::vector<StudyCase> cases() const;
  SimConfig case_config(const StudyCase& c) const;
  std::vector<SweepCases> sweep_cases() const;  // each sweep's values and their cases (empty without sweeps)
  // The chains a case runs when `jobs` run at once (0 with members): study.chains, else jobs.
  int chain_count(int jobs) const;
  // A case's member folders: runs, or with C chains C x ceil(runs / C) blocks (member k: block k / C of chain k % C).
  int case_members(int chains) const;
  // The members of a case that fill (or start from a pile): every member, or each chain's first block.
  int case_fillers(int chains) const { return chains > 0 ? chains : runs; }
};

// Which members of a study share a fill (ensemble/piles.hpp): the study's distinct piles (member configs with the
// same pile key: the D sweep's cases have the same N, so member k of each fills the same pile), and for each case
// and member the shared pile it starts from, or "" when no other member needs its pile (it fills its own).
struct StudyPile {
  std::string id;               // pile_id
  SimConfig cfg;                // the member config of its first member, in case order
  std::size_t first_case = 0;   // index into cases() of that member
  int members = 0;              // members of the study whose pile it is
  bool shared() const { return members > 1; }
};
struct StudyFills {
  std::vector<StudyPile> piles;                        // every distinct pile, in the order first needed
  std::vector<std::vector<std::string>> member_piles;  // [case][member]: the shared pile's id, or "" (own fill)
};
StudyFills study_fills(const StudyPlan& plan, int chains = 0);  // chains: as StudyPlan::chain_count (0: members)

// Reads a study config: a normal run config plus a [study] table (see configs/paper.toml).
StudyPlan load_study(const std::string& path);
// Command-line changes, applied in this order: --set to the base (every member), then --runs/--steps.
void apply_study_overrides(StudyPlan& plan, const std::vector<std::string>& sets, int runs, int64_t steps);
// --protocol (replaces study.protocol; "" keeps it) and --chains (replaces study.chains; 0 keeps it), checked as the
// keys are (ConfigError naming the flag).
void apply_protocol_overrides(StudyPlan& plan, const std::string& protocol, int chains);

struct StudyOptions {
  int jobs = 0;            // per ensemble, as `silodem ensemble --jobs`
  bool quiet = false;
  bool figures = true;     // render DIR/figures at the end
  MpiWorld world;          // as EnsembleOptions::world
  ObserverFactory observers;  // as EnsembleOptions::observers
};

// `silodem study --plan`: the study's cost on this machine, from a short calibration (study_plan.cpp).
struct PlanCase {
  StudyCase c;
  int members = 0;             // members still to run (all; with an out folder, those not finished in it)
  int64_t fill_steps = 0;      // expected fill steps per fill (run/fill.hpp expected_fill_steps)
  int fills = 0;               // fills this case runs: its members' own, and the shared piles first needed here
  int64_t particle_steps = 0;  // N x (fills x fill steps + members x (transient + recorded steps))
  double seconds = 0.0;        // projected wall time: the shared piles, then the members, `jobs` at a time
};
struct PlanFill {              // one distinct pile still to fill
  std::string id;              // pile_id (a pile folder of DIR/piles/ when shared)
  std::string first_case;      // the case that fills it
  int64_t particles = 0;
  int members = 0;             // members still to run that start from it
  bool shared = false;         // filled once in DIR/piles/ for two or more members of the study
  int64_t fill_steps = 0;
  int64_t particle_steps = 0;  // N x fill steps
};
struct StudyProjection {
  std::vector<PlanCase> cases;
  int jobs = 1;                                  // members at a time (the study's --jobs; default one per core)
  StudyProtocol protocol = StudyProtocol::kMembers;
  int chains = 0;                                // chains per case (chains protocol), each its blocks in turn
  double fill_seconds_per_particle_step = 0.0;   // one member's, with `jobs` members sharing the machine
  double flow_seconds_per_particle_step = 0.0;   // the same after the opening, analysis sampling included
  double calibration_seconds = 0.0;              // wall time the calibration took
  int64_t particle_steps = 0;                    // over the cases
  double projected_seconds = 0.0;                // over the cases (they run one after another)
  std::vector<PlanFill> fills;                   // every distinct pile to fill (each once)
  int64_t fill_particle_steps_saved = 0;         // the fills of members that start from a shared pile
};
// Calibrates (a few seconds: `jobs` small members of the first case side by side, fill then flow) and projects
// every case, under plan.protocol and then under the other protocol (the same calibration): [0] the plan's own,
// [1] the other. out: a study folder whose finished members are not counted (null: count every member).
std::vector<StudyProjection> project_study(const StudyPlan& plan, const std::filesystem::path* out, int jobs);

// Runs every case as an ensemble in out/<case name>/ (resumable), writes out/study.json, then the figures.
void run_study(const StudyPlan& plan, const std::filesystem::path& out, const StudyOptions& opts);

}  // namespace dem
