#include "granflow/study/paper_numbers.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace granflow {

namespace {

struct Entry {
  const char* case_type;
  const char* method;
  const char* key;  // last part of the config key
  double param;     // its value
  const char* measure;
  double value;  // in the measure's unit
  const char* source;
};

struct Fixed {  // parameters the paper held fixed in a study: (last part of the key, value)
  const char* method;
  const char* key;
  double value;
};

constexpr const char* table3 = "paper Table 3: DEM, mu_s 0.4, e 0.12, vs experiment";
constexpr const char* table4 = "paper Table 4: SPH, vs experiment";
constexpr const char* table5 = "paper Table 5: SPH drum at equilibrium";

// PHYSICS.md §3 (Tables 3 and 4 of the paper; Table 5 is tab:sph_psi_effect_rotary).
constexpr Entry entries[] = {
    {"column_collapse", "dem", "rolling_friction", 0.0, "discrepancy_cm2", 28.17, table3},
    {"column_collapse", "dem", "rolling_friction", 0.05, "discrepancy_cm2", 20.60, table3},
    {"column_collapse", "dem", "rolling_friction", 0.1, "discrepancy_cm2", 22.49, table3},
    {"column_collapse", "dem", "rolling_friction", 0.2, "discrepancy_cm2", 26.10, table3},
    {"column_collapse", "sph", "dilatancy_angle", 0.0, "deposit_area_m2", 193.93e-4, table4},
    {"column_collapse", "sph", "dilatancy_angle", 5.0, "deposit_area_m2", 214.61e-4, table4},
    {"column_collapse", "sph", "dilatancy_angle", 10.0, "deposit_area_m2", 224.78e-4, table4},
    {"column_collapse", "sph", "dilatancy_angle", 20.0, "deposit_area_m2", 230.13e-4, table4},
    {"column_collapse", "sph", "dilatancy_angle", 0.0, "discrepancy_cm2", 8.74, table4},
    {"column_collapse", "sph", "dilatancy_angle", 5.0, "discrepancy_cm2", 18.4, table4},
    {"column_collapse", "sph", "dilatancy_angle", 10.0, "discrepancy_cm2", 27.0, table4},
    {"column_collapse", "sph", "dilatancy_angle", 20.0, "discrepancy_cm2", 27.9, table4},
    {"drum", "sph", "dilatancy_angle", 0.0, "area_m2", 4044.80e-6, table5},
    {"drum", "sph", "dilatancy_angle", 5.0, "area_m2", 6405.90e-6, table5},
    {"drum", "sph", "dilatancy_angle", 10.0, "area_m2", 7078.40e-6, table5},
    {"drum", "sph", "dilatancy_angle", 20.0, "area_m2", 7343.47e-6, table5},
};

// Table 3 holds mu_s = 0.4 and e = 0.12.
constexpr Fixed fixed[] = {
    {"dem", "friction", 0.4},  // dem.friction is μ_s
    {"dem", "static_friction", 0.4},
    {"dem", "sliding_friction", 0.4},
    {"dem", "restitution", 0.12},
};

std::string last_part(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

}  // namespace

std::vector<PaperFigure> paper_figures(const std::string& case_type, const std::string& method,
                                       const std::vector<std::pair<std::string, double>>& params) {
  for (const auto& f : fixed) {
    if (method != f.method) continue;
    for (const auto& [k, v] : params)
      if (last_part(k) == f.key && !same(v, f.value)) return {};
  }
  std::vector<PaperFigure> out;
  for (const auto& e : entries) {
    if (case_type != e.case_type || method != e.method) continue;
    for (const auto& [k, v] : params)
      if (last_part(k) == e.key && same(v, e.param)) out.push_back({e.measure, e.value, e.source});
  }
  return out;
}

std::vector<PaperFigure> experiment_facts(const std::string& case_type) {
  if (case_type != "column_collapse") return {};
  return {
      {"runout_m", 0.42, "experiment, as stated by the paper (no primary source found)"},
      {"height_at_wall_m", 0.10,
       "experiment: final height = initial for a = 0.5 (Nguyen et al. 2015; Feng et al. 2021)"},
  };
}

std::string paper_numbers_json() {
  nlohmann::json j;
  j["entries"] = nlohmann::json::array();
  for (const auto& e : entries)
    j["entries"].push_back({{"case", e.case_type},
                            {"method", e.method},
                            {"key", e.key},
                            {"param", e.param},
                            {"measure", e.measure},
                            {"value", e.value},
                            {"source", e.source}});
  j["fixed"] = nlohmann::json::array();
  for (const auto& f : fixed)
    j["fixed"].push_back({{"method", f.method}, {"key", f.key}, {"value", f.value}});
  j["experiment"] = nlohmann::json::object();
  for (const char* c : {"column_collapse", "drum"}) {
    j["experiment"][c] = nlohmann::json::array();
    for (const auto& f : experiment_facts(c))
      j["experiment"][c].push_back(
          {{"measure", f.measure}, {"value", f.value}, {"source", f.source}});
  }
  return j.dump(1) + "\n";
}

}  // namespace granflow
