#include "granflow/study/brent.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "granflow/core/error.hpp"

namespace granflow {

namespace {

/// Strictly better, with NaN worse than everything.
bool better_or_equal(double a, double b) {
  if (std::isnan(a)) return std::isnan(b);
  if (std::isnan(b)) return true;
  return a <= b;
}

}  // namespace

MinimizeResult brent_minimize(const std::function<double(double)>& f, double lo, double hi,
                              const BrentOptions& opt,
                              const std::function<void(const Evaluation&)>& log) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    throw InputError(
        fmt::format("minimiser range {}..{}: needs finite bounds with lo < hi", lo, hi));
  if (!(opt.x_tolerance > 0.0) || !(opt.rel_tolerance >= 0.0))
    throw InputError(fmt::format("minimiser tolerance {} must be > 0", opt.x_tolerance));
  if (opt.max_evaluations < 1)
    throw InputError(fmt::format("minimiser max evaluations {} must be >= 1", opt.max_evaluations));

  MinimizeResult res;
  auto eval = [&](double x, const char* step) {
    const double fx = f(x);
    Evaluation e{static_cast<int>(res.history.size()) + 1, x, fx, step};
    res.history.push_back(e);
    if (log) log(e);
    return fx;
  };

  const double golden = 0.5 * (3.0 - std::sqrt(5.0));  // 0.381966...
  double a = lo, b = hi;
  // x: best so far; w: second best; v: previous w. d: last step; e: the step before it.
  double x = a + golden * (b - a);
  double w = x, v = x;
  double fx = eval(x, "golden");
  double fw = fx, fv = fx;
  double d = 0.0, e = 0.0;

  while (static_cast<int>(res.history.size()) < opt.max_evaluations) {
    const double m = 0.5 * (a + b);
    const double tol = opt.rel_tolerance * std::abs(x) + opt.x_tolerance;
    const double tol2 = 2.0 * tol;
    if (std::abs(x - m) <= tol2 - 0.5 * (b - a)) {
      res.converged = true;
      break;
    }
    bool parabolic = false;
    if (std::abs(e) > tol && std::isfinite(fx) && std::isfinite(fw) && std::isfinite(fv)) {
      // Parabola through (v, fv), (w, fw), (x, fx): its vertex is at x + p/q.
      double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0)
        p = -p;
      else
        q = -q;
      const double e_prev = e;
      // Accept only a step inside (a, b) and smaller than half the step before last.
      if (std::abs(p) < std::abs(0.5 * q * e_prev) && p > q * (a - x) && p < q * (b - x)) {
        e = d;
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = x < m ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      e = (x < m ? b : a) - x;  // into the larger part
      d = golden * e;
    }
    const double u = x + (std::abs(d) >= tol ? d : (d > 0.0 ? tol : -tol));
    const double fu = eval(u, parabolic ? "parabolic" : "golden");
    if (better_or_equal(fu, fx)) {
      (u < x ? b : a) = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (better_or_equal(fu, fw) || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (better_or_equal(fu, fv) || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  if (!res.converged) {
    const double m = 0.5 * (a + b);
    const double tol = opt.rel_tolerance * std::abs(x) + opt.x_tolerance;
    res.converged = std::abs(x - m) <= 2.0 * tol - 0.5 * (b - a);
  }
  res.x = x;
  res.f = fx;
  res.evaluations = static_cast<int>(res.history.size());
  return res;
}

}  // namespace granflow
