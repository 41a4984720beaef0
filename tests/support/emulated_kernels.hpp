// Owns: the test-only kernels: a registered kernel's own source compiled over a portable emulation of its ISA
// (SIMDe), so the equivalence tests check its arithmetic on CPUs without that ISA. Not here: their sources.
#pragma once
#include <span>

#include "kernels/contact_kernel.hpp"

namespace dem::test {

// "avx512_emulated": kernels/avx512.cpp over SIMDe's AVX-512, when libsimde-dev was found at build time (empty
// otherwise). required_isa 0: it runs on any x86-64, slowly; it is never registered for runs.
std::span<const KernelInfo> emulated_kernels();

}  // namespace dem::test
