// Owns: the pruned inner pair list of the fast tier's pruned traversal (GROMACS' dynamic pruning): the entries of
// the outer (skin) neighbour list whose surfaces were within kInnerGap at the last prune, and when to prune again.
// Not here: the outer list and its rebuild rule (src/engine/cell_list.*), the stages, blocks, threads (pair_pipeline).
//
// No contact is missed: an entry left out had |x_i - x_j| >= r_i + r_j + gap at the prune, and each grain has moved
// at most m since (m: the largest displacement since the prune over all grains), so now |x_i - x_j| >= r_i + r_j +
// gap - 2m > r_i + r_j while m < gap/2: it does not touch. refresh_inner_list prunes again before m reaches
// gap/2 - kPruneRoundingSlack, and whenever the outer list, the grain count or the law (eta_n) changed.
// Results do not depend on it: the inner list is a subsequence of the outer one, in its order, holding every
// touching entry, and the distance pass keeps exactly the touching ones (the same test on the same bits). So the
// force pass sees the same contacts in the same order: forces, sums and the log are bitwise those of the outer
// traversal at every thread count (the pipeline cuts the threads' rows by the outer list), whatever the prune
// schedule. Hence a resumed run needs none of it in the checkpoint: a fresh scratch prunes at its first call.
// With contact history the springs stay by outer entry (PairInputs::entry), so the same holds for them: the prune
// zeroes those it leaves out, which the outer traversal would zero too (they do not touch).
#pragma once
#include <cstdint>
#include <vector>

#include "core/aligned.hpp"
#include "kernels/pair_pipeline.hpp"

namespace dem::kernels {

// [d] surface gap kept by a prune. Smaller: fewer entries per step, more prunes. On the flowing D = 14 silo
// (docs/PERFORMANCE.md, 2026-12-24) 0.01, 0.02 and 0.05 timed alike; 0.05 prunes least (every ~30 steps).
constexpr double kInnerGap = 0.05;
// [d] margin for rounding in the prune's and the displacement's tests: far above their errors (a few ulp of
// coordinates below 1e4 d, < 1e-11 d), far below the gap.
constexpr double kPruneRoundingSlack = 1e-9;

struct InnerList {
  // What the entries were pruned from: the outer list (its entries' address and count, its build number), the
  // grain count and the law the kept eta_n belong to.
  struct Key {
    const uint32_t* list = nullptr;
    std::size_t pairs = 0;
    int64_t build = -1;
    std::size_t grains = 0;
    double k_n = 0.0, beta = 0.0;
    const double* shear = nullptr;  // the springs (by outer entry) the prune zeroed outside the inner list, or null
    bool operator==(const Key&) const = default;
  };
  Key key;
  AlignedVector<double> x_at_prune, y_at_prune;  // by grain
  AlignedVector<double> reach;                   // r + kInnerGap / 2 by grain: the prune's "radius"
  std::vector<uint32_t> offsets;                 // CSR rows: entries of grain i are [offsets[i], offsets[i+1])
  AlignedVector<uint32_t> pair_i, pair_j;        // the kept entries, in outer-list order
  AlignedVector<uint32_t> outer;                 // the outer list entry of each kept one
  AlignedVector<double> eta;                     // the outer eta_n of each kept entry (empty without pair damping)
  int64_t prunes = 0;                            // prunes so far (benchmarks report it)
};

// Prunes `inner` again from the outer list (nl, its rows pair_i, eta_n by outer entry or null) when its key is not
// `key` or a grain moved more than gap/2 - slack since its last prune. find: the kernel's distance stage (run over
// the outer list with reach for radius, it keeps the entries within the gap); block: scratch for it. shear: with
// contact history, the springs by outer entry (key.shear), which find zeroes for every entry it leaves out: none of
// them touches before the next prune, so each stays zero as the outer traversal would keep it.
void refresh_inner_list(InnerList& inner, const ParticleArrays& p, const NeighborList& nl, const uint32_t* pair_i,
                        const double* eta_n, const InnerList::Key& key,
                        uint32_t (*find)(const PairInputs&, uint32_t, uint32_t, ContactBlock&), ContactBlock block,
                        const PairShear* shear = nullptr);

// How often the pipeline kept in `scratch` pruned its inner list (tests and benchmarks).
int64_t inner_list_prunes(KernelScratch& scratch);

}  // namespace dem::kernels
