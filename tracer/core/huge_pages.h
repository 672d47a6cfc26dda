// HugePageAllocator: std::allocator for big buffers (voxel lists, splat accumulators, pair
// lists) that asks the kernel for transparent huge pages (madvise(MADV_HUGEPAGE)). On this
// kind of VM a first-touch 4 KiB page fault costs more than the work done on the page; 2 MiB
// pages cut the faults 512-fold. Small requests fall back to operator new.
#pragma once
#include <sys/mman.h>

#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace octgi {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// At least `bytes` of 2 MiB-aligned memory marked for huge pages, freed with std::free.
inline void* allocate_huge(std::size_t bytes) {
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
  madvise(p, rounded, MADV_HUGEPAGE);
  return p;
}

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  // Small requests honour over-aligned types (64-byte triangle packets) like std::allocator.
  static constexpr bool kOverAligned = alignof(T) > __STDCPP_DEFAULT_NEW_ALIGNMENT__;
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= kHugePage) return static_cast<T*>(allocate_huge(bytes));
    if constexpr (kOverAligned) return static_cast<T*>(::operator new(bytes, std::align_val_t{alignof(T)}));
    else return static_cast<T*>(::operator new(bytes));
  }
  void deallocate(T* p, std::size_t n) {
    if (n * sizeof(T) >= kHugePage) std::free(p);
    else if constexpr (kOverAligned) ::operator delete(p, std::align_val_t{alignof(T)});
    else ::operator delete(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
};

template <class T>
using big_vector = std::vector<T, HugePageAllocator<T>>;

// HugePageAllocator whose resize default-initializes (leaves trivial types unwritten), for
// scratch buffers that are written in full right after by a parallel pass. On this kind of VM
// the first touch of fresh memory costs about 1.4 ms per MiB on one thread (the host backs the
// page then), 0.9 on two: a serial zero fill of a 21 MiB photon batch took 45 ms, more than the
// sort that followed it.
template <class T>
struct UninitializedHugePageAllocator : HugePageAllocator<T> {
  template <class U>
  struct rebind {
    using other = UninitializedHugePageAllocator<U>;
  };
  UninitializedHugePageAllocator() = default;
  template <class U>
  UninitializedHugePageAllocator(const UninitializedHugePageAllocator<U>&) {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using scratch_vector = std::vector<T, UninitializedHugePageAllocator<T>>;

}  // namespace octgi
