// Owns: the prune pass of the inner pair list and its test for "pruned too long ago" (inner_list.hpp says why
// both are safe). Not here: intrinsics (the prune runs the kernel's own distance stage); no ISA flags on this file.
// The displacement scan runs every step (~3 % of it at baseline x86-64's two lanes), so it is multi-versioned as
// integrator.cpp's loops are (and, as there, not under clang); FMA contraction off: every version and CPU computes
// the same moves (the schedule does not change results anyway, inner_list.hpp).
#pragma GCC optimize("fp-contract=off")
#include "kernels/inner_list.hpp"

#include <algorithm>

#if defined(__clang__)
#define DEM_INNER_LIST_CLONES
#else
#define DEM_INNER_LIST_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif

namespace dem::kernels {
namespace {

// The largest squared move of a grain from (xp, yp) (NeighborList::moved_sq measures a move).
DEM_INNER_LIST_CLONES double max_moved_sq(const double* __restrict x, const double* __restrict y,
                                          const double* __restrict xp, const double* __restrict yp, std::size_t n) {
  double max_sq = 0.0;
#pragma omp simd reduction(max : max_sq)
  for (std::size_t i = 0; i < n; ++i) {
    const double d2 = NeighborList::moved_sq(x[i], y[i], xp[i], yp[i]);
    max_sq = d2 > max_sq ? d2 : max_sq;
  }
  return max_sq;
}

// Whether some grain moved more than gap/2 - slack since the prune.
bool moved_too_far(const InnerList& inner, const ParticleArrays& p) {
  constexpr double limit = 0.5 * kInnerGap - kPruneRoundingSlack;
  return max_moved_sq(p.x.data(), p.y.data(), inner.x_at_prune.data(), inner.y_at_prune.data(), p.size()) >
         limit * limit;
}

void prune(InnerList& inner, const ParticleArrays& p, const NeighborList& nl, const uint32_t* pair_i,
           const double* eta_n, uint32_t (*find)(const PairInputs&, uint32_t, uint32_t, ContactBlock&),
           ContactBlock block, const PairShear* shear) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  const uint32_t npairs = static_cast<uint32_t>(nl.neighbors.size());
  inner.reach.resize(n);
  for (uint32_t i = 0; i < n; ++i) inner.reach[i] = p.radius[i] + 0.5 * kInnerGap;
  inner.x_at_prune.assign(p.x.begin(), p.x.end());
  inner.y_at_prune.assign(p.y.begin(), p.y.end());
  inner.pair_i.clear();
  inner.pair_j.clear();
  inner.outer.clear();
  inner.eta.clear();
  const PairInputs in{p.x.data(), p.y.data(), inner.reach.data(), pair_i, nl.neighbors.data(), n,
                      shear ? shear->x : nullptr, shear ? shear->y : nullptr};
  for (uint32_t kb = 0; kb < npairs; kb += kBlockPairs) {
    const uint32_t nc = find(in, kb, std::min(kb + kBlockPairs, npairs), block);
    inner.pair_i.insert(inner.pair_i.end(), block.ci, block.ci + nc);
    inner.pair_j.insert(inner.pair_j.end(), block.cj, block.cj + nc);
    inner.outer.insert(inner.outer.end(), block.ck, block.ck + nc);
    if (eta_n)
      for (uint32_t c = 0; c < nc; ++c) inner.eta.push_back(eta_n[block.ck[c]]);
  }
  // rows: count each grain's entries, then prefix sums
  inner.offsets.assign(n + 1, 0);
  for (const uint32_t i : inner.pair_i) ++inner.offsets[i + 1];
  for (uint32_t i = 0; i < n; ++i) inner.offsets[i + 1] += inner.offsets[i];
  ++inner.prunes;
}

}  // namespace

void refresh_inner_list(InnerList& inner, const ParticleArrays& p, const NeighborList& nl, const uint32_t* pair_i,
                        const double* eta_n, const InnerList::Key& key,
                        uint32_t (*find)(const PairInputs&, uint32_t, uint32_t, ContactBlock&), ContactBlock block,
                        const PairShear* shear) {
  if (inner.key == key && !moved_too_far(inner, p)) return;
  prune(inner, p, nl, pair_i, eta_n, find, block, shear);
  inner.key = key;
}

}  // namespace dem::kernels
