// The in-process bus used by node-logic tests must mirror the QoS the nodes rely on.
#include <gtest/gtest.h>

#include "idl/memory_bus.h"

using namespace scantwin::net;

TEST(MemoryBus, DeliversEveryErrorChunkToEveryReaderInOrder) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus a(domain), b(domain), c(domain);
  auto w = a.create_error_writer();
  auto r1 = b.create_error_reader();
  auto r2 = c.create_error_reader();
  EXPECT_EQ(w->matched_readers(), 2);
  for (std::uint64_t s = 0; s < 100; ++s) {
    ErrorChunkMsg m;
    m.sequence_number = s;
    w->write(m);
  }
  for (auto* r : {r1.get(), r2.get()}) {
    ErrorChunkMsg m;
    for (std::uint64_t s = 0; s < 100; ++s) {
      ASSERT_TRUE(r->take(m));
      EXPECT_EQ(m.sequence_number, s);
    }
    EXPECT_FALSE(r->take(m));
  }
}

TEST(MemoryBus, LateReaderGetsOnlyLastFilterSetButNoOldErrors) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus a(domain), b(domain);
  auto fw = a.create_filter_writer();
  auto ew = a.create_error_writer();
  for (std::uint32_t id = 1; id <= 3; ++id) {
    FilterSetMsg f;
    f.design_id = id;
    fw->write(f);
  }
  ew->write(ErrorChunkMsg{});
  auto fr = b.create_filter_reader();
  auto er = b.create_error_reader();
  EXPECT_TRUE(b.wait(std::chrono::milliseconds(0)));  // the late sample woke the bus
  FilterSetMsg f;
  ASSERT_TRUE(fr->take(f));
  EXPECT_EQ(f.design_id, 3u);
  EXPECT_FALSE(fr->take(f));
  ErrorChunkMsg e;
  EXPECT_FALSE(er->take(e));  // VOLATILE
}

TEST(MemoryBus, WaitTimesOutWithoutDataAndWakeInterruptsIt) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus a(domain);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(a.wait(std::chrono::milliseconds(30)));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(25));
  a.wake();
  EXPECT_TRUE(a.wait(std::chrono::milliseconds(1000)));
}
