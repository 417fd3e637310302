// `designer request`: asks the running `designer serve` process(es) to design again now
// (topic scantwin/design_requests, idl/scantwin_msgs.idl), and waits for the answer on the status
// topic. Node logic in request_design() (idl/bus.h only, testable on MemoryBus).
//
//   designer request [--domain D] [--dds-profiles FILE] [--axis x] [--omega RAD_S]
//                    [--reason TEXT] [--timeout S]
//
// Exit status: 0 a filter set was published for the request, 3 the designer answered that the
// design failed (its reason on stderr), 4 no designer matched or no answer within --timeout,
// 2 bad flag, 1 DDS setup failure or internal error.
#pragma once

#include <chrono>
#include <string>

#include "idl/bus.h"

namespace scantwin::designer {

struct RequestOutcome {
  enum class Kind { published, failed, no_designer, no_answer } kind = Kind::no_answer;
  std::uint32_t design_id = 0;  // published
  std::string text;             // the designer's status line, or why there is none
};

// Waits up to `timeout` for a designer to match the request topic, publishes `request`, and waits
// (within the same total timeout) for a design_published / design_failed status that names
// "request <request_id> from '<requester>'".
RequestOutcome request_design(net::Bus& bus, const net::DesignRequestMsg& request, std::chrono::milliseconds timeout);

// argv[0] is "request". Built without DDS, prints one line and returns 2.
int run_designer_request(int argc, char** argv);

}  // namespace scantwin::designer
