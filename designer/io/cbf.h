// Conic Benchmark Format (CBF v3) reader/writer for socp::Problem, and the `designer solve-cbf` command.
// Rows are `A x + b in K` with K in {L+, L-, L=, Q, QR}; variables may carry cones {F, L+, L-, L=, Q, QR}.
// Mapping: L= rows -> A x = b; L+/L-/Q rows -> G x + s = h; variable cones -> extra G rows. A rotated
// cone QR (2 x1 x2 >= ||x3..||^2, x1, x2 >= 0) becomes a Q cone of the same dimension on
// ((x1 + x2)/sqrt2, (x1 - x2)/sqrt2, x3..), an exact equivalent (the map is orthogonal).
// Integer variables (INT) and semidefinite or power cones (PSDVAR, PSDCON, FCOORD, HCOORD, DCOORD,
// POWCONES) are rejected: the error names the section and its line.
// OBJSENSE MAX negates c; solve_cbf_command reports the objective in the file's sense.
#pragma once

#include <iosfwd>
#include <string>

#include "designer/socp/problem.h"
#include "designer/socp/settings.h"

namespace scantwin::socp {

struct CbfProblem {
  Problem problem;           // minimization form
  bool maximize = false;     // file said OBJSENSE MAX (problem.c holds -c of the file)
  double objective_constant = 0.0;  // OBJBCOORD, in minimization form
};

// Throws std::runtime_error("FILE:LINE: problem") for a malformed or unreadable file.
// The file is read once, whole (io::read_input_file: a pipe works, a FIFO without writer or a device
// is refused, at most io::kMaxCbfBytes); declared dimensions are bounded (1e6) before allocating.
CbfProblem read_cbf_full(const std::string& path);
// The same on a file's text (`name` in messages).
CbfProblem parse_cbf_text(std::string text, const std::string& name);
Problem read_cbf(const std::string& path);
// Writes a minimization problem (OBJSENSE MIN, free variables, L= / L+ / Q rows). Throws runtime_error on I/O failure.
void write_cbf(const Problem& problem, const std::string& path);

// `designer solve-cbf FILE [--json] [--tol T] [--max-iterations N] [--verbose]` with the given settings
// (validated by the caller). Returns 0 solved, 2 bad file (one line on err), 3 not solved.
int solve_cbf_command(const std::string& path, bool json, const Settings& settings, std::ostream& out,
                      std::ostream& err);

}  // namespace scantwin::socp
