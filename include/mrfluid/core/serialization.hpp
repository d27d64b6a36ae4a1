#pragma once
/// \file serialization.hpp
/// A byte archive and the Serializable concept, the hook through which every stateful object
/// (particles, pair histories, policy state, solver warm starts) saves and restores itself for
/// checkpoints. Archives live in memory; writing them to disk is io/'s job.
///
/// | expression          | type | meaning                                   |
/// |---------------------|------|-------------------------------------------|
/// | `t.save(out)`       | void | append t's state to an OutArchive         |
/// | `t.load(in)`        | void | restore t's state from an InArchive       |

#include "mrfluid/core/error.hpp"

#include <Eigen/Core>

#include <concepts>
#include <cstddef>
#include <cstring>
#include <span>
#include <string>
#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace mrfluid {

/// Types whose bytes are their whole state, so an archive may copy them with memcpy: trivially
/// copyable types, fixed-size Eigen matrices of arithmetic scalars and arrays of such. A plain
/// struct of those (a pair history, say) opts in by specialising this trait to std::true_type.
template <class T>
struct bitwise_serializable : std::bool_constant<std::is_trivially_copyable_v<T>> {};
template <class S, int R, int C, int O, int MR, int MC>
struct bitwise_serializable<Eigen::Matrix<S, R, C, O, MR, MC>>
    : std::bool_constant<(R > 0 && C > 0 && std::is_arithmetic_v<S>)> {};
template <class T, std::size_t N>
struct bitwise_serializable<std::array<T, N>> : bitwise_serializable<T> {};

template <class T>
concept BitwiseSerializable = bitwise_serializable<T>::value;

class OutArchive {
 public:
  template <class T>
    requires BitwiseSerializable<T>
  void write(const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <class T>
    requires BitwiseSerializable<T>
  void write(const std::vector<T>& values) {
    write(static_cast<std::uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const std::byte*>(values.data());
    bytes_.insert(bytes_.end(), p, p + sizeof(T) * values.size());
  }
  [[nodiscard]] const std::vector<std::byte>& bytes() const noexcept { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

class InArchive {
 public:
  explicit InArchive(std::span<const std::byte> bytes) : bytes_(bytes) {}

  template <class T>
    requires BitwiseSerializable<T>
  void read(T& value) {
    need(sizeof(T));
    std::memcpy(static_cast<void*>(&value), bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
  }
  template <class T>
    requires BitwiseSerializable<T>
  void read(std::vector<T>& values) {
    std::uint64_t n = 0;
    read(n);
    need(n * sizeof(T));
    values.resize(n);
    if (n == 0) return;  // an empty vector's data() may be null, and memcpy(null, ...) is undefined
    std::memcpy(static_cast<void*>(values.data()), bytes_.data() + offset_, n * sizeof(T));
    offset_ += n * sizeof(T);
  }
  [[nodiscard]] bool at_end() const noexcept { return offset_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (offset_ + n > bytes_.size()) {
      throw InvalidArgument("checkpoint archive", std::to_string(bytes_.size()) + " bytes",
                            "at least " + std::to_string(offset_ + n) +
                                " bytes (the archive is truncated or of another layout)");
    }
  }
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

template <class T>
concept Serializable = requires(const T& t, T& u, OutArchive& out, InArchive& in) {
  t.save(out);
  u.load(in);
};

}  // namespace mrfluid
