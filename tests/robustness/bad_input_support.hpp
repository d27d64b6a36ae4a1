#pragma once
// A table of bad inputs: each row builds something with one bad value and states the parameter,
// the value and the valid range the InvalidArgument must name (issue 8, "Bad input").
#include <doctest/doctest.h>

#include <mrfluid/core/error.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mrfluid::test {

struct BadInput {
  std::string case_name;           ///< what is fed (for the failure message)
  std::function<void()> make;      ///< builds the object / calls the setter with the bad value
  std::string parameter;           ///< InvalidArgument::parameter() must contain this
  std::string value;               ///< the message must contain "= <value>"
  std::string range;               ///< ...and this text of the valid range
};

/// Runs every row: an InvalidArgument is thrown, and its message names the parameter, the value
/// and the range. Returns the number of rows checked.
inline std::size_t check_bad_inputs(const std::vector<BadInput>& table) {
  for (const BadInput& row : table) {
    CAPTURE(row.case_name);
    bool thrown = false;
    try {
      row.make();
    } catch (const InvalidArgument& e) {
      thrown = true;
      const std::string what = e.what();
      CAPTURE(what);
      CHECK(e.parameter().find(row.parameter) != std::string::npos);
      CHECK(what.find("= " + row.value) != std::string::npos);
      CHECK(what.find(row.range) != std::string::npos);
    }
    CHECK_MESSAGE(thrown, "no InvalidArgument for " << row.case_name);
  }
  return table.size();
}

}  // namespace mrfluid::test
