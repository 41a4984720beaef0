// Owns: the declarations of each kernel implementation's entry points (one namespace per file): a template on
// the contact law for a kernel that implements more than one, instantiated in its file for each law it has.
// Not here: the table that orders them and names each entry's law (registry.cpp).
#pragma once
#include "kernels/contact_kernel.hpp"

namespace dem::kernels {
namespace scalar {
template <ContactLaw kLaw>
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*, int,
             KernelScratch&);
}  // namespace scalar
namespace compact {
template <ContactLaw kLaw>
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*, int,
             KernelScratch&);
}  // namespace compact
namespace avx2 {  // the viscous law; compute_*_spring: avx*_fast's and avx*_pruned's spring law (k_t > 0)
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*, int,
             KernelScratch&);
void compute_fast(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*,
                  int, KernelScratch&);
void compute_fast_spring(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                         std::vector<PairContact>*, int, KernelScratch&);
void compute_pruned(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*,
                    int, KernelScratch&);
void compute_pruned_spring(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                           std::vector<PairContact>*, int, KernelScratch&);
}  // namespace avx2
namespace avx512 {  // the viscous law; compute_*_spring: avx*_fast's and avx*_pruned's spring law (k_t > 0)
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*, int,
             KernelScratch&);
void compute_fast(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*,
                  int, KernelScratch&);
void compute_fast_spring(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                         std::vector<PairContact>*, int, KernelScratch&);
void compute_pruned(ParticleArrays&, const NeighborList&, const ContactParams&, PairState, std::vector<PairContact>*,
                    int, KernelScratch&);
void compute_pruned_spring(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                           std::vector<PairContact>*, int, KernelScratch&);
}  // namespace avx512
}  // namespace dem::kernels
