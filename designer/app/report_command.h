// `designer report`: the HTML design report from data files and a filter.json (designer/report/report.h).
#pragma once

#include <iosfwd>

namespace scantwin::report {

// CLI: `report --plant P --controller C --errors E [--disturbance D] [--config design.yaml]
//        --filter filter.json [--axis x] [--measured errors_with_filter.csv] [--title T] --out report.html`
// argv[0] is the subcommand name ("report"). Exit 0 written, 2 bad flag/file (one line on stderr
// naming the file and line, no output written), 1 internal error. Output/error streams injectable.
int run_report_command(int argc, char** argv);
int run_report_command(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace scantwin::report
