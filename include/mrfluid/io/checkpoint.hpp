#pragma once
/// \file checkpoint.hpp
/// Checkpoint files: an OutArchive's bytes (core/serialization.hpp; e.g. Simulation::save) on
/// disk, written atomically (files.hpp: a temporary file beside the target, flushed, renamed),
/// so an interrupted write leaves the previous checkpoint intact. Reading checks that the file
/// is a complete, uncorrupted mrfluid checkpoint and says which check failed.
///
/// Layout (all integers little-endian; docs/output_formats.md):
///   8 bytes  magic "MRFLCKPT"
///   u32      format version (1)
///   u32      L, length of the library version string
///   L bytes  library version that wrote it (MRFLUID_VERSION, e.g. "0.1.0")
///   u64      payload size in bytes
///   u64      FNV-1a 64-bit hash of the payload
///   payload  the archive's bytes
/// The archive layout itself may change between library versions: compare library_version
/// before loading a checkpoint written by another version.

#include "mrfluid/core/serialization.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/version.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

namespace mrfluid::io {

inline constexpr std::array<char, 8> checkpoint_magic{'M', 'R', 'F', 'L', 'C', 'K', 'P', 'T'};
inline constexpr std::uint32_t checkpoint_format_version = 1;

/// A checkpoint read back: the archive bytes and the version of the library that wrote them.
struct CheckpointFile {
  std::vector<std::byte> payload;
  std::string library_version;
};

/// FNV-1a, 64 bits (Fowler, Noll & Vo), over `bytes`.
[[nodiscard]] inline std::uint64_t fnv1a_64(std::span<const std::byte> bytes) noexcept {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::byte b : bytes) {
    hash ^= static_cast<std::uint64_t>(b);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

namespace detail {
template <class Unsigned>
void append_little_endian(std::string& out, Unsigned value) {
  for (std::size_t k = 0; k < sizeof(Unsigned); ++k) {
    out += static_cast<char>((value >> (8 * k)) & 0xFF);
  }
}
template <class Unsigned>
Unsigned read_little_endian(const std::string& in, std::size_t offset) {
  Unsigned value = 0;
  for (std::size_t k = 0; k < sizeof(Unsigned); ++k) {
    value |= static_cast<Unsigned>(static_cast<unsigned char>(in[offset + k])) << (8 * k);
  }
  return value;
}
}  // namespace detail

/// Writes `payload` as a checkpoint to `path`, atomically. FileError naming the path on failure,
/// in which case any previous file at `path` is left as it was.
inline void write_checkpoint(const std::filesystem::path& path, std::span<const std::byte> payload) {
  std::string header(checkpoint_magic.begin(), checkpoint_magic.end());
  detail::append_little_endian(header, checkpoint_format_version);
  detail::append_little_endian(header, static_cast<std::uint32_t>(library_version.size()));
  header += library_version;
  detail::append_little_endian(header, static_cast<std::uint64_t>(payload.size()));
  detail::append_little_endian(header, fnv1a_64(payload));
  AtomicFileWriter writer(path);
  writer.write(header);
  writer.write(payload);
  writer.commit();
}

/// Writes an archive's bytes as a checkpoint to `path`, atomically.
inline void write_checkpoint(const std::filesystem::path& path, const OutArchive& archive) {
  write_checkpoint(path, std::span<const std::byte>(archive.bytes()));
}

/// Reads a checkpoint written by write_checkpoint. FileError naming the path when it cannot be
/// read, is not a checkpoint, is of an unknown format version, is truncated or is corrupted.
[[nodiscard]] inline CheckpointFile read_checkpoint(const std::filesystem::path& path) {
  std::string content;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open the checkpoint for reading", detail::errno_text(errno));
    content.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw FileError(path, "cannot read the checkpoint", detail::errno_text(errno));
  }
  const std::size_t fixed = checkpoint_magic.size() + 8;
  if (content.size() < checkpoint_magic.size() ||
      !std::equal(checkpoint_magic.begin(), checkpoint_magic.end(), content.begin())) {
    throw FileError(path, "not an mrfluid checkpoint", "no MRFLCKPT header");
  }
  if (content.size() < fixed) {
    throw FileError(path, "truncated checkpoint",
                    std::to_string(content.size()) + " bytes, shorter than its header");
  }
  const auto format = detail::read_little_endian<std::uint32_t>(content, 8);
  if (format != checkpoint_format_version) {
    throw FileError(path, "unknown checkpoint format",
                    "format version " + std::to_string(format) + ", this library reads " +
                        std::to_string(checkpoint_format_version));
  }
  const auto version_length = detail::read_little_endian<std::uint32_t>(content, 12);
  const std::size_t header_size = fixed + version_length + 16;
  if (content.size() < header_size) {
    throw FileError(path, "truncated checkpoint",
                    std::to_string(content.size()) + " bytes, shorter than its header");
  }
  CheckpointFile result;
  result.library_version = content.substr(fixed, version_length);
  const auto payload_size = detail::read_little_endian<std::uint64_t>(content, fixed + version_length);
  const auto hash = detail::read_little_endian<std::uint64_t>(content, fixed + version_length + 8);
  if (content.size() - header_size != payload_size) {
    throw FileError(path, content.size() - header_size < payload_size ? "truncated checkpoint" : "checkpoint with trailing bytes",
                    "payload of " + std::to_string(content.size() - header_size) +
                        " bytes, its header says " + std::to_string(payload_size));
  }
  const auto* begin = reinterpret_cast<const std::byte*>(content.data() + header_size);
  result.payload.assign(begin, begin + payload_size);
  if (fnv1a_64(result.payload) != hash) {
    throw FileError(path, "corrupted checkpoint", "the payload's checksum does not match its header");
  }
  return result;
}

}  // namespace mrfluid::io
