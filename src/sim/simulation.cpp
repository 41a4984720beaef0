// Owns: the order of operations within one time step.
// Not here: the physics of each operation (integrator, kernels, silo_geometry, insertion).
#include "sim/simulation.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/insertion.hpp"
#include "engine/integrator.hpp"

namespace dem {

ContactParams make_contact_params(const SimConfig& cfg) {
  ContactParams cp{cfg.contact_k_n,  damping_beta(cfg.contact_e_p), damping_beta(cfg.contact_e_w), cfg.contact_mu_p,
                   cfg.contact_mu_w, cfg.contact_eta_t_ratio,       cfg.contact_clip_normal,        cfg.contact_k_t};
  cp.rolling = cfg.contact_rolling == "sds";
  cp.k_r = cfg.contact_k_r;
  cp.gamma_r = cfg.contact_gamma_r;
  cp.mu_r = cfg.contact_mu_r;
  return cp;
}

const KernelInfo& kernel_for(const SimConfig& cfg) {
  return select_kernel(cfg.run_kernel, contact_law(make_contact_params(cfg)));
}

Simulation::Simulation(const SimConfig& cfg) : Simulation(cfg, ParticleArrays{}) {
  p_ = random_fill(cfg_, rng_);
}

Simulation::Simulation(const SimConfig& cfg, ParticleArrays initial)
    : cfg_(cfg),
      cp_(make_contact_params(cfg)),
      geom_(SiloGeometry::of(cfg)),
      contact_(dem::contact_law(cp_)),  // the run's law, chosen here once
      kernel_(&select_kernel(cfg.run_kernel, contact_.law())),
      threads_(static_cast<int>(cfg.run_threads)),
      rng_(static_cast<uint64_t>(cfg.run_seed)),
      p_(std::move(initial)),
      d_max_(cfg.particles_diameter_max),
      gravity_(cfg.time_gravity) {
}

void Simulation::set_kernel(const KernelInfo& k) {
  if (!k.implements(contact_.law())) throw std::invalid_argument(missing_law(k, contact_.law()));
  kernel_ = &k;
}

void Simulation::set_contact_params(const ContactParams& cp) {
  if (cp.k_t != cfg_.contact_k_t) throw std::invalid_argument("contact params: k_t differs from contact.k_t");
  if (cp.rolling != cp_.rolling) throw std::invalid_argument("contact params: rolling differs from contact.rolling");
  cp_ = cp;
}

void Simulation::set_sampler(int64_t every, std::function<void(const SampleView&)> fn) {
  sample_every_ = every;
  sampler_ = std::move(fn);
}

void Simulation::restore_counters(int64_t step, bool open, int64_t open_step, double band_lo,
                                  std::vector<ExitEvent> exits) {
  step_ = step;
  open_step_ = open_step;
  geom_.orifice_open = open;
  band_lo_ = band_lo;
  exits_ = std::move(exits);
  rebuild_pending_ = true;
}

double Simulation::pile_top() const {
  double top = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) top = std::max(top, p_.y[i] + p_.radius[i]);
  return top;
}

double Simulation::mean_kinetic_energy() const { return kinetic_energy(p_) / static_cast<double>(p_.size()); }

void Simulation::open_orifice() {
  geom_.orifice_open = true;
  open_step_ = step_;
  band_lo_ = std::max(pile_top(), geom_.hopper_top()) + cfg_.insertion_band_gap;  // above the pile and the walls
  rebuild_pending_ = true;  // wall candidates change with the geometry
}

void Simulation::handle_exits() {
  if (!geom_.orifice_open) return;
  const double y_exit = -geom_.exit_depth;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.y[i] >= y_exit) continue;
    exits_.push_back({step_, p_.id[i], p_.mass[i]});
    reinsert_at_top(i);
  }
}

void Simulation::reinsert_at_top(std::size_t i) {
  contact_.forget_grain(p_, nl_, i);
  reinsert_grain(p_, i, 0.5 * geom_.width, band_lo_, cfg_.insertion_band_height, cfg_.insertion_max_attempts,
                 d_max_, rng_);
  rebuild_pending_ = true;
}

void Simulation::rebuild() {
  contact_.unbind(p_, nl_);
  build_neighbor_list(p_, geom_, d_max_, cfg_.neighbor_skin, nl_, grid_);
  contact_.bind(p_, nl_);
  rebuild_pending_ = false;
}

void Simulation::compute_forces(bool sample, bool reset) {
  if (reset) reset_forces(p_, gravity_);
  pair_log_.clear();
  wall_log_.clear();
  std::vector<PairContact>* pair_log = sample ? &pair_log_ : nullptr;
  std::vector<WallContact>* wall_log = sample ? &wall_log_ : nullptr;
  const double dt = reset ? 0.0 : cfg_.time_dt;  // the initial forces (reset) are no step: the law's state stays put
  kernel_->fn(contact_.law())(p_, nl_, cp_, contact_.pairs(dt), pair_log, threads_, scratch_);
  add_wall_forces(p_, nl_.wall_candidates, geom_, cp_, contact_.walls(dt), wall_log);
}

void Simulation::step() {
  if (step_ == 0 && nl_.builds == 0) {  // forces of the initial state, for the first half kick
    rebuild();
    compute_forces(false, true);
  }
  // One pass: kick-drift, the force reset (F -> F_old, gravity), and the scans that decide whether exits
  // need handling and the list a rebuild (the same tests as handle_exits and NeighborList::needs_rebuild).
  const bool have_build = nl_.built_for(p_.size());
  const DriftScan scan = kick_drift_reset(p_, cfg_.time_dt, gravity_,
                                          have_build ? nl_.x_at_build.data() : nullptr,
                                          have_build ? nl_.y_at_build.data() : nullptr, threads_);
  if (scan.y_min < -geom_.exit_depth) handle_exits();
  if (rebuild_pending_ || nl_.stale(scan.disp_sq)) rebuild();
  const bool sample = sampler_ && sample_every_ > 0 && (step_ + 1) % sample_every_ == 0;
  compute_forces(sample, false);
  kick(p_, cfg_.time_dt, threads_);
  ++step_;
  if (sample) sampler_(SampleView{p_, pair_log_, wall_log_, step_});
}

}  // namespace dem
