#include "granflow/run/calibrate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/run/case_loader.hpp"
#include "granflow/run/study_runs.hpp"
#include "granflow/study/brent.hpp"

namespace granflow {

namespace fs = std::filesystem;

namespace {

double parse_number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError(fmt::format("{}: '{}' is not a number", what, text));
  return v;
}

struct Target {
  std::string measure;
  double value;
};

double find_measure(const std::vector<Quantity>& qs, const std::string& name) {
  for (const auto& q : qs)
    if (q.name == name) return q.value;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

int run_calibration(const CalibrationOptions& o, std::ostream& console) {
  // --fit key=lo..hi
  const auto eq = o.fit.find('='), dots = o.fit.find("..");
  if (eq == std::string::npos || dots == std::string::npos || dots < eq)
    throw InputError(fmt::format("--fit {}: expected key=lo..hi", o.fit));
  const std::string key = o.fit.substr(0, eq);
  const double lo = parse_number(o.fit.substr(eq + 1, dots - eq - 1), "--fit " + o.fit);
  const double hi = parse_number(o.fit.substr(dots + 2), "--fit " + o.fit);
  if (!(lo < hi)) throw InputError(fmt::format("--fit {}: need lo < hi", o.fit));

  std::vector<Target> targets;
  for (const auto& t : o.targets) {
    const auto e = t.find('=');
    if (e == std::string::npos || e == 0)
      throw InputError(fmt::format("--target {}: expected measure=value", t));
    targets.push_back({t.substr(0, e), parse_number(t.substr(e + 1), "--target " + t)});
    if (targets.back().value == 0.0)
      throw InputError(fmt::format("--target {}: the target must be non-zero (relative error)", t));
  }
  if (targets.empty() == o.target_profile.empty())
    throw InputError(
        "calibrate: give either --target measure=value (one or more) or --target-profile CSV");
  std::vector<std::string> sets = o.sets;
  if (!o.target_profile.empty()) {
    if (!fs::exists(o.target_profile))
      throw InputError(fmt::format("--target-profile {}: no such file", o.target_profile));
    sets.push_back("analysis.reference_profile=" + fs::absolute(o.target_profile).string());
  }
  // Both bounds must be valid values of the key.
  for (double v : {lo, hi}) {
    auto s = sets;
    s.push_back(fmt::format("{}={}", key, v));
    (void)load_case(o.case_path, s);
  }

  fs::create_directories(o.out_dir);
  std::string log = "evaluation,step," + key + ",objective,exit_code,run\n";
  nlohmann::json evals = nlohmann::json::array();
  int failures = 0;
  auto objective = [&](double x) {
    StudyRun r;
    r.sets = {fmt::format("{}={:.10g}", key, x)};
    r.name = fmt::format("eval_{:02d}_{}", evals.size() + 1, r.sets[0]);
    r.dir = o.out_dir / r.name;
    std::vector<StudyRun> runs = {r};
    execute_study_runs(o.case_path, sets, runs, 1, o.threads > 0 ? o.threads : 0, o.ranks_per_run);
    double f = std::numeric_limits<double>::quiet_NaN();
    if (runs[0].exit_code != 0) {
      ++failures;
    } else if (!o.target_profile.empty()) {
      f = find_measure(runs[0].measures, "discrepancy_cm2");
    } else {
      f = 0.0;
      for (const auto& t : targets) {
        const double rel = (find_measure(runs[0].measures, t.measure) - t.value) / t.value;
        f += rel * rel;  // NaN (an unknown measure) propagates and counts as worst
      }
    }
    evals.push_back(
        {{"x", x}, {"objective", f}, {"run", r.name}, {"exit_code", runs[0].exit_code}});
    console << fmt::format("  {} = {:.6g}: objective {:.6g}{}\n", key, x, f,
                           runs[0].exit_code ? " (run FAILED)" : "");
    return f;
  };
  BrentOptions bo;
  bo.x_tolerance = o.x_tolerance > 0 ? o.x_tolerance : 0.01 * (hi - lo);
  bo.max_evaluations = o.max_evaluations;
  console << fmt::format("granflow calibrate: {} in [{}, {}], at most {} runs, in {}\n", key, lo,
                         hi, bo.max_evaluations, o.out_dir.string());
  const MinimizeResult res = brent_minimize(objective, lo, hi, bo, [&](const Evaluation& e) {
    log +=
        fmt::format("{},{},{:.10g},{:.10g},{},{}\n", e.index, e.step, e.x, e.f,
                    evals.back()["exit_code"].get<int>(), evals.back()["run"].get<std::string>());
    write_file_atomic(o.out_dir / "calibration.csv", log);
  });
  nlohmann::json j;
  j["key"] = key;
  j["interval"] = {lo, hi};
  j["best_value"] = res.x;
  j["best_objective"] = res.f;
  j["evaluations"] = res.evaluations;
  j["converged"] = res.converged;
  j["objective"] = o.target_profile.empty() ? "sum of squared relative errors of the targets"
                                            : "discrepancy_cm2 against " + o.target_profile;
  for (const auto& t : targets) j["targets"][t.measure] = t.value;
  j["runs"] = evals;
  write_file_atomic(o.out_dir / "calibration.json", j.dump(2) + "\n");
  console << fmt::format("granflow calibrate: best {} = {:.6g} (objective {:.6g}, {} runs{})\n",
                         key, res.x, res.f, res.evaluations,
                         res.converged ? "" : ", not converged within --max-evals");
  return failures == 0 ? 0 : 1;
}

}  // namespace granflow
