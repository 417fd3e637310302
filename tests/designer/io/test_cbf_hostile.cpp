// The CBF reader on issue 19's hostile inputs: declared sizes bounded before allocating; read once.
#include <gtest/gtest.h>

#include <string>

#include "designer/io/cbf.h"

using scantwin::socp::parse_cbf_text;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_cbf_text(text, "p.cbf");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(CbfHostile, HugeDeclaredDimensionsRefusedAtTheirLine) {
  // 90 bytes declaring 1e8 variables: 3 GB of vectors before the fix.
  EXPECT_EQ(error_of("VER\n3\nVAR\n100000000 1\nF 100000000\n"), "p.cbf:4: dimension 100000000 out of range [0, 1000000]");
  EXPECT_EQ(error_of("VER\n3\nVAR\n1 1\nF 1\nCON\n100000000 1\nL+ 100000000\n"),
            "p.cbf:7: dimension 100000000 out of range [0, 1000000]");
}

TEST(CbfHostile, TextParsedOnceFromMemory) {
  const auto p = parse_cbf_text("VER\n3\nVAR\n1 1\nF 1\nCON\n1 1\nL+ 1\nOBJACOORD\n1\n0 1\nACOORD\n1\n0 0 1\nBCOORD\n1\n0 -1\n", "p.cbf");
  EXPECT_EQ(p.problem.num_variables(), 1);
  EXPECT_EQ(p.problem.num_nonneg, 1);
  EXPECT_EQ(error_of(std::string("VER\n3\nV\0R\n", 10)), "p.cbf:3: NUL byte in the line (not a text file?)");
}
