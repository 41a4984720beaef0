// Owns: the driver of the two-pass contact pipeline (blocks, scratch, threads, accumulation, contact log).
// Not here: SIMD code (avx2.cpp, avx512.cpp); nothing in this file is built with ISA flags.
#include "kernels/pair_pipeline.hpp"

#include <omp.h>

#include <algorithm>

#include "core/branch_stats.hpp"
#include "kernels/inner_list.hpp"

namespace dem::kernels {
namespace {

// [pairs] below this many candidates per thread a fork/join (~1-2 us) costs more than it saves
constexpr uint32_t kMinPairsPerThread = 8192;

struct Spill {  // the j-side of a contact whose j belongs to a later thread's range
  uint32_t j;
  double fx, fy, tj;
};

// One thread's scratch, in PipelineScratch. Only capacity survives between calls: every entry is written
// before it is read, so results never depend on it (it is not state, just memory kept to avoid page faults).
struct Scratch {
  AlignedVector<uint32_t> ci, cj, ck;
  AlignedVector<double> dx, dy, rsq, fx, fy, ti, tj, ri, rj;
  std::vector<Spill> spill;
  std::vector<PairContact> log;
  ContactBlock block() {
    if (ci.size() < kBlockPairs + kLanePad) {
      const std::size_t cap = kBlockPairs + kLanePad;
      ci.resize(cap); cj.resize(cap); ck.resize(cap);
      dx.resize(cap); dy.resize(cap); rsq.resize(cap); fx.resize(cap); fy.resize(cap); ti.resize(cap); tj.resize(cap);
      ri.resize(cap); rj.resize(cap);
    }
    return {ci.data(), cj.data(), ck.data(), dx.data(), dy.data(), rsq.data(), fx.data(), fy.data(), ti.data(), tj.data(),
            ri.data(), rj.data()};
  }
};

// Adds the contacts [0, nc) of a block to the grains, in the reference's order of additions for each grain: grain g
// receives the j-sides of rows before g (all earlier in the list), then its own row's i-sides, each in list order.
// So the j-sides of the block go first, then its i-sides (a row split across two blocks is still in order: its
// j-sides all lie in rows before it). A j past i1 (a later thread's grain) goes to the spill list instead.
// Two passes in memory rather than one with each row summed in registers: no branch at row ends (a row has ~1.5
// contacts, so it mispredicted often), and the j-pass's stores do not wait on the i-pass's.
void accumulate(const ContactBlock& b, uint32_t nc, uint32_t i1, double* __restrict fx, double* __restrict fy,
                double* __restrict tq, std::vector<Spill>& spill) {
  const uint32_t *__restrict ci = b.ci, *__restrict cj = b.cj;
  const double *__restrict bfx = b.fx, *__restrict bfy = b.fy, *__restrict ti = b.ti, *__restrict tj = b.tj;
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t j = cj[c];
    if (j < i1) {
      fx[j] -= bfx[c];
      fy[j] -= bfy[c];
      tq[j] += tj[c];
    } else {
      spill.push_back({j, bfx[c], bfy[c], tj[c]});
    }
  }
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t i = ci[c];
    fx[i] += bfx[c];
    fy[i] += bfy[c];
    tq[i] += ti[c];
  }
}

// What every call hands the row passes: the grains, the rows to traverse, the law, both passes' inputs, the stages.
struct RowJob {
  ParticleArrays& p;
  const uint32_t* offsets;
  const ContactParams& cp;
  const PairInputs& in;
  const ForceInputs& fin;
  const PairStages& stages;
};

// Pairs of grains [i0, i1) (rows job.offsets of the list in job.in): distance pass, force pass, accumulation of
// everything that lands in [i0, i1).
void process_rows(const RowJob& job, uint32_t i0, uint32_t i1, bool want_log, Scratch& s) {
  ParticleArrays& p = job.p;
  const uint32_t* offsets = job.offsets;
  const ContactParams& cp = job.cp;
  const PairInputs& in = job.in;
  const ForceInputs& fin = job.fin;
  const PairStages& stages = job.stages;
  s.spill.clear();
  s.log.clear();
  ContactBlock b = s.block();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  double* tq = p.torque.data();
  const uint32_t k_end = offsets[i1];
  for (uint32_t kb = offsets[i0]; kb < k_end; kb += kBlockPairs) {
    const uint32_t ke = std::min(kb + kBlockPairs, k_end);
    uint32_t nc = 0;
    if (stages.find_and_force) {
      nc = stages.find_and_force(in, fin, cp, kb, ke, b);
    } else {
      nc = stages.find_contacts(in, kb, ke, b);
      if (nc == 0) continue;
      // the padding's i is the last contact's (not grain 0), so the rows of every vector stay ascending: the
      // fast pass reads i-sides through a window from its first lane's row when its last lane's lies within it
      const uint32_t last_row = b.ci[nc - 1];
      for (uint32_t c = nc; c < (nc + kLanePad - 1) / kLanePad * kLanePad; ++c) {
        b.ci[c] = last_row;
        b.cj[c] = b.ck[c] = 0;
        b.dx[c] = 1.0; b.dy[c] = 0.0; b.rsq[c] = 1.0;
        if (stages.carry_radii) b.ri[c] = b.rj[c] = 0.5;
      }
      stages.contact_forces(fin, cp, b, nc);
    }
    accumulate(b, nc, i1, fx, fy, tq, s.spill);
    if (want_log)
      for (uint32_t c = 0; c < nc; ++c) s.log.push_back({b.ci[c], b.cj[c], b.fx[c], b.fy[c]});
  }
}

