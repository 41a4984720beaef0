// Owns: a 64-byte-aligned allocator so SoA arrays start on cache-line / AVX-512 boundaries.
// Not here: the arrays themselves (particles.hpp).
#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace dem {

constexpr std::size_t kArrayAlignment = 64;  // [bytes] one cache line = one AVX-512 register

template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kArrayAlignment)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(kArrayAlignment)); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace dem
