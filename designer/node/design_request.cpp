#include "designer/node/design_request.h"

#include "designer/node/node_designer.h"

namespace scantwin::designer {

using Clock = std::chrono::steady_clock;

RequestOutcome request_design(net::Bus& bus, const net::DesignRequestMsg& request, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  auto status_in = bus.reader(net::topics::status);
  auto out = bus.writer(net::topics::design_requests);
  RequestOutcome r;
  while (out->matched_readers() < 1) {
    if (Clock::now() >= end) {
      r.kind = RequestOutcome::Kind::no_designer;
      r.text = "no designer subscribed to the design requests within the timeout (is `designer serve` running on this "
               "DDS domain?)";
      return r;
    }
    bus.wait(std::chrono::milliseconds(50));
  }
  out->write(request);
  const std::string tag = design_request_tag(request);
  net::StatusMsg s;
  for (;;) {
    while (status_in->take(s)) {
      if (s.text.find(tag) == std::string::npos) continue;
      if (s.event == net::StatusEvent::design_published) {
        r.kind = RequestOutcome::Kind::published;
        r.design_id = s.design_id;
        r.text = s.process + ": " + s.text;
        return r;
      }
      if (s.event == net::StatusEvent::design_failed) {
        r.kind = RequestOutcome::Kind::failed;
        r.text = s.process + ": " + s.text;
        return r;
      }
      // "queued" and other info lines: keep waiting.
    }
    if (Clock::now() >= end) {
      r.kind = RequestOutcome::Kind::no_answer;
      r.text = "the designer did not answer " + tag + " within the timeout";
      return r;
    }
    bus.wait(std::chrono::milliseconds(100));
  }
}

}  // namespace scantwin::designer
