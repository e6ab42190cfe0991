#pragma once
#include <string>
#include <vector>

#include "granflow/config/config.hpp"

namespace granflow {
/// Loads a case file against the full parameter table with --set overrides; file paths in the
/// case (analysis.reference_profile) become absolute, so the resolved case works from anywhere.
Config load_case(const std::string& path, const std::vector<std::string>& overrides);
}  // namespace granflow
