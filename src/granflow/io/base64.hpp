#pragma once
// Base64 (RFC 4648, with padding): the text form of VTK XML "binary" inline data.
#include <string>
#include <string_view>

namespace granflow {

/// Appends the base64 encoding of `bytes` to `out`.
void append_base64(std::string& out, std::string_view bytes);

}  // namespace granflow
