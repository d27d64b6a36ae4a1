#pragma once
/// \file version.hpp
/// mrfluid's version: keep equal to `project(mrfluid VERSION ...)` in CMakeLists.txt (a test in
/// tests/io checks it).

#include <string_view>

#define MRFLUID_VERSION_MAJOR 0
#define MRFLUID_VERSION_MINOR 1
#define MRFLUID_VERSION_PATCH 0
#define MRFLUID_VERSION "0.1.0"

namespace mrfluid {

/// The library version, "MAJOR.MINOR.PATCH".
inline constexpr std::string_view library_version{MRFLUID_VERSION};

}  // namespace mrfluid
