#pragma once
// The paper's published numbers (PHYSICS.md §3, from the paper's Tables 3–5), to print beside
// a sweep's measures.
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace granflow {

struct PaperFigure {
  std::string measure;  // our measure key, e.g. "discrepancy_cm2"
  double value = 0.0;   // in our key's unit (m^2 for *_m2, cm^2 for *_cm2)
  std::string source;   // e.g. "paper Table 3 (mu_s 0.4, e 0.12)"
};

/// The paper's figures for a run of `case_type` ("column_collapse", "drum") with `method`
/// ("dem", "sph") at these parameter values (config key, value). A table entry applies when one
/// parameter matches its key (by the key's last part: "rolling_friction", "dilatancy_angle")
/// and value (to 1e-9 relative), and every other parameter that the paper held fixed (Table 3:
/// dem.friction = μ_s = 0.4, dem.restitution = 0.12) is at the paper's value if it is among
/// `parameters` (pass the run's whole resolved configuration to check them all).
std::vector<PaperFigure> paper_figures(
    const std::string& case_type, const std::string& method,
    const std::vector<std::pair<std::string, double>>& parameters);

/// Known facts of the experiment for a case (column collapse: run-out, height at the wall),
/// as (measure, value, source). Empty for the drum (the paper has no drum experiment).
std::vector<PaperFigure> experiment_facts(const std::string& case_type);

/// The whole table as JSON, for the report (`granflow paper-numbers`, and
/// granflow.paper_numbers() in Python), so that the numbers live here only:
/// {"entries": [{case, method, key, param, measure, value, source}],
/// "fixed": [{method, key, value}], "experiment": {case: [{measure, value, source}]}}.
std::string paper_numbers_json();

}  // namespace granflow
