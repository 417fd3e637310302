// The in-process bus used by node-logic tests must mirror the QoS the nodes rely on.
#include <gtest/gtest.h>

#include "idl/memory_bus.h"

using namespace scantwin::net;

TEST(MemoryBus, DeliversEveryErrorChunkToEveryReaderInOrder) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus a(domain), b(domain), c(domain);
  auto w = a.writer(topics::errors);
  auto r1 = b.reader(topics::errors);
  auto r2 = c.reader(topics::errors);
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
  auto fw = a.writer(topics::filters);
  auto ew = a.writer(topics::errors);
  for (std::uint32_t id = 1; id <= 3; ++id) {
    FilterSetMsg f;
    f.design_id = id;
    fw->write(f);
  }
  ew->write(ErrorChunkMsg{});
  auto fr = b.reader(topics::filters);
  auto er = b.reader(topics::errors);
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

// The bus is generic over topics: two topics of one type are two channels, each with the
// retention its descriptor names; one name carries one type.
TEST(MemoryBus, TopicsOfOneTypeAreSeparateChannels) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus a(domain), b(domain);
  constexpr Topic<FilterSetMsg> proposals{"test/proposals", "scantwin_latched", 2};
  auto official = a.writer(topics::filters);
  auto proposed = a.writer(proposals);
  for (std::uint32_t id = 1; id <= 3; ++id) {
    FilterSetMsg f;
    f.design_id = id;
    official->write(f);
    f.design_id = 10 + id;
    proposed->write(f);
  }
  auto r1 = b.reader(topics::filters);
  auto r2 = b.reader(proposals);
  FilterSetMsg f;
  ASSERT_TRUE(r1->take(f));
  EXPECT_EQ(f.design_id, 3u);
  EXPECT_FALSE(r1->take(f));
  ASSERT_TRUE(r2->take(f));
  EXPECT_EQ(f.design_id, 12u);
  ASSERT_TRUE(r2->take(f));
  EXPECT_EQ(f.design_id, 13u);
  EXPECT_FALSE(r2->take(f));
  EXPECT_EQ(official->matched_readers(), 1);
  EXPECT_EQ(r2->matched_writers(), 1);
  constexpr Topic<ErrorChunkMsg> clash{"test/proposals", "scantwin_errors", 0};
  EXPECT_THROW(b.reader(clash), std::invalid_argument);
}

TEST(MemoryBus, AWriterNamesTheParticipantsOfItsReadersSorted) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus twin(domain, "stage_sim"), monitor(domain, "monitor"), designer(domain, "designer"), anonymous(domain);
  auto w = twin.writer(topics::errors);
  EXPECT_TRUE(w->matched_reader_participants().empty());
  auto r1 = monitor.reader(topics::errors);
  auto r2 = designer.reader(topics::errors);
  auto r3 = anonymous.reader(topics::errors);
  auto other_topic = monitor.reader(topics::frf);  // not a reader of this writer
  EXPECT_EQ(w->matched_reader_participants(), (std::vector<std::string>{"", "designer", "monitor"}));
  r1.reset();
  EXPECT_EQ(w->matched_reader_participants(), (std::vector<std::string>{"", "designer"}));
}
