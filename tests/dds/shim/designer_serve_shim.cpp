// Stand-in for `designer` while designer/main.cpp does not dispatch `serve` yet (see
// stage_sim_serve_shim.cpp).
#include <cstdio>
#include <string>

#include "designer/serve_command.h"

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "serve") return scantwin::designer::run_designer_serve(argc - 1, argv + 1);
  std::fprintf(stderr, "designer (test shim): only 'serve' is available here\n");
  return 2;
}
