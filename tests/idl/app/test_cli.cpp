// The exit-status mapping every executable's main shares (idl/app/cli.h).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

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
  char a0[] = "t", domain[] = "--domain", seven[] = "7", quiet[] = "--quiet", bogus[] = "--bogus", help[] = "--help",
       insecure[] = "--insecure";
  char* ok[] = {a0, domain, seven, quiet, insecure};
  EXPECT_FALSE(cli::parse(app, 5, ok, "t"));
  EXPECT_EQ(flags.domain, 7);
  EXPECT_TRUE(flags.quiet);
  char* bad[] = {a0, insecure, bogus};
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli::parse(app, 3, bad, "t"), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "t: The following argument was not expected: --bogus (see t --help)\n");
  char* h[] = {a0, help};
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli::parse(app, 2, h, "t"), 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("--dds-profiles"), std::string::npos);
}

// DDS-Security is on unless the caller opts out by name: exactly one of --security DIR and --insecure.
TEST(Cli, EveryDdsProcessNeedsSecurityOrTheNamedOptOut) {
  auto parse = [](std::vector<std::string> args, cli::DdsFlags& flags) {
    CLI::App app{"t"};
    cli::add_dds_flags(app, flags);
    std::vector<char*> argv;
    args.insert(args.begin(), "t");
    for (auto& a : args) argv.push_back(a.data());
    testing::internal::CaptureStderr();
    const auto rc = cli::parse(app, static_cast<int>(argv.size()), argv.data(), "t");
    const std::string err = testing::internal::GetCapturedStderr();
    return std::make_pair(rc, err);
  };
  cli::DdsFlags f1;
  auto [rc1, err1] = parse({"--domain", "3"}, f1);
  EXPECT_EQ(rc1, 2);
  EXPECT_NE(err1.find("--security"), std::string::npos) << err1;
  EXPECT_NE(err1.find("--insecure"), std::string::npos) << err1;
  cli::DdsFlags f2;
  EXPECT_EQ(parse({"--security", "pki", "--insecure"}, f2).first, 2);
  cli::DdsFlags f3;
  EXPECT_FALSE(parse({"--security", "pki", "--role", "monitor", "--run-id", "18446744073709551615"}, f3).first);
  EXPECT_EQ(f3.security_dir, "pki");
  EXPECT_EQ(f3.role, "monitor");
  EXPECT_EQ(f3.run_id, 18446744073709551615ull);
  cli::DdsFlags f4;
  EXPECT_EQ(parse({"--security", "pki", "--role", "attacker"}, f4).first, 2);
}
