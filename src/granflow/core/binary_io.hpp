#pragma once
// Plain binary serialisation for checkpoints: little-endian PODs and vectors, with named
// section tags so that a damaged or mismatched file fails with a clear message.
#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "granflow/core/error.hpp"

namespace granflow {

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}

  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()),
               static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  /// n elements without a count: a part of a vector whose count was written before (rank 0
  /// writing a distributed checkpoint window by window).
  template <class T>
  void put_elements(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(T)));
  }
  /// A section tag: checked on reading so that a misaligned read stops at once.
  void tag(const std::string& name) { put(name); }

 private:
  std::ostream& out_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::istream& in) : in_(in) {}

  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) throw RunError("checkpoint is truncated or damaged");
    return v;
  }
  template <class T>
  void get(T& v) {
    v = get<T>();
  }
  template <class T>
  void get(std::vector<T>& v) {
    const auto n = get<std::uint64_t>();
    if (n > (std::uint64_t{1} << 40) / sizeof(T)) throw RunError("checkpoint is damaged");
    v.resize(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in_) throw RunError("checkpoint is truncated or damaged");
  }
  /// A vector written by BinaryWriter::put, read in chunks: f(k, v[k]) for each element in
  /// order, so that the vector is never held whole (a rank taking its share of a checkpoint).
  /// Returns the element count.
  template <class T, class F>
  std::uint64_t get_each(F&& f) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = get<std::uint64_t>();
    if (n > (std::uint64_t{1} << 40) / sizeof(T)) throw RunError("checkpoint is damaged");
    constexpr std::uint64_t kChunk = 1 << 14;
    std::vector<T> chunk(static_cast<std::size_t>(std::min(n, kChunk)));
    for (std::uint64_t at = 0; at < n; at += kChunk) {
      const auto m = static_cast<std::size_t>(std::min(kChunk, n - at));
      in_.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(m * sizeof(T)));
      if (!in_) throw RunError("checkpoint is truncated or damaged");
      for (std::size_t k = 0; k < m; ++k) f(at + k, chunk[k]);
    }
    return n;
  }
  /// n elements without a count into `to` (a part of a vector, after a seek).
  template <class T>
  void get_elements(T* to, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    in_.read(reinterpret_cast<char*>(to), static_cast<std::streamsize>(n * sizeof(T)));
    if (!in_) throw RunError("checkpoint is truncated or damaged");
  }
  /// Where the next read starts, and a move there (the stream must be a file's: a rank
  /// reading a checkpoint's positions more than once, or two arrays side by side).
  std::streampos position() { return in_.tellg(); }
  void seek(std::streampos at) {
    in_.clear();
    in_.seekg(at);
    if (!in_) throw RunError("checkpoint is truncated or damaged");
  }
  void get(std::string& s) {
    const auto n = get<std::uint64_t>();
    if (n > (1u << 20)) throw RunError("checkpoint is damaged");
    s.resize(n);
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) throw RunError("checkpoint is truncated or damaged");
  }
  void expect_tag(const std::string& name) {
    std::string s;
    get(s);
    if (s != name)
      throw RunError("checkpoint is damaged: expected section '" + name + "', found '" + s + "'");
  }

 private:
  std::istream& in_;
};

}  // namespace granflow
