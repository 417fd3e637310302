// StatusPublisher::report_rejections (idl/status_publisher.h): one samples_rejected warning per
// change of a reader's rejected count, with the count and the last reason.
#include <gtest/gtest.h>

#include "idl/memory_bus.h"
#include "idl/status_publisher.h"

using namespace scantwin::net;

namespace {

// A reader whose rejections the test sets (the Fast DDS reader counts real ones).
struct RejectingReader final : Reader<FilterSetMsg> {
  bool take(FilterSetMsg&) override { return false; }
  int matched_writers() const override { return 0; }
  int alive_writers() const override { return 0; }
  std::size_t lost_samples() const override { return 0; }
  std::size_t rejected_samples() const override { return rejected; }
  std::string last_rejection() const override { return last; }
  std::size_t rejected = 0;
  std::string last;
};

}  // namespace

TEST(StatusPublisher, ReportsRejectedSamplesOncePerChangeOfTheCount) {
  auto domain = std::make_shared<MemoryDomain>();
  MemoryBus bus(domain), peer(domain);
  auto status = peer.reader(topics::status);
  StatusPublisher pub(bus, "twin", false);
  RejectingReader r;
  auto events = [&] {
    std::vector<std::string> out;
    StatusMsg s;
    while (status->take(s))
      if (s.event == StatusEvent::samples_rejected) out.push_back(s.text);
    return out;
  };
  pub.report_rejections(r);
  EXPECT_TRUE(events().empty());
  r.rejected = 2;
  r.last = "scantwin/filters: undecodable payload (12 bytes): shorter than its content";
  pub.report_rejections(r);
  pub.report_rejections(r);
  auto e = events();
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].find("2 received samples rejected"), std::string::npos) << e[0];
  EXPECT_NE(e[0].find(r.last), std::string::npos) << e[0];
  r.rejected = 3;
  pub.report_rejections(r);
  EXPECT_EQ(events().size(), 1u);
}
