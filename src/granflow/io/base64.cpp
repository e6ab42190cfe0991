#include "granflow/io/base64.hpp"

#include <ostream>

namespace granflow {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Appends the four characters of three bytes.
void append_group(std::string& out, const unsigned char* p) {
  const unsigned v = (unsigned{p[0]} << 16) | (unsigned{p[1]} << 8) | unsigned{p[2]};
  out += kAlphabet[(v >> 18) & 63];
  out += kAlphabet[(v >> 12) & 63];
  out += kAlphabet[(v >> 6) & 63];
  out += kAlphabet[v & 63];
}

/// Appends the padded encoding of the last one or two bytes.
void append_tail(std::string& out, const unsigned char* p, std::size_t n) {
  if (n == 0) return;
  const unsigned v = (unsigned{p[0]} << 16) | (n == 2 ? unsigned{p[1]} << 8 : 0u);
  out += kAlphabet[(v >> 18) & 63];
  out += kAlphabet[(v >> 12) & 63];
  out += n == 2 ? kAlphabet[(v >> 6) & 63] : '=';
  out += '=';
}

}  // namespace

void append_base64(std::string& out, std::string_view bytes) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  out.reserve(out.size() + 4 * ((n + 2) / 3));
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) append_group(out, p + i);
  append_tail(out, p + i, n - i);
}

void Base64Writer::write(const void* data, std::size_t n) {
  constexpr std::size_t kGroups = 4096;  // per write to the stream
  const auto* p = static_cast<const unsigned char*>(data);
  std::size_t i = 0;
  // Complete the group begun by the last call.
  if (rests_ > 0) {
    unsigned char g[3] = {rest_[0], rest_[1], 0};
    for (; rests_ < 3 && i < n; ++rests_) g[rests_] = p[i++];
    if (rests_ < 3) {
      rest_[0] = g[0];
      rest_[1] = g[1];
      return;
    }
    text_.clear();
    append_group(text_, g);
    out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
    rests_ = 0;
  }
  while (i + 3 <= n) {
    text_.clear();
    for (std::size_t k = 0; k < kGroups && i + 3 <= n; ++k, i += 3) append_group(text_, p + i);
    out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
  }
  for (; i < n; ++i) rest_[rests_++] = p[i];
}

void Base64Writer::finish() {
  text_.clear();
  append_tail(text_, rest_, rests_);
  out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
  rests_ = 0;
}

}  // namespace granflow
