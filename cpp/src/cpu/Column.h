#pragma once
/// The CPU driver's arrays: std::vector with storage aligned to a cache line, so that a
/// loop's 512-bit loads and stores never straddle two lines (with malloc's 16-byte
/// alignment three in four did: the Verlet kick-drift on two threads measured 1.24x
/// faster than one thread unaligned, 1.55x aligned).
#include <cstddef>
#include <new>
#include <vector>

namespace forcechain {

inline constexpr std::size_t kCacheLine = 64;  ///< bytes

template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kCacheLine)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(kCacheLine)); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};

/// One array of the driver's state or scratch, shape (N,) or (P,) as documented where
/// it is declared.
template <class T>
using Column = std::vector<T, CacheLineAllocator<T>>;

}  // namespace forcechain
