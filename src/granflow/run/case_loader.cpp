#include "granflow/run/case_loader.hpp"

#include <filesystem>

#include "granflow/cases/parameter_table.hpp"

namespace granflow {

Config load_case(const std::string& path, const std::vector<std::string>& overrides) {
  Config cfg = Config::load_file(path, all_parameters(), overrides);
  const std::string& ref = cfg.string("analysis.reference_profile");
  if (!ref.empty() && std::filesystem::path(ref).is_relative()) {
    const auto abs = std::filesystem::absolute(std::filesystem::path(path).parent_path() / ref);
    auto with_abs = overrides;
    with_abs.push_back("analysis.reference_profile=" + abs.lexically_normal().string());
    cfg = Config::load_file(path, all_parameters(), with_abs);
  }
  return cfg;
}

}  // namespace granflow