void apply_spills(ParticleArrays& p, const Scratch& s) {
  for (const Spill& e : s.spill) {
    p.fx[e.j] -= e.fx;
    p.fy[e.j] -= e.fy;
    p.torque[e.j] += e.tj;
  }
}

}  // namespace

// One Scratch per thread of the widest call so far, the rows of a list built without them, and the per-pair
// damping of the current list and law.
class PipelineScratch {
 public:
  std::vector<Scratch> threads;
  AlignedVector<uint32_t> pair_i;  // CSR row of each candidate, when the list carries none
  // normal_damping() of each list entry, and what it was computed for: the list (its entries' address and
  // count, its build number) and the contact law (k_n, beta_p). Masses change only with a rebuild.
  struct DampingKey {
    const uint32_t* list = nullptr;
    std::size_t pairs = 0;
    int64_t build = -1;
    double k_n = 0.0, beta = 0.0;
    bool operator==(const DampingKey&) const = default;
  };
  AlignedVector<double> pair_eta;
  DampingKey eta_key;
  InnerList inner;  // the pruned traversal's list (PairStages::prune)
  Scratch& at(int t) {
    if (threads.size() <= static_cast<std::size_t>(t)) threads.resize(t + 1);
    return threads[t];
  }
};

}  // namespace dem::kernels

namespace dem {

KernelScratch::KernelScratch() : pipeline_(std::make_unique<kernels::PipelineScratch>()) {}
KernelScratch::~KernelScratch() = default;
KernelScratch::KernelScratch(const KernelScratch& other)
    : pipeline_(std::make_unique<kernels::PipelineScratch>(*other.pipeline_)) {}
KernelScratch& KernelScratch::operator=(const KernelScratch& other) {
  *pipeline_ = *other.pipeline_;
  return *this;
}

}  // namespace dem

