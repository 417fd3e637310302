// `stage_sim serve`: the twin as a Fast DDS process. Node logic: stage_sim/node/node_twin.h.
//
//   stage_sim serve --scenario FILE [--speed X|max] [--scans N] [--domain D]
//                   [--dds-profiles FILE] [--repeat-disturbance] [--gm-db DB] [--pm-deg DEG]
//                   [--chunk-samples N] [--quiet]
//
// Exit status: 0 done or stopped by SIGINT/SIGTERM, 2 bad flag or scenario file (one line),
// 1 DDS setup failure (one line naming the call) or internal error.
#pragma once

namespace scantwin::stage_sim {

// argv[0] is "serve" (or the program name); the rest are the flags above. Built without
// DDS (SCANTWIN_WITH_DDS=OFF), it prints one line saying so and returns 2.
int run_stage_sim_serve(int argc, char** argv);

}  // namespace scantwin::stage_sim
