#pragma once
/// \file number_format.hpp
/// Numbers as text for io/: the shortest decimal form that reads back to the same double
/// (std::to_chars), independent of the locale. Non-finite values are written "nan", "inf" and
/// "-inf" (what Python's float() and numpy read); JSON, which has no such numbers, writes null
/// instead (manifest.hpp).

#include <array>
#include <charconv>
#include <concepts>
#include <cstdint>
#include <string>
#include <system_error>

namespace mrfluid::io {

/// Appends the shortest round-trip decimal form of `value` to `out`.
inline void append_number(std::string& out, double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

/// Appends the decimal form of an integer to `out`.
template <std::integral Integer>
  requires(!std::same_as<Integer, bool>)
void append_number(std::string& out, Integer value) {
  std::array<char, 24> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

/// The shortest round-trip decimal form of `value`.
[[nodiscard]] inline std::string format_number(double value) {
  std::string s;
  append_number(s, value);
  return s;
}

}  // namespace mrfluid::io
