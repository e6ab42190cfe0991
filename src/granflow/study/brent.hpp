#pragma once
// A bounded one-dimensional minimiser: Brent's method (golden-section steps safeguarding
// parabolic interpolation; R. P. Brent, Algorithms for Minimization without Derivatives, 1973,
// ch. 5). Used by `granflow calibrate`, where each evaluation is a whole run.
#include <functional>
#include <vector>

namespace granflow {

struct BrentOptions {
  double x_tolerance = 1e-3;      // absolute tolerance on x (in the parameter's units), > 0
  double rel_tolerance = 1.5e-8;  // relative tolerance on x (≈ √ machine epsilon)
  int max_evaluations = 30;       // hard cap on objective evaluations, >= 1
};

struct Evaluation {
  int index = 0;  // 1, 2, ... in call order
  double x = 0.0;
  double f = 0.0;
  /// What produced it: "golden" (golden-section step, including the first point) or
  /// "parabolic".
  const char* step = "golden";
};

struct MinimizeResult {
  double x = 0.0;  // best point found
  double f = 0.0;
  int evaluations = 0;
  bool converged = false;  // the bracket shrank below tolerance before max_evaluations
  std::vector<Evaluation> history;
};

/// Minimises f on [lo, hi] (endpoints excluded, as in Brent's method). On convergence the
/// minimiser of a unimodal f lies within 3·tol of the result, tol = rel_tolerance·|x| +
/// x_tolerance. A NaN value counts as worse than any number. `log` (may be empty) is called
/// after every evaluation, in order. Throws InputError for lo >= hi, a non-finite bound or bad
/// options; exceptions from f propagate.
MinimizeResult brent_minimize(const std::function<double(double)>& f, double lo, double hi,
                              const BrentOptions& options = {},
                              const std::function<void(const Evaluation&)>& log = {});

}  // namespace granflow
