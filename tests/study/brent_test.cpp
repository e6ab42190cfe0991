// Brent's bounded minimiser on functions with known minimisers.
#include "granflow/study/brent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granflow/core/error.hpp"

namespace granflow {
namespace {

// Golden-section steps alone shrink the bracket by 0.618 per evaluation; Brent's method needs at
// most about twice as many (its safeguard), plus a few for the start and the last tol steps.
int golden_bound(double width, double tol) {
  return 2 * static_cast<int>(std::ceil(std::log(width / tol) / std::log(1.0 / 0.618))) + 5;
}

TEST(Brent, QuadraticFoundToTolWithFewEvaluations) {
  BrentOptions o;
  o.x_tolerance = 1e-5;
  std::vector<Evaluation> logged;
  const auto r = brent_minimize([](double x) { return (x - 0.3) * (x - 0.3) + 1.0; }, 0.0, 1.0, o,
                                [&](const Evaluation& e) { logged.push_back(e); });
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, 0.3, 3 * o.x_tolerance);  // the documented guarantee: 3·tol
  EXPECT_NEAR(r.f, 1.0, 1e-9);
  // A parabola is fitted exactly: far fewer evaluations than golden section would need (~24).
  EXPECT_LE(r.evaluations, 12);
  ASSERT_EQ(logged.size(), static_cast<std::size_t>(r.evaluations));
  for (std::size_t i = 0; i < logged.size(); ++i) {
    EXPECT_EQ(logged[i].index, static_cast<int>(i) + 1);
    EXPECT_EQ(logged[i].x, r.history[i].x);
    EXPECT_GT(logged[i].x, 0.0);
    EXPECT_LT(logged[i].x, 1.0);
  }
  bool any_parabolic = false;
  for (const auto& e : logged) any_parabolic |= std::string(e.step) == "parabolic";
  EXPECT_TRUE(any_parabolic);
}

TEST(Brent, CosineMinimumAtPi) {
  BrentOptions o;
  o.x_tolerance = 1e-6;
  const auto r = brent_minimize([](double x) { return std::cos(x); }, 2.0, 5.0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, std::numbers::pi, 3 * o.x_tolerance);
  EXPECT_LE(r.evaluations, golden_bound(3.0, o.x_tolerance));
}

TEST(Brent, KinkedFunctionStillConverges) {
  // |x − 0.7| defeats the parabolic steps: golden section carries it.
  BrentOptions o;
  o.x_tolerance = 1e-4;
  o.max_evaluations = 100;
  const auto r = brent_minimize([](double x) { return std::abs(x - 0.7); }, 0.0, 1.0, o);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x, 0.7, 3 * o.x_tolerance);
  EXPECT_LE(r.evaluations, golden_bound(1.0, o.x_tolerance));
}

TEST(Brent, MonotoneGoesToTheBound) {
  BrentOptions o;
  o.x_tolerance = 1e-4;
  o.max_evaluations = 100;
  const auto r = brent_minimize([](double x) { return x; }, 0.0, 1.0, o);
  EXPECT_NEAR(r.x, 0.0, 3 * o.x_tolerance);
  EXPECT_GE(r.x, 0.0);
}

TEST(Brent, NaNCountsAsWorse) {
  // A failed run (NaN) in the left half must not attract the search.
  const auto r = brent_minimize(
      [](double x) { return x < 0.35 ? std::nan("") : (x - 0.6) * (x - 0.6); }, 0.0, 1.0);
  EXPECT_NEAR(r.x, 0.6, 3 * BrentOptions{}.x_tolerance);
}

TEST(Brent, EvaluationCapIsHonoured) {
  BrentOptions o;
  o.x_tolerance = 1e-12;
  o.max_evaluations = 5;
  const auto r = brent_minimize([](double x) { return std::abs(x - 0.7); }, 0.0, 1.0, o);
  EXPECT_EQ(r.evaluations, 5);
  EXPECT_FALSE(r.converged);
}

TEST(Brent, BadInputThrows) {
  auto f = [](double x) { return x; };
  EXPECT_THROW(brent_minimize(f, 1.0, 1.0), InputError);
  EXPECT_THROW(brent_minimize(f, 0.0, INFINITY), InputError);
  BrentOptions o;
  o.x_tolerance = 0.0;
  EXPECT_THROW(brent_minimize(f, 0.0, 1.0, o), InputError);
}

}  // namespace
}  // namespace granflow
