// Test helpers for readers that reject bad input with one line: the message of the error a
// call throws, and a table of (input, expected message) cases.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace scantwin::test {

// what() of the E that fn() throws; `none` when it throws nothing.
template <class E, class F>
std::string what_of(F&& fn, const std::string& none = "") {
  try {
    std::forward<F>(fn)();
  } catch (const E& e) {
    return e.what();
  }
  return none;
}

struct BadInput {
  std::string input;
  std::string error;  // the whole expected message
};

// error_of(input) == error for every case; a failure names the input.
template <class ErrorOf>
void expect_errors(ErrorOf&& error_of, const std::vector<BadInput>& cases) {
  for (const auto& c : cases) EXPECT_EQ(error_of(c.input), c.error) << "input:\n" << c.input;
}

}  // namespace scantwin::test
