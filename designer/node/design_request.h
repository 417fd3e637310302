// Asking running designer nodes to design again now: publish a DesignRequest, wait for the answer on
// the status topic (the client side of `designer request`).
#pragma once

#include <chrono>
#include <cstdint>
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

}  // namespace scantwin::designer
