// The six axes of the stage, in the order and with the names of
// shared/spec/data-formats.md (paper section 2.1).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace scantwin {

inline constexpr int kNumAxes = 6;

// x, y, z in m (sensor: count = 1 nm); tz, tx, ty in rad (count = 1 nrad).
enum class Axis : int { x = 0, y = 1, tz = 2, z = 3, tx = 4, ty = 5 };

inline constexpr std::array<std::string_view, kNumAxes> kAxisNames = {"x", "y", "tz",
                                                                     "z", "tx", "ty"};

inline std::optional<int> axis_index(std::string_view name) {
  for (int i = 0; i < kNumAxes; ++i)
    if (kAxisNames[i] == name) return i;
  return std::nullopt;
}

inline std::string axis_name(int index) { return std::string(kAxisNames.at(index)); }

}  // namespace scantwin
