#pragma once
/// \file manifest.hpp
/// A JSON run manifest: what a run was, so that its output can be traced and repeated
/// (docs/output_formats.md). Written by hand (no JSON library needed):
///
///   {
///     "format": "mrfluid run manifest",
///     "format_version": 1,
///     "library": "mrfluid",
///     "library_version": "0.1.0",
///     "source_revision": "3f2c1e0",        // given by the caller; null if not given
///     "seed": 1,                           // null if not given
///     "parameters": { "polarization_T": 0.3, "duration_s": 0.01, ... }   // in insertion order
///   }
///
/// Parameter values: booleans, integers, finite numbers (shortest round-trip decimals; a
/// non-finite number is written null, JSON has no NaN), strings (escaped per RFC 8259: quote,
/// backslash and control characters; other bytes, UTF-8 included, as they are) and lists of
/// numbers. Keys are unique (InvalidArgument for a repeated one) and written in insertion order.

#include "mrfluid/core/error.hpp"
#include "mrfluid/core/types.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/number_format.hpp"
#include "mrfluid/io/version.hpp"

#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace mrfluid::io {

/// `text` as a JSON string literal, quotes included (RFC 8259 §7).
[[nodiscard]] inline std::string json_quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          constexpr char hex[] = "0123456789abcdef";
          out += "\\u00";
          out += hex[(static_cast<unsigned char>(c) >> 4) & 0xF];
          out += hex[static_cast<unsigned char>(c) & 0xF];
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

namespace detail {
inline void append_json_number(std::string& out, double value) {
  if (std::isfinite(value)) {
    append_number(out, value);
  } else {
    out += "null";
  }
}
}  // namespace detail

class RunManifest {
 public:
  using Value = std::variant<bool, std::int64_t, std::uint64_t, double, std::string, std::vector<double>>;

  /// Adds parameter `key` = `value` (bool, integer, floating point, string, Vec3 or a vector of
  /// numbers). Returns *this for chaining.
  template <class T>
  RunManifest& set(std::string key, const T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      return add(std::move(key), Value{value});
    } else if constexpr (std::signed_integral<T>) {
      return add(std::move(key), Value{static_cast<std::int64_t>(value)});
    } else if constexpr (std::unsigned_integral<T>) {
      return add(std::move(key), Value{static_cast<std::uint64_t>(value)});
    } else if constexpr (std::floating_point<T>) {
      return add(std::move(key), Value{static_cast<double>(value)});
    } else if constexpr (std::is_convertible_v<const T&, std::string_view>) {
      return add(std::move(key), Value{std::string(std::string_view(value))});
    } else if constexpr (std::is_same_v<T, Vec3>) {
      return add(std::move(key), Value{std::vector<double>{value.x(), value.y(), value.z()}});
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      return add(std::move(key), Value{value});
    } else {
      static_assert(sizeof(T) == 0,
                    "RunManifest::set: the value must be a bool, an integer, a floating-point "
                    "number, a string, a Vec3 or a std::vector<double>");
    }
  }

  RunManifest& seed(std::uint64_t value) noexcept {
    seed_ = value;
    return *this;
  }
  /// The source revision (e.g. `git describe --always --dirty`), given by the caller.
  RunManifest& source_revision(std::string revision) {
    source_revision_ = std::move(revision);
    return *this;
  }

  [[nodiscard]] const std::vector<std::pair<std::string, Value>>& parameters() const noexcept {
    return parameters_;
  }

  /// The manifest as JSON text (two-space indentation, a final line break).
  [[nodiscard]] std::string to_json() const {
    std::string s = "{\n";
    s += "  \"format\": \"mrfluid run manifest\",\n";
    s += "  \"format_version\": 1,\n";
    s += "  \"library\": \"mrfluid\",\n";
    s += "  \"library_version\": " + json_quote(library_version) + ",\n";
    s += "  \"source_revision\": " + (source_revision_ ? json_quote(*source_revision_) : std::string("null")) + ",\n";
    s += "  \"seed\": ";
    if (seed_) {
      append_number(s, *seed_);
    } else {
      s += "null";
    }
    s += ",\n  \"parameters\": {";
    for (std::size_t k = 0; k < parameters_.size(); ++k) {
      s += k == 0 ? "\n    " : ",\n    ";
      s += json_quote(parameters_[k].first);
      s += ": ";
      append_value(s, parameters_[k].second);
    }
    s += parameters_.empty() ? "}\n}\n" : "\n  }\n}\n";
    return s;
  }

  /// Writes the manifest to `path` atomically (FileError naming the path if it cannot).
  void write(const std::filesystem::path& path) const { write_file_atomically(path, to_json()); }

 private:
  RunManifest& add(std::string key, Value value) {
    if (key.empty()) throw InvalidArgument("RunManifest key", "''", "a non-empty parameter name");
    for (const auto& [existing, v] : parameters_) {
      if (existing == key) {
        throw InvalidArgument("RunManifest key", "'" + key + "'", "a parameter name not already set");
      }
    }
    parameters_.emplace_back(std::move(key), std::move(value));
    return *this;
  }
  static void append_value(std::string& s, const Value& value) {
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool>) {
            s += v ? "true" : "false";
          } else if constexpr (std::is_same_v<T, double>) {
            detail::append_json_number(s, v);
          } else if constexpr (std::is_integral_v<T>) {
            append_number(s, v);
          } else if constexpr (std::is_same_v<T, std::string>) {
            s += json_quote(v);
          } else {
            s += '[';
            for (std::size_t k = 0; k < v.size(); ++k) {
              if (k > 0) s += ", ";
              detail::append_json_number(s, v[k]);
            }
            s += ']';
          }
        },
        value);
  }

  std::vector<std::pair<std::string, Value>> parameters_;
  std::optional<std::uint64_t> seed_;
  std::optional<std::string> source_revision_;
};

}  // namespace mrfluid::io
