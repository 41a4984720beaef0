// Owns: Simulation, the step pipeline (kick-drift, exits and re-insertion, neighbour rebuild, forces,
// kick) and the state it advances. Not here: phases, progress and output (run_driver.cpp), analysis.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/cell_list.hpp"
#include "engine/contact_state.hpp"
#include "core/config.hpp"
#include "kernels/contact_kernel.hpp"
#include "engine/particles.hpp"
#include "core/rng.hpp"
#include "engine/silo_geometry.hpp"

namespace dem {

struct ExitEvent {
  int64_t step;   // step at which the grain was found below -exit_depth
  int32_t id;
  double mass;
};

// What a sampling observer sees on a sample step: state after the force computation, with contacts.
struct SampleView {
  const ParticleArrays& particles;
  const std::vector<PairContact>& pair_contacts;
  const std::vector<WallContact>& wall_contacts;
  int64_t step;
};

ContactParams make_contact_params(const SimConfig& cfg);
// The kernel cfg runs: select_kernel of run.kernel for cfg's contact law (contact_law of its ContactParams).
const KernelInfo& kernel_for(const SimConfig& cfg);

class Simulation {
 public:
  // Builds the random fill for cfg.run_seed (orifice closed). Throws std::invalid_argument for a bad kernel.
  explicit Simulation(const SimConfig& cfg);
  // Starts from given particles instead of the random fill (tests, checkpoints).
  Simulation(const SimConfig& cfg, ParticleArrays initial);

  void step();                 // one time step
  void open_orifice();         // geometry switch; fixes the insertion band from the current pile top
  double pile_top() const;     // max (y + r) over grains
  double mean_kinetic_energy() const;

  // Called after the forces of a step whose (step+1) % every == 0, with that step's contacts.
  void set_sampler(int64_t every, std::function<void(const SampleView&)> fn);

  const SimConfig& config() const { return cfg_; }
  const ParticleArrays& particles() const { return p_; }
  ParticleArrays& particles_mut() { return p_; }
  const SiloGeometry& geometry() const { return geom_; }
  const KernelInfo& kernel() const { return *kernel_; }
  // Another kernel from the next step on (tests: one that is not registered, e.g. an emulated one). The caller
  // keeps k alive (results never depend on the kernel scratch it inherits). Throws std::invalid_argument for a
  // kernel without the run's contact law (missing_law's message).
  void set_kernel(const KernelInfo& k);
  const NeighborList& neighbor_list() const { return nl_; }
  const std::vector<ExitEvent>& exits() const { return exits_; }
  int64_t step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * cfg_.time_dt; }
  double band_lo() const { return band_lo_; }
  int64_t open_step() const { return open_step_; }  // step at which the orifice opened
  Rng& rng() { return rng_; }
  void force_rebuild() { rebuild_pending_ = true; }
  // Takes grain i (memory index) out of the pile and reinserts it in the band at the top, at rest, as an exited
  // grain is, but without counting an exit (the clog protocol's last resort, run/clog_detector.hpp).
  void reinsert_at_top(std::size_t i);
  ContactLaw contact_law() const { return contact_.law(); }
  // The law's state per contact (the tangential springs of contact.k_t > 0; empty otherwise), keyed by grain
  // ids, and putting saved ones back (throws std::invalid_argument for springs that do not fit these grains).
  ContactHistoryState contact_history() const { return contact_.saved(p_, nl_); }
  void restore_contact_history(ContactHistoryState s) { contact_.restore(std::move(s), p_.size()); }
  // The fill schedule's knobs (run_driver.cpp): gravity along -y, and the contact parameters.
  void set_gravity(double g) { gravity_ = g; }
  // cp.k_t must be the config's (it chose the law, once; std::invalid_argument otherwise).
  void set_contact_params(const ContactParams& cp);

  // Restores counters for checkpoint resume (state arrays are restored through particles_mut()).
  void restore_counters(int64_t step, bool open, int64_t open_step, double band_lo, std::vector<ExitEvent> exits);

 private:
  void compute_forces(bool sample, bool reset);  // reset: zero F, T and add gravity first
  void rebuild();                                // the neighbour list, and the springs moved onto it
  void handle_exits();

  SimConfig cfg_;
  ContactParams cp_;
  SiloGeometry geom_;
  ContactState contact_;     // the run's contact law and its state per contact (before kernel_: it picks by law)
  const KernelInfo* kernel_;
  int threads_;              // run.threads: passed to every parallel region of the step
  KernelScratch scratch_;    // the kernel's memory between steps
  Rng rng_;
  ParticleArrays p_;
  NeighborList nl_;
  CellGrid grid_;
  double d_max_;
  double gravity_;
  int64_t step_ = 0;
  double band_lo_ = 0.0;
  int64_t open_step_ = 0;
  bool rebuild_pending_ = true;
  std::vector<ExitEvent> exits_;
  std::vector<PairContact> pair_log_;
  std::vector<WallContact> wall_log_;
  int64_t sample_every_ = 0;
  std::function<void(const SampleView&)> sampler_;
};

}  // namespace dem
