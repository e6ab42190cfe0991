#pragma once
// Base64 (RFC 4648, with padding): the text form of VTK XML "binary" inline data.
#include <cstddef>
#include <iosfwd>
#include <string>
#include <string_view>

namespace granflow {

/// Appends the base64 encoding of `bytes` to `out`.
void append_base64(std::string& out, std::string_view bytes);

/// The base64 encoding of a byte stream given in parts, written to `out` as they come (a few
/// kilobytes of text held at a time): the same text as append_base64 of the parts joined.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  Base64Writer(const Base64Writer&) = delete;
  Base64Writer& operator=(const Base64Writer&) = delete;
  /// Encodes the next n bytes (a group of three may straddle two calls).
  void write(const void* data, std::size_t n);
  /// Encodes the last bytes with their padding; nothing may be written after.
  void finish();

 private:
  std::ostream& out_;
  unsigned char rest_[2] = {0, 0};  // bytes not yet encoded: fewer than three
  std::size_t rests_ = 0;
  std::string text_;
};

}  // namespace granflow
