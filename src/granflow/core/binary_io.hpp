#pragma once
// Plain binary serialisation for checkpoints: little-endian PODs and vectors, with named
// section tags so that a damaged or mismatched file fails with a clear message.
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
