// Owns: the declarations of each kernel implementation's entry point (one namespace per file).
// Not here: the table that orders them (registry.cpp).
#pragma once
#include "kernels/contact_kernel.hpp"

namespace dem::kernels {
namespace scalar {
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_history(ParticleArrays&, const NeighborList&, const ContactParams&, PairShear, std::vector<PairContact>*, int,
                     KernelScratch&);
}  // namespace scalar
namespace compact {
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_history(ParticleArrays&, const NeighborList&, const ContactParams&, PairShear, std::vector<PairContact>*, int,
                     KernelScratch&);
}  // namespace compact
namespace avx2 {
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_fast(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_pruned(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
}  // namespace avx2
namespace avx512 {
void compute(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_fast(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
void compute_pruned(ParticleArrays&, const NeighborList&, const ContactParams&, std::vector<PairContact>*, int, KernelScratch&);
}  // namespace avx512
}  // namespace dem::kernels