namespace dem::kernels {

int64_t inner_list_prunes(KernelScratch& scratch) { return scratch.pipeline().inner.prunes; }

namespace {

// The CSR row of each candidate: the list's own, or (a list built elsewhere: tests) derived here into mem.
const uint32_t* candidate_rows(const NeighborList& nl, uint32_t n, PipelineScratch& mem) {
  const uint32_t npairs = static_cast<uint32_t>(nl.neighbors.size());
  if (nl.pair_i.size() == npairs) return nl.pair_i.data();
  mem.pair_i.resize(npairs);
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) mem.pair_i[k] = i;
  return mem.pair_i.data();
}

// normal_damping() of each list entry (PairStages::pair_damping), computed again only when the list or law changed.
const double* pair_damping_by_entry(const ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                                    const uint32_t* pair_i, PipelineScratch& mem) {
  const uint32_t npairs = static_cast<uint32_t>(nl.neighbors.size());
  const PipelineScratch::DampingKey key{nl.neighbors.data(), npairs, nl.builds, cp.k_n, cp.beta_p};
  if (!(mem.eta_key == key)) {
    mem.pair_eta.resize(npairs);
    for (uint32_t k = 0; k < npairs; ++k)
      mem.pair_eta[k] = normal_damping(reduced_mass(p.mass[pair_i[k]], p.mass[nl.neighbors[k]]), cp.beta_p, cp);
    mem.eta_key = key;
  }
  return mem.pair_eta.data();
}

// Points `in` (and eta_n) at the inner list of the pruned traversal, pruned again if due; returns its rows. The same
// stages then see the same contacts in the same order (inner_list.hpp); rows and threads stay the outer list's. With
// contact history the stages see each candidate's outer entry (PairInputs::entry): contacts keep it as ck, so the
// springs and eta_n stay by outer entry.
const uint32_t* use_inner_list(const ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                               const PairStages& stages, const PairShear* shear, PipelineScratch& mem, PairInputs& in,
                               const double*& eta_n) {
  const InnerList::Key key{nl.neighbors.data(), nl.neighbors.size(), nl.builds, p.size(), cp.k_n, cp.beta_p,
                           in.shear_x};
  refresh_inner_list(mem.inner, p, nl, in.pair_i, shear ? nullptr : eta_n, key, stages.find_contacts,
                     mem.at(0).block(), shear);
  in.pair_i = mem.inner.pair_i.data();
  in.pair_j = mem.inner.pair_j.data();
  if (shear) in.entry = mem.inner.outer.data();
  else if (eta_n) eta_n = mem.inner.eta.data();
  return mem.inner.offsets.data();
}

// Thread t owns grains [bounds[t], bounds[t+1]): equal shares of the outer list's candidates, cut at row starts.
std::vector<uint32_t> thread_bounds(const NeighborList& nl, uint32_t n, int threads) {
  const uint64_t npairs = nl.neighbors.size();
  std::vector<uint32_t> bounds(threads + 1);
  for (int t = 0; t <= threads; ++t) {
    const uint64_t target = npairs * static_cast<uint64_t>(t) / static_cast<uint64_t>(threads);
    bounds[t] = t == threads ? n
                             : static_cast<uint32_t>(std::lower_bound(nl.offsets.begin(), nl.offsets.begin() + n,
                                                                      static_cast<uint32_t>(target)) -
                                                     nl.offsets.begin());
  }
  return bounds;
}

// The rows split over `threads` OpenMP threads, then (after a barrier, in thread order) the spilled j-sides, the
// branch counters and the log.
void process_rows_threaded(const RowJob& job, uint32_t n, const NeighborList& nl, int threads, PipelineScratch& mem,
                           std::vector<PairContact>* log) {
  const std::vector<uint32_t> bounds = thread_bounds(nl, n, threads);
  mem.at(threads - 1);  // every thread's Scratch exists before the region (no resize inside it)
  std::vector<Scratch>& scratch = mem.threads;
  const bool want_log = log != nullptr;
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    process_rows(job, bounds[t], bounds[t + 1], want_log, scratch[t]);
#pragma omp barrier
#pragma omp single
    {
      uint64_t spills = 0;
      for (int u = 0; u < threads; ++u) {
        apply_spills(job.p, scratch[u]);
        spills += scratch[u].spill.size();
      }
      branch_stats::record(branch_stats::Branch::kPairsThreaded, omp_get_num_threads());
      if (spills) branch_stats::record(branch_stats::Branch::kPairSpills, omp_get_num_threads(), spills);
      if (want_log)
        for (int u = 0; u < threads; ++u) log->insert(log->end(), scratch[u].log.begin(), scratch[u].log.end());
    }
  }
}

}  // namespace

void run_pair_pipeline(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                       std::vector<PairContact>* log, int max_threads, KernelScratch& scratch_owner,
                       const PairStages& stages, const PairShear* shear) {
  PipelineScratch& mem = scratch_owner.pipeline();
  const uint32_t n = static_cast<uint32_t>(p.size());
  const uint32_t npairs = static_cast<uint32_t>(nl.neighbors.size());
  if (n == 0 || npairs == 0) return;
  double* shear_x = shear ? shear->x : nullptr;
  double* shear_y = shear ? shear->y : nullptr;
  PairInputs in{p.x.data(), p.y.data(), p.radius.data(), candidate_rows(nl, n, mem), nl.neighbors.data(), n,
                shear_x, shear_y};
  const double* eta_n = stages.pair_damping ? pair_damping_by_entry(p, nl, cp, in.pair_i, mem) : nullptr;
  const uint32_t* offsets = stages.prune ? use_inner_list(p, nl, cp, stages, shear, mem, in, eta_n) : nl.offsets.data();
  const ForceInputs fin{p.vx.data(), p.vy.data(), p.omega.data(), p.radius.data(), p.mass.data(), eta_n, n,
                        shear_x, shear_y, shear ? shear->dt : 0.0};
  const RowJob job{p, offsets, cp, in, fin, stages};
  const int threads = std::clamp(static_cast<int>(npairs / kMinPairsPerThread), 1, std::max(1, max_threads));
  if (threads > 1) {
    process_rows_threaded(job, n, nl, threads, mem, log);
    return;
  }
  Scratch& s = mem.at(0);
  process_rows(job, 0, n, log != nullptr, s);
  if (log) log->insert(log->end(), s.log.begin(), s.log.end());
}

}  // namespace dem::kernels
