#pragma once
// Combines what each process of a distributed run computed from its own particles (a bin's
// highest top, a grid's summed volume fractions, a count) into the whole system's value, element
// by element, on every process. The measures of a run written by pieces take the frame so, and
// no process holds the whole frame (docs/parallel.md Output).
#include <algorithm>
#include <span>
#include <type_traits>
#include <vector>

namespace granflow {

class RankReduction {
 public:
  virtual ~RankReduction() = default;
  /// Every process of the run calls each of these at the same point with spans of the same size.
  /// The plain run's (this base) leaves the values as they are.
  virtual void sum(std::span<double> values) const { (void)values; }
  virtual void max(std::span<double> values) const { (void)values; }

  /// Every process's values, concatenated in process order, on every process, and where this
  /// process's own begin among them. The plain run's: its own, from 0.
  struct Gathered {
    std::vector<double> values;
    std::size_t own_first = 0;
  };
  virtual Gathered gather(std::span<const double> values) const {
    return {{values.begin(), values.end()}, 0};
  }

  void min(std::span<double> values) const {
    for (double& v : values) v = -v;
    max(values);
    for (double& v : values) v = -v;
  }
  double sum(double v) const {
    sum(std::span<double>(&v, 1));
    return v;
  }
  double max(double v) const {
    max(std::span<double>(&v, 1));
    return v;
  }
  double min(double v) const { return -max(-v); }
  /// Integer counts, summed exactly (as doubles: below 2^53).
  template <class Int>
  requires std::is_integral_v<Int>
  void sum(std::vector<Int>& counts) const {
    std::vector<double> d(counts.begin(), counts.end());
    sum(std::span<double>(d));
    std::transform(d.begin(), d.end(), counts.begin(),
                   [](double x) { return static_cast<Int>(x); });
  }
};

/// The reduction of a process that holds the whole system.
inline const RankReduction& whole_system() {
  static const RankReduction none;
  return none;
}

}  // namespace granflow
