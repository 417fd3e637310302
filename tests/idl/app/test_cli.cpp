// The exit-status mapping every executable's main shares (idl/app/cli.h).
#include <gtest/gtest.h>

#include <stdexcept>

#include "idl/app/cli.h"

using namespace scantwin;

namespace {

// exit_status() of what `body` throws, and what it printed on stderr.
template <class Body>
std::pair<int, std::string> mapped(Body body, cli::Escapes escapes = cli::Escapes::inputs) {
  testing::internal::CaptureStderr();
  const int rc = cli::guarded("proc", body, escapes);
  return {rc, testing::internal::GetCapturedStderr()};
}

}  // namespace

TEST(Cli, BadInputIsTwoWithOneLineAndTheRestIsOne) {
  EXPECT_EQ(mapped([] { return 3; }), std::make_pair(3, std::string()));
  EXPECT_EQ(mapped([]() -> int { throw io::DataError("f.csv", 4, "bad\nvalue"); }),
            std::make_pair(2, std::string("f.csv:4: bad value\n")));
  EXPECT_EQ(mapped([]() -> int { throw std::invalid_argument("--x: no"); }),
            std::make_pair(2, std::string("proc: --x: no\n")));
  EXPECT_EQ(mapped([]() -> int { throw std::runtime_error("disk"); }),
            std::make_pair(1, std::string("proc: error: disk\n")));
  EXPECT_EQ(mapped([]() -> int { throw std::bad_alloc(); }).first, 1);
  EXPECT_EQ(mapped([]() -> int { throw 7; }), std::make_pair(1, std::string("proc: error (unknown exception)\n")));
}

TEST(Cli, WhereInputsWereCheckedEverythingEscapingIsInternal) {
  EXPECT_EQ(mapped([]() -> int { throw std::invalid_argument("x"); }, cli::Escapes::internal),
            std::make_pair(1, std::string("proc: internal error: x\n")));
  EXPECT_EQ(mapped([]() -> int { throw io::DataError("f.csv", 1, "y"); }, cli::Escapes::internal).first, 1);
}

TEST(Cli, ParseStopsOnHelpWithZeroAndOnABadFlagWithTwo) {
  CLI::App app{"t"};
  cli::DdsFlags flags;
  cli::add_dds_flags(app, flags, "quiet");
  char a0[] = "t", domain[] = "--domain", seven[] = "7", quiet[] = "--quiet", bogus[] = "--bogus", help[] = "--help";
  char* ok[] = {a0, domain, seven, quiet};
  EXPECT_FALSE(cli::parse(app, 4, ok, "t"));
  EXPECT_EQ(flags.domain, 7);
  EXPECT_TRUE(flags.quiet);
  char* bad[] = {a0, bogus};
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli::parse(app, 2, bad, "t"), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "t: The following argument was not expected: --bogus (see t --help)\n");
  char* h[] = {a0, help};
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli::parse(app, 2, h, "t"), 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("--dds-profiles"), std::string::npos);
}
