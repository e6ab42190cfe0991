#pragma once
// A short, stable fingerprint of text or bytes: FNV-1a 64. Not cryptographic — it detects
// accidental damage and mismatched cases, not tampering.
#include <cstdint>
#include <string>
#include <string_view>

namespace granflow {

/// FNV-1a 64 of `bytes`, continuing from `seed` (the offset basis by default).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t seed = 0xcbf29ce484222325ULL);
/// FNV-1a 64 of `bytes` as 16 lowercase hex digits (the case digest of a checkpoint).
std::string digest_hex(std::string_view bytes);

}  // namespace granflow
