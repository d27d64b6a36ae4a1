#pragma once
/// \file files.hpp
/// Files for io/: the FileError that names the path, output folders checked up front, atomic
/// writes (temporary file in the same folder, flushed to disk, then renamed over the target, so
/// a reader or a crash sees either the old file or the new one, never half of one), and frame
/// file names. io/ writes only the files it is asked to and prints nothing.

#include "mrfluid/core/error.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

namespace mrfluid::io {

/// A file or folder that cannot be created, written or read, naming the path.
class FileError : public Error {
 public:
  FileError(const std::filesystem::path& path, std::string_view what, std::string_view reason = {})
      : Error(std::string(what) + ": '" + path.string() + "'" +
              (reason.empty() ? std::string() : " (" + std::string(reason) + ")")),
        path_(path) {}
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

namespace detail {
inline std::string errno_text(int code) { return std::generic_category().message(code); }
inline std::filesystem::path folder_of(const std::filesystem::path& file) {
  return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}
}  // namespace detail

/// Writes one file atomically: bytes go to a temporary file beside `target` (same folder, so the
/// rename cannot cross file systems); commit() flushes it to disk and renames it over `target`.
/// Destroyed without commit() (an exception, an early return), it removes the temporary file
/// and leaves `target` as it was.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target) : target_(std::move(target)) {
    const std::filesystem::path folder = detail::folder_of(target_);
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) {
      throw FileError(target_, "cannot write the file", "its folder does not exist or is not a folder");
    }
#if defined(__unix__) || defined(__APPLE__)
    std::string name = target_.string() + ".tmp.XXXXXX";
    fd_ = ::mkstemp(name.data());
    if (fd_ < 0) throw FileError(target_, "cannot create a temporary file beside", detail::errno_text(errno));
    temporary_ = name;
#else
    temporary_ = target_.string() + ".tmp";
    file_ = std::fopen(temporary_.string().c_str(), "wb");
    if (file_ == nullptr) throw FileError(target_, "cannot create a temporary file beside", detail::errno_text(errno));
#endif
  }
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter() { discard(); }

  void write(std::span<const std::byte> bytes) { write_raw(bytes.data(), bytes.size()); }
  void write(std::string_view text) { write_raw(text.data(), text.size()); }

  /// Flushes to disk and renames the temporary file over the target.
  void commit() {
    if (committed_) return;
#if defined(__unix__) || defined(__APPLE__)
    if (::fchmod(fd_, 0644) != 0 || ::fsync(fd_) != 0) fail("cannot flush the file to disk");
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) fail("cannot close the file");
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0) fail("cannot rename the temporary file onto");
    const int folder = ::open(detail::folder_of(target_).c_str(), O_RDONLY);
    if (folder >= 0) {  // make the rename itself durable; best effort
      ::fsync(folder);
      ::close(folder);
    }
#else
    if (std::fflush(file_) != 0) fail("cannot flush the file");
    const int closed = std::fclose(file_);
    file_ = nullptr;
    if (closed != 0) fail("cannot close the file");
    std::error_code ec;
    std::filesystem::rename(temporary_, target_, ec);
    if (ec) fail("cannot rename the temporary file onto", ec.message());
#endif
    committed_ = true;
  }

  [[nodiscard]] const std::filesystem::path& target() const noexcept { return target_; }
  /// The temporary file being written (it no longer exists after commit() or destruction).
  [[nodiscard]] const std::filesystem::path& temporary_path() const noexcept { return temporary_; }

 private:
  void write_raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const char*>(data);
#if defined(__unix__) || defined(__APPLE__)
    while (size > 0) {
      const ::ssize_t n = ::write(fd_, p, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("cannot write the file");
      }
      p += n;
      size -= static_cast<std::size_t>(n);
    }
#else
    if (size > 0 && std::fwrite(p, 1, size, file_) != size) fail("cannot write the file");
#endif
  }
  [[noreturn]] void fail(std::string_view what, std::string reason = {}) {
    if (reason.empty()) reason = detail::errno_text(errno);
    discard();
    throw FileError(target_, what, reason);
  }
  void discard() noexcept {
    if (committed_) return;
#if defined(__unix__) || defined(__APPLE__)
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
#else
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
#endif
    if (!temporary_.empty()) {
      std::error_code ec;
      std::filesystem::remove(temporary_, ec);
    }
  }

  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
#if defined(__unix__) || defined(__APPLE__)
  int fd_ = -1;
#else
  std::FILE* file_ = nullptr;
#endif
};

/// Replaces `target` with `content`, atomically (AtomicFileWriter).
inline void write_file_atomically(const std::filesystem::path& target, std::string_view content) {
  AtomicFileWriter writer(target);
  writer.write(content);
  writer.commit();
}

/// Creates `folder` (and its parents) if needed and checks that a file can be written in it, so
/// that a run fails before it starts rather than half-way. Throws FileError naming the folder.
inline void ensure_writable_directory(const std::filesystem::path& folder) {
  std::error_code ec;
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec)) {
    throw FileError(folder, "the output path exists but is not a folder");
  }
  std::filesystem::create_directories(folder, ec);
  if (ec) throw FileError(folder, "cannot create the output folder", ec.message());
  try {
    AtomicFileWriter probe(folder / ".mrfluid-write-probe");  // removed again, never committed
  } catch (const FileError& e) {
    throw FileError(folder, "cannot write in the output folder", e.what());
  }
}

/// `folder / "frame_NNNNNN<extension>"` with the frame number zero-padded to 6 digits (more if
/// needed), e.g. frame_path("out/snapshots", 12, ".xyz") -> out/snapshots/frame_000012.xyz.
[[nodiscard]] inline std::filesystem::path frame_path(const std::filesystem::path& folder,
                                                      std::size_t frame,
                                                      std::string_view extension) {
  std::string digits = std::to_string(frame);
  if (digits.size() < 6) digits.insert(0, 6 - digits.size(), '0');
  return folder / ("frame_" + digits + std::string(extension));
}

}  // namespace mrfluid::io
