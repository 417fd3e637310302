// The solve arena (HugeArenaScope, huge_alloc.h): blocks are carved one after the other, a block freed
// on top of the arena is reused by the next allocation (stack order), one freed below the top is not
// (its memory is released with the scope), and blocks outside a scope take the usual path.
#include <gtest/gtest.h>

#include <cstdint>

#include "designer/socp/huge_alloc.h"

using namespace scantwin::socp;

TEST(SocpHugeArena, BlockFreedOnTopIsReusedOthersAreNot) {
  HugePageAllocator<double> alloc;
  const HugeArenaScope scope(std::size_t{8} << 20);
  double* a = alloc.allocate(1000);  // 8,000 bytes: >= the arena's 4 KiB minimum
  double* b = alloc.allocate(2000);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Consecutive, 64-byte aligned carving: b starts right after a (8,000 bytes rounded up to 8,000).
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) - reinterpret_cast<std::uintptr_t>(a), 8000u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % 64, 0u);
  // b is on top: freed, its memory is the next block's.
  alloc.deallocate(b, 2000);
  double* c = alloc.allocate(1500);
  EXPECT_EQ(c, b);
  // a is below c: freeing it releases nothing now; the next block comes after c.
  alloc.deallocate(a, 1000);
  double* d = alloc.allocate(1000);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d), reinterpret_cast<std::uintptr_t>(c) + 12032u);  // 12,000 -> 64 x 188
  // Writes to the blocks stay in them (no overlap).
  for (int i = 0; i < 1500; ++i) c[i] = 1.0;
  for (int i = 0; i < 1000; ++i) d[i] = 2.0;
  EXPECT_EQ(c[1499], 1.0);
  alloc.deallocate(d, 1000);
  alloc.deallocate(c, 1500);
#else
  alloc.deallocate(b, 2000);
  alloc.deallocate(a, 1000);
#endif
}
