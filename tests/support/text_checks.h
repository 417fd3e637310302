// Test helpers: a text contains (or lacks) each of several substrings; a failure names it.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace scantwin::test {

inline void expect_contains(const std::string& text, std::initializer_list<const char*> needles) {
  for (const char* n : needles) EXPECT_NE(text.find(n), std::string::npos) << "missing: " << n;
}

inline void expect_lacks(const std::string& text, std::initializer_list<const char*> needles) {
  for (const char* n : needles) EXPECT_EQ(text.find(n), std::string::npos) << "present: " << n;
}

}  // namespace scantwin::test
