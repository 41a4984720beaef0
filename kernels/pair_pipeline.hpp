// Owns: the two-pass contact pipeline the SIMD kernels share: candidate pairs in L2-sized blocks -> dense
// contact list (ISA stage) -> one force per contact (ISA stage) -> accumulation in list order; OpenMP split.
// Not here: arithmetic on pairs (the ISA files' stages), the force law itself (contact_model.hpp).
//
// Why two passes: a settled or flowing pile has ~2.5 half-list candidates and ~0.9 contacts per grain, so
// SIMD over one grain's neighbours leaves most lanes empty. The distance pass streams all candidates of a
// block 8 (or 4) at a time and compacts the touching ones; the force pass then runs full lanes over them.
//
// Accumulation is scalar, in the scalar reference's order (i ascending, then list order), so one thread
// reproduces the reference's sums exactly. With T threads, thread t owns the grains [b_t, b_{t+1}) and the
// candidates of their rows (balanced by candidate count); a contact whose j lies past b_{t+1} defers its
// j-side to a serial pass in thread order after a barrier: race-free and deterministic for a given T.
// This file is compiled without ISA flags; the ISA files see only the plain structs below.
#pragma once
#include <cstdint>
#include <vector>

#include "kernels/contact_kernel.hpp"

namespace dem::kernels {

constexpr uint32_t kBlockPairs = 2048;  // [pairs] candidates per block: ~100 kB of scratch, stays in L2
constexpr uint32_t kLanePad = 16;       // [entries] a stage may write this far past its count (full-vector stores)

// What the distance pass reads. pair_i[k], pair_j[k]: the k-th candidate of the half list.
struct PairInputs {
  const double *x, *y, *radius;  // n entries each
  const uint32_t *pair_i, *pair_j;
  uint32_t n;
  double *shear_x, *shear_y;  // with contact history: PairShear's, by list entry (a stage zeroes a parted pair's)
  // With contact history over the pruned inner list: the outer list entry of each candidate, which the stage writes
  // as ck and zeroes the shear of (the springs and eta_n stay by outer entry). Null: each candidate k is entry k.
  const uint32_t* entry = nullptr;
};

// What the force pass reads, by grain index; eta_n by list entry: normal_damping() of each listed pair with
// the grain-grain beta, kept by the pipeline from one list build (and contact law) to the next, for a
// kernel whose stages ask for it (PairStages::pair_damping); null otherwise.
struct ForceInputs {
  const double *vx, *vy, *omega, *radius, *mass;
  const double* eta_n;
  uint32_t n;  // grains (a stage reading a window of consecutive grains stays below it)
  double *shear_x, *shear_y;  // with contact history: by list entry (ContactBlock::ck), advanced by dt
  double dt;
};

// One block's dense contacts. The distance pass fills ci, cj (ck, the contact's list entry, when the stages
// use pair_damping), dx, dy, rsq (dx = x_i - x_j, rsq = dx^2 + dy^2, bitwise as the reference computes
// them, so contact onset is decided identically); the force pass fills fx, fy (force on i from j),
// ti = -r_i (n x F_t)_z and tj = -r_j (n x F_t)_z, and may overwrite dx, dy, rsq (with n_x, n_y, |x_i - x_j|).
// ri, rj: the two radii, written by a distance pass whose stages say carry_radii (it has loaded them anyway).
struct ContactBlock {
  uint32_t *ci, *cj, *ck;
  double *dx, *dy, *rsq;
  double *fx, *fy, *ti, *tj;
  double *ri, *rj;
};

// Zeroes the springs of the candidates k + l, l the set bits of `lanes`, at their outer entries in.entry[k + l]
// (a distance stage over the pruned inner list with contact history; a few lanes a vector, so one by one).
// Internal linkage: each ISA file keeps its own copy (one built with AVX-512 flags must not serve an AVX2 CPU).
namespace {
inline void zero_springs(const PairInputs& in, uint32_t k, uint32_t lanes) {
  for (; lanes != 0; lanes &= lanes - 1) {
    const uint32_t e = in.entry[k + static_cast<uint32_t>(__builtin_ctz(lanes))];
    in.shear_x[e] = 0.0;
    in.shear_y[e] = 0.0;
  }
}
}  // namespace

struct PairStages {
  // Writes every candidate k in [k0, k1) with rsq < (r_i + r_j)^2 densely to b, in k order; returns the count.
  uint32_t (*find_contacts)(const PairInputs& in, uint32_t k0, uint32_t k1, ContactBlock& b);
  // Computes the forces of contacts [0, nc) of b. Entries [nc, nc rounded up to kLanePad) hold a harmless
  // padding contact (the last contact's grain i with grain 0 at distance 1, so ci stays ascending), so a stage may
  // run full vectors over them.
  void (*contact_forces)(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc);
  // The force pass reads ForceInputs::eta_n at each contact's list entry ck (which the distance pass writes).
  bool pair_damping = false;
  // The distance pass writes ContactBlock::ri, rj and the force pass reads them there (padding: radius 0.5).
  bool carry_radii = false;
  // Run both passes over the inner list of inner_list.hpp (pruned from the outer list every few steps) instead of
  // the whole outer list: bitwise the same contacts, forces, springs and log. With contact history the distance
  // stage must follow PairInputs::entry (the prune zeroes the springs of the entries it leaves out).
  bool prune = false;
  // Optional: both passes in one (distance, mask, force in registers), used in place of the two above for the
  // block's candidates; writes ci, cj, fx, fy, ti, tj of each touching one densely in k order, returns the count.
  // find_contacts is still given (the prune runs it). Worth it over the inner list, where most lanes touch.
  uint32_t (*find_and_force)(const PairInputs& in, const ForceInputs& fin, const ContactParams& cp, uint32_t k0,
                             uint32_t k1, ContactBlock& b) = nullptr;
};

// The ContactKernelFn contract (see contact_kernel.hpp): up to `threads` OpenMP threads, scratch.pipeline() for memory.
// shear: the spring law's PairState as the entry function converts it (stages for the law with history find it
// in PairInputs and ForceInputs), or null.
void run_pair_pipeline(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                       std::vector<PairContact>* log, int threads, KernelScratch& scratch, const PairStages& stages,
                       const PairShear* shear = nullptr);

}  // namespace dem::kernels
