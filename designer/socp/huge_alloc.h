// Allocator for the solver's large internal arrays: blocks of >= 512 KiB are mapped 2 MiB-aligned and
// advised for transparent huge pages (madvise(MADV_HUGEPAGE); the kernel's THP mode here is `madvise`),
// so their first touch costs one fault per 2 MiB instead of one per 4 KiB page. In this VM a 4 KiB
// first-touch fault costs ~6-30 us, which made a cold solve at N >= 10,000 ~2x slower than a warm one
// (bench/socp/RESULTS_socp.md). Elsewhere (no mmap / MADV_HUGEPAGE, or the advice is refused) it is a
// plain allocation. Memory is not zero-filled (a fresh mapping is, by the kernel; a reused one, see
// detail::HugeBlockCache, holds its previous contents): users write before they read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace scantwin::socp {

namespace detail {
// Mappings freed by HugePageAllocator, kept per thread for reuse by the next allocation of the same
// mapped size (the designer solves hundreds of subproblems of one shape: without it every solve would
// map, zero-fill and fault in fresh 2 MiB pages and unmap them again). At most kEntries mappings and
// kMaxBytes in all; larger or further ones are unmapped at once. Freed with the thread.
class HugeBlockCache {
 public:
  static constexpr int kEntries = 8;
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  ~HugeBlockCache() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    for (int i = 0; i < n_; ++i) munmap(p_[i], len_[i]);
#endif
  }
  void* take(std::size_t len) {
    for (int i = 0; i < n_; ++i)
      if (len_[i] == len) {
        void* p = p_[i];
        bytes_ -= len;
        --n_;
        p_[i] = p_[n_];
        len_[i] = len_[n_];
        return p;
      }
    return nullptr;
  }
  bool put(void* p, std::size_t len) {
    if (n_ == kEntries || bytes_ + len > kMaxBytes) return false;
    p_[n_] = p;
    len_[n_] = len;
    ++n_;
    bytes_ += len;
    return true;
  }
  static HugeBlockCache& instance() {
    thread_local HugeBlockCache cache;
    return cache;
  }

 private:
  void* p_[kEntries] = {};
  std::size_t len_[kEntries] = {};
  int n_ = 0;
  std::size_t bytes_ = 0;
};
}  // namespace detail

// Advises the whole 2 MiB pages inside [p, p + bytes) for transparent huge pages, for large buffers
// allocated elsewhere (e.g. an Eigen vector handed to the caller) before their first touch: a fresh
// mapping then faults in per 2 MiB, not per 4 KiB. Advice only (no effect on contents; a failure, or
// memory already touched, is harmless). No-op for buffers below 2 MiB or without MADV_HUGEPAGE.
inline void advise_huge_pages(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto b = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (b + kHuge - 1) & ~(kHuge - 1), hi = (b + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  static constexpr std::size_t kHuge = std::size_t{2} << 20;     // PMD size on x86-64 / arm64 (4 KiB base)
  static constexpr std::size_t kMinBytes = std::size_t{512} << 10;  // smaller blocks: plain malloc

  static std::size_t mapped_bytes(std::size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= kMinBytes) {
      const std::size_t len = mapped_bytes(bytes);
      if (void* cached = detail::HugeBlockCache::instance().take(len)) return static_cast<T*>(cached);
      // Over-map by 2 MiB, trim to a 2 MiB-aligned range of whole huge pages.
      void* raw = mmap(nullptr, len + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw != MAP_FAILED) {
        const auto base = reinterpret_cast<std::uintptr_t>(raw);
        const std::uintptr_t aligned = (base + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
        if (aligned > base) munmap(raw, aligned - base);
        const std::uintptr_t end = base + len + kHuge, aligned_end = aligned + len;
        if (end > aligned_end) munmap(reinterpret_cast<void*>(aligned_end), end - aligned_end);
        madvise(reinterpret_cast<void*>(aligned), len, MADV_HUGEPAGE);  // advice only: failure is harmless
        return reinterpret_cast<T*>(aligned);
      }
    }
#endif
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= kMinBytes) {
      const std::size_t len = mapped_bytes(bytes);
      if (!detail::HugeBlockCache::instance().put(p, len)) munmap(p, len);
      return;
    }
#endif
    std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept { return false; }
};

}  // namespace scantwin::socp
