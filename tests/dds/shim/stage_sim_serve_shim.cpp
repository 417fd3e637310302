// Stand-in for `stage_sim` while stage_sim/main.cpp does not dispatch `serve` yet: exactly the
// dispatch line main.cpp gets (tests/dds/CMakeLists.txt picks the real program once it has it).
#include <cstdio>
#include <string>

#include "stage_sim/serve_command.h"

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "serve") return scantwin::stage_sim::run_stage_sim_serve(argc - 1, argv + 1);
  std::fprintf(stderr, "stage_sim (test shim): only 'serve' is available here\n");
  return 2;
}
