// Number formatting for messages and reports, and the argument check of validate() functions: one
// implementation for every layer (header-only, no state).
#pragma once

#include <cstddef>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <string>

namespace scantwin {

// `v` with `significant` significant digits in printf's %g form: what std::ostream prints at
// precision(significant).
inline std::string format_g(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

// `v` in the printf conversion `format` (one double, e.g. "%.3f"); the result is cut at 95 characters.
inline std::string format_c(const char* format, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Time `t` (seconds since the epoch) in UTC in the strftime `format` (e.g. "%Y-%m-%d %H:%M UTC"); the
// caller reads the clock, so this stays a pure function.
inline std::string format_utc(std::time_t t, const char* format) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

// Throws std::invalid_argument("<context>: <what>") unless ok.
inline void require(bool ok, const std::string& context, const std::string& what) {
  if (!ok) throw std::invalid_argument(context + ": " + what);
}

// The name of an enumerator whose values are 0 .. N-1 in order, "?" for any other value, e.g.
//   return enum_name(outcome, {"feasible", "infeasible", "solver_failure"});
template <class Enum, std::size_t N>
const char* enum_name(Enum value, const char* const (&names)[N]) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "?";
}

}  // namespace scantwin
