#pragma once
// Where DEM packings are cached: $GRANFLOW_CACHE_DIR when set, else a folder the caller names
// (the command line and the Python module agree on this).
#include <cstdlib>
#include <filesystem>

namespace granflow {

inline std::filesystem::path packing_cache_dir(const std::filesystem::path& fallback) {
  const char* env = std::getenv("GRANFLOW_CACHE_DIR");
  return env && *env ? std::filesystem::path(env) : fallback;
}

}  // namespace granflow
