// Arrays of many megabytes (horizon planes, sky indices), backed by transparent huge pages
// where the kernel offers them on request (THP "madvise", Debian's default). First touching
// 100 MB in 4 KiB pages costs about 0.3 s of page faults on our VMs; in 2 MiB pages, a few ms.
#pragma once

#include <sys/mman.h>

#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

namespace terralux {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Memory for `bytes`, uninitialised: huge-page aligned and advised from kHugePage up.
inline void* allocateBig(std::size_t bytes) {
  if (bytes < kHugePage) return ::operator new(bytes);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
  madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP it stays in small pages
  return p;
}

// Frees what allocateBig(bytes) returned (the same `bytes`).
inline void freeBig(void* p, std::size_t bytes) noexcept {
  if (bytes < kHugePage)
    ::operator delete(p);
  else
    std::free(p);
}

struct BigDeleter {
  std::size_t bytes = 0;
  void operator()(void* p) const noexcept { freeBig(p, bytes); }
};

// n uninitialised values.
template <class T>
std::unique_ptr<T[], BigDeleter> makeBigArray(std::size_t n) {
  return {static_cast<T*>(allocateBig(n * sizeof(T))), BigDeleter{n * sizeof(T)}};
}

// An allocator over allocateBig whose resize() leaves trivial values uninitialised (the
// callers write every element).
template <class T>
struct BigAllocator {
  using value_type = T;
  BigAllocator() = default;
  template <class U>
  BigAllocator(const BigAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocateBig(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { freeBig(p, n * sizeof(T)); }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const BigAllocator<U>&) const noexcept { return true; }
};

template <class T>
using BigVector = std::vector<T, BigAllocator<T>>;

}  // namespace terralux
