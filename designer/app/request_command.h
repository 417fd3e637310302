// `designer request`: asks the running `designer serve` process(es) to design again now
// (topic scantwin/design_requests, idl/scantwin_msgs.idl), and waits for the answer on the status
// topic. Node logic in designer/node/design_request.h (testable on MemoryBus).
//
//   designer request [--domain D] [--dds-profiles FILE] [--axis x] [--omega RAD_S]
//                    [--reason TEXT] [--timeout S]
//
// Exit status: 0 a filter set was published for the request, 3 the designer answered that the
// design failed (its reason on stderr), 4 no designer matched or no answer within --timeout,
// 2 bad flag, 1 DDS setup failure or internal error.
#pragma once


namespace scantwin::designer {

// argv[0] is "request". Built without DDS, prints one line and returns 2.
int run_designer_request(int argc, char** argv);

}  // namespace scantwin::designer
