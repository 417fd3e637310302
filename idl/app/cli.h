// The command-line prologue every executable shares: parsing with one error line, the DDS
// processes' flags, and one mapping from what reached main to the exit status:
//   0 success (and --help / --version), 2 bad flag or bad input (one line on stderr),
//   1 anything else (one line on stderr).
// No DDS here: the Fast DDS options built from the flags are idl/fastdds/dds_cli.h.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>

#include "twin/io/data_files.h"

namespace scantwin::cli {

// One line, no newlines inside.
inline std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// Parses argv into `app`. Returns the exit status when the process is done already: 0 after
// --help / --version (printed by CLI11), 2 after a bad flag ("PROCESS: problem (see PROCESS
// --help)" on stderr); nothing when it goes on.
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, const std::string& process) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", process.c_str(), one_line(e.what()).c_str(), process.c_str());
    return 2;
  }
}

// Where the exceptions that reach main come from.
enum class Escapes {
  inputs,    // unchecked input: io::DataError and std::invalid_argument are bad input (2)
  internal,  // every input was checked before: whatever escapes is an internal error (1)
};

// Prints the one line for the exception `e` and returns its exit status:
//   bad input: io::DataError -> its own "FILE:LINE: problem", std::invalid_argument (and so
//              stage_sim::ScenarioError) -> "PROCESS: what"; 2
//   std::bad_alloc -> "PROCESS: out of memory (...)"; 1
//   anything else -> "PROCESS: error: what" ("internal error" with Escapes::internal); 1
inline int exit_status(const std::string& process, const std::exception_ptr& e, Escapes escapes = Escapes::inputs) {
  const char* p = process.c_str();
  const bool inputs = escapes == Escapes::inputs;
  std::string what;
  try {
    std::rethrow_exception(e);
  } catch (const io::DataError& x) {
    if (inputs) {
      std::fprintf(stderr, "%s\n", one_line(x.what()).c_str());
      return 2;
    }
    what = x.what();
  } catch (const std::invalid_argument& x) {
    if (inputs) {
      std::fprintf(stderr, "%s: %s\n", p, one_line(x.what()).c_str());
      return 2;
    }
    what = x.what();
  } catch (const std::bad_alloc&) {  // e.g. a CBF file that declares 1e8 variables
    std::fprintf(stderr, "%s: out of memory (the problem is too large for this machine's memory)\n", p);
    return 1;
  } catch (const std::exception& x) {
    what = x.what();
  } catch (...) {
    std::fprintf(stderr, "%s: %s (unknown exception)\n", p, inputs ? "error" : "internal error");
    return 1;
  }
  std::fprintf(stderr, "%s: %s: %s\n", p, inputs ? "error" : "internal error", one_line(what).c_str());
  return 1;
}

// Runs `body` (returns the exit status); what it throws is mapped by exit_status().
template <class Body>
int guarded(const std::string& process, Body&& body, Escapes escapes = Escapes::inputs) {
  try {
    return body();
  } catch (...) {
    return exit_status(process, std::current_exception(), escapes);
  }
}

// The flags of every DDS process.
struct DdsFlags {
  int domain = 0;        // DDS domain id
  std::string profiles;  // Fast DDS XML profiles; empty: the shipped idl/scantwin_dds_profiles.xml
  bool quiet = false;
  // DDS-Security: exactly one of --security DIR (a PKI folder of `twin security init`) and the
  // explicit opt-out --insecure. role: the identity in DIR (empty: the process's own role).
  std::string security_dir;
  bool insecure = false;
  std::string role;
  unsigned long long run_id = 0;  // --run-id: the run every sample of this process belongs to
};

// Adds --domain, --dds-profiles, --security/--insecure (one is required), --role, --run-id, and
// --quiet (described by `quiet_help`) unless that is null.
inline void add_dds_flags(CLI::App& app, DdsFlags& flags, const char* quiet_help = nullptr) {
  app.add_option("--domain", flags.domain, "DDS domain id 0..232 (default 0)");
  app.add_option("--dds-profiles", flags.profiles,
                 "Fast DDS XML profiles (default: the shipped idl/scantwin_dds_profiles.xml)");
  CLI::Option_group* sec = app.add_option_group("DDS-Security", "exactly one of --security DIR and --insecure");
  sec->add_option("--security", flags.security_dir,
                  "DDS-Security on: the run's PKI folder (twin security init DIR): authentication, "
                  "access control and encryption of every topic");
  sec->add_flag("--insecure", flags.insecure, "DDS-Security off (explicit opt-out): any participant on the domain is heard");
  sec->require_option(1);
  app.add_option("--role", flags.role, "identity in the --security folder (default: this process's role)")
      ->check(CLI::IsMember({"stage_sim", "designer", "monitor", "request"}));
  app.add_option("--run-id", flags.run_id,
                 "the run this process belongs to: written into every sample; samples of other runs are "
                 "dropped and counted (default 0: no run)");
  if (quiet_help != nullptr) app.add_flag("--quiet", flags.quiet, quiet_help);
}

}  // namespace scantwin::cli
