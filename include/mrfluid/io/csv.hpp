#pragma once
/// \file csv.hpp
/// A time-series writer: comma-separated values, one header line of column names, then one row
/// of numbers per call (shortest round-trip decimals, "nan" for an undefined value; see
/// number_format.hpp). Each row is flushed when written, so a crash loses at most the row being
/// written. In append mode (resuming a run) the existing header must match the columns, and a
/// partial last line left by a crash is cut off first.

#include "mrfluid/core/error.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/number_format.hpp"

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrfluid::io {

class CsvWriter {
 public:
  enum class Mode : std::uint8_t {
    truncate,  ///< start a new file (replacing any old one) with the header
    append     ///< continue an existing file whose header matches (or start one if absent)
  };

  /// Opens `path` and writes the header if needed. Column names must be non-empty, unique and
  /// free of commas, quotes and line breaks (InvalidArgument); a file that cannot be opened or
  /// whose header differs in append mode is a FileError naming the path.
  CsvWriter(std::filesystem::path path, std::vector<std::string> columns, Mode mode = Mode::truncate)
      : path_(std::move(path)), columns_(std::move(columns)) {
    validate_columns();
    const std::string header = header_line();
    bool need_header = true;
    if (mode == Mode::append) need_header = !prepare_append(header);
    out_.open(path_, mode == Mode::append ? std::ios::out | std::ios::app
                                          : std::ios::out | std::ios::trunc);
    if (!out_.is_open()) throw FileError(path_, "cannot open the CSV file for writing", detail::errno_text(errno));
    if (need_header) write_line(header);
  }

  /// Writes one row; values.size() must equal the number of columns.
  void write_row(std::span<const double> values) {
    if (values.size() != columns_.size()) {
      throw InvalidArgument("CsvWriter::write_row values.size()", std::to_string(values.size()),
                            "the number of columns, " + std::to_string(columns_.size()) + " (" +
                                path_.string() + ")");
    }
    std::string line;
    line.reserve(values.size() * 24);
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (k > 0) line += ',';
      append_number(line, values[k]);
    }
    write_line(line);
    ++rows_;
  }
  void write_row(std::initializer_list<double> values) {
    write_row(std::span<const double>(values.begin(), values.size()));
  }

  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// Rows written by this writer (not counting rows already in an appended file).
  [[nodiscard]] std::uint64_t rows_written() const noexcept { return rows_; }

 private:
  void validate_columns() const {
    if (columns_.empty()) throw InvalidArgument("CsvWriter columns", "(none)", "at least one column name");
    std::set<std::string_view> seen;
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      const std::string& c = columns_[k];
      const std::string who = "CsvWriter columns[" + std::to_string(k) + "]";
      if (c.empty() || c.find_first_of(",\"\r\n") != std::string::npos) {
        throw InvalidArgument(who, "'" + c + "'", "a non-empty name without commas, quotes or line breaks");
      }
      if (!seen.insert(c).second) throw InvalidArgument(who, "'" + c + "'", "a name not used by another column");
    }
  }
  [[nodiscard]] std::string header_line() const {
    std::string line;
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (k > 0) line += ',';
      line += columns_[k];
    }
    return line;
  }
  /// For append mode: true when the file exists with the right header (a partial last line cut
  /// off), false when there is no file or it is empty.
  bool prepare_append(const std::string& header) {
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec) || std::filesystem::file_size(path_, ec) == 0) return false;
    std::string content;
    {
      std::ifstream in(path_, std::ios::binary);
      if (!in) throw FileError(path_, "cannot read the CSV file to append to", detail::errno_text(errno));
      content.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const std::size_t first_break = content.find('\n');
    const std::string found = content.substr(0, first_break);
    if (found != header) {
      throw FileError(path_, "cannot append to a CSV file with other columns",
                      "found '" + found + "', expected '" + header + "'");
    }
    if (content.back() != '\n') {
      // A crash left a partial row (or a header without its line break): cut back to the last
      // complete line, or keep just the header.
      const std::size_t last_break = content.rfind('\n');
      const std::uintmax_t keep = last_break == std::string::npos ? 0 : last_break + 1;
      std::filesystem::resize_file(path_, keep, ec);
      if (ec) throw FileError(path_, "cannot cut a partial last line from the CSV file", ec.message());
      return keep > 0;
    }
    return true;
  }
  void write_line(const std::string& line) {
    out_ << line << '\n';
    out_.flush();
    if (!out_) throw FileError(path_, "cannot write to the CSV file", detail::errno_text(errno));
  }

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
  std::uint64_t rows_ = 0;
};

}  // namespace mrfluid::io
