// Allocator for the solver's large internal arrays: blocks of >= 512 KiB are mapped 2 MiB-aligned and
// advised for transparent huge pages (madvise(MADV_HUGEPAGE); the kernel's THP mode here is `madvise`),
// so their first touch costs one fault per 2 MiB instead of one per 4 KiB page. In this VM a 4 KiB
// first-touch fault costs ~6-30 us, which makes a cold solve at N >= 10,000 ~2x slower than a warm one
// with 4 KiB pages (bench/socp/RESULTS_socp.md). Elsewhere (no mmap / MADV_HUGEPAGE, or the advice is refused) it is a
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

// The mapping of the current HugeArenaScope of this thread (see below), and the last one's, kept for
// the next scope.
struct ArenaState {
  char* base = nullptr;   // active arena (null: none)
  std::size_t len = 0;
  std::size_t used = 0;
  char* kept = nullptr;   // the last scope's mapping, for reuse
  std::size_t kept_len = 0;
  ~ArenaState() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (kept) munmap(kept, kept_len);
#endif
  }
  static ArenaState& instance() {
    thread_local ArenaState state;
    return state;
  }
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
  static constexpr std::size_t kArenaMinBytes = std::size_t{4} << 10;  // in a HugeArenaScope

  static std::size_t mapped_bytes(std::size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    detail::ArenaState& a = detail::ArenaState::instance();
    if (a.base && bytes >= kArenaMinBytes) {  // bump allocation in the scope's arena, 64-byte aligned
      const std::size_t step = (bytes + 63) / 64 * 64;
      if (a.used + step <= a.len) {
        T* p = reinterpret_cast<T*>(a.base + a.used);
        a.used += step;
        return p;
      }
    }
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
    detail::ArenaState& a = detail::ArenaState::instance();
    const char* c = reinterpret_cast<const char*>(p);
    if (a.base && c >= a.base && c < a.base + a.len) {  // freed with the arena, or now if on top
      const std::size_t step = (n * sizeof(T) + 63) / 64 * 64;
      if (c + step == a.base + a.used) a.used -= step;  // the last block carved: its memory is reused
      return;
    }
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

// While alive, HugePageAllocator's blocks of >= 4 KiB on this thread are carved one after the other
// from one huge-page mapping of reserve_bytes (virtual: only the pages touched are backed), so that the
// many arrays of one solve share whole 2 MiB pages instead of each rounding up to its own (at N = 10,000
// the arrays are 0.7-1.5 MB each: per-array mappings touched ~2.5x the memory used, and in this VM a
// first touch costs ~2 ms per MB). Freeing a block inside the arena releases it only if it is the last
// one carved (stack order: a scratch array freed before anything else was allocated after it, e.g.
// equilibrate's, is reused by the next allocation); otherwise its memory is released with the scope,
// so every block allocated in the scope must be freed before it ends (solver.cpp: the scope is the first
// member of InteriorPointSolver). Blocks that do not fit take the usual path. The mapping is kept for the
// next scope on the thread (reused if large enough: the designer's subproblems have one shape) when at
// most kKeepBytes of it were touched (like HugeBlockCache: a thread does not hold on to the memory of
// one large solve), and its contents are not cleared (users write before they read). Scopes do not
// nest (an inner one is inert).
class HugeArenaScope {
 public:
  static constexpr std::size_t kKeepBytes = std::size_t{64} << 20;
  explicit HugeArenaScope(std::size_t reserve_bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    detail::ArenaState& a = detail::ArenaState::instance();
    if (a.base) return;  // nested: inert
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    const std::size_t len = (reserve_bytes + kHuge - 1) / kHuge * kHuge;
    if (len == 0) return;
    if (a.kept && a.kept_len >= len) {
      a.base = a.kept;
      a.len = a.kept_len;
      a.kept = nullptr;
      a.kept_len = 0;
    } else {
      if (a.kept) munmap(a.kept, a.kept_len);
      a.kept = nullptr;
      a.kept_len = 0;
      void* raw = mmap(nullptr, len + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw == MAP_FAILED) return;  // no arena: the usual path
      const auto b = reinterpret_cast<std::uintptr_t>(raw);
      const std::uintptr_t aligned = (b + kHuge - 1) & ~(std::uintptr_t{kHuge} - 1);
      if (aligned > b) munmap(raw, aligned - b);
      const std::uintptr_t end = b + len + kHuge, aligned_end = aligned + len;
      if (end > aligned_end) munmap(reinterpret_cast<void*>(aligned_end), end - aligned_end);
      madvise(reinterpret_cast<void*>(aligned), len, MADV_HUGEPAGE);  // advice only
      a.base = reinterpret_cast<char*>(aligned);
      a.len = len;
    }
    a.used = 0;
    owner_ = true;
#else
    (void)reserve_bytes;
#endif
  }
  ~HugeArenaScope() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (!owner_) return;
    detail::ArenaState& a = detail::ArenaState::instance();
    if (a.used <= kKeepBytes) {
      a.kept = a.base;
      a.kept_len = a.len;
    } else {
      munmap(a.base, a.len);
    }
    a.base = nullptr;
    a.len = a.used = 0;
#endif
  }
  HugeArenaScope(const HugeArenaScope&) = delete;
  HugeArenaScope& operator=(const HugeArenaScope&) = delete;

 private:
  bool owner_ = false;
};

}  // namespace scantwin::socp
