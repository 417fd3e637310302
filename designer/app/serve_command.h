// `designer serve`: the designer as a Fast DDS process. Node logic: designer/node/node_designer.h.
//
//   designer serve [--domain D] [--dds-profiles FILE] [--axis x]... [--config design.yaml]
//                  [--redesign-threshold R] [--max-designs N] [--quiet]
//
// Exit status: 0 stopped by SIGINT/SIGTERM, 2 bad flag or design.yaml (one line), 1 DDS setup
// failure (one line naming the call) or internal error.
#pragma once

namespace scantwin::designer {

// argv[0] is "serve" (or the program name). Built without DDS, prints one line and returns 2.
int run_designer_serve(int argc, char** argv);

}  // namespace scantwin::designer
