#include "granflow/analysis/profile.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "granflow/analysis/surface_bins.hpp"
#include "granflow/core/error.hpp"

namespace granflow {

Profile free_surface(const ParticleFrame& frame, double bin_width, double x_min, double x_max,
                     const RankReduction& ranks) {
  const SurfaceBins bins = surface_bins(frame, bin_width, x_min, x_max, ranks);
  const std::size_t n = bins.top.size();
  Profile p;
  p.x.reserve(n + 2);
  p.y.reserve(n + 2);
  auto value = [&](std::size_t i) { return bins.count[i] > 0 ? bins.top[i] : 0.0; };
  p.x.push_back(x_min);
  p.y.push_back(value(0));
  for (std::size_t i = 0; i < n; ++i) {
    p.x.push_back(bins.centre(i));
    p.y.push_back(value(i));
  }
  p.x.push_back(x_max);
  p.y.push_back(value(n - 1));
  return p;
}

double runout(const Profile& p, double threshold) {
  const std::size_t n = p.x.size();
  if (n == 0) return 0.0;
  for (std::size_t k = n; k-- > 0;) {
    if (p.y[k] > threshold) {
      if (k + 1 == n) return p.x[k];
      // The curve falls from above to at most the threshold between k and k + 1.
      const double f = (p.y[k] - threshold) / (p.y[k] - p.y[k + 1]);
      return p.x[k] + f * (p.x[k + 1] - p.x[k]);
    }
  }
  return p.x.front();
}

double runout_connected(const Profile& p, double threshold, double max_gap) {
  const std::size_t n = p.x.size();
  if (n == 0) return 0.0;
  // Where the linear piece k-1 → k crosses the threshold.
  auto crossing = [&](std::size_t k) {
    const double f = (p.y[k - 1] - threshold) / (p.y[k - 1] - p.y[k]);
    return p.x[k - 1] + f * (p.x[k] - p.x[k - 1]);
  };
  bool above = p.y[0] > threshold;
  double toe = p.x[0];        // end of the connected deposit so far
  double gap_start = p.x[0];  // where S last fell to the threshold or below
  for (std::size_t k = 1; k < n; ++k) {
    const bool now = p.y[k] > threshold;
    if (now == above) continue;
    const double xc = crossing(k);
    if (now) {
      if (xc - gap_start > max_gap) return toe;  // a detached grain or heap
    } else {
      toe = gap_start = xc;
    }
    above = now;
  }
  return above ? p.x.back() : toe;
}

double height_at(const Profile& p, double x) {
  const std::size_t n = p.x.size();
  if (n == 0 || x < p.x.front() || x > p.x.back()) return 0.0;
  if (n == 1) return p.y[0];
  const auto it = std::upper_bound(p.x.begin(), p.x.end(), x);
  if (it == p.x.end()) return p.y.back();
  const std::size_t k = static_cast<std::size_t>(it - p.x.begin());  // x[k-1] <= x < x[k]
  const double h = p.x[k] - p.x[k - 1];
  if (h <= 0.0) return p.y[k];
  const double f = (x - p.x[k - 1]) / h;
  return p.y[k - 1] + f * (p.y[k] - p.y[k - 1]);
}

double area(const Profile& p) {
  double a = 0.0;
  for (std::size_t k = 1; k < p.x.size(); ++k)
    a += 0.5 * (p.y[k] + p.y[k - 1]) * (p.x[k] - p.x[k - 1]);
  return a;
}

namespace {

/// Value of the piecewise-linear curve p on the interval [lo, hi] of a grid that contains all
/// of p's points: both ends interpolated if the interval lies inside p's range, else 0.
std::pair<double, double> on_interval(const Profile& p, double lo, double hi) {
  if (p.x.empty() || lo < p.x.front() || hi > p.x.back()) return {0.0, 0.0};
  return {height_at(p, lo), height_at(p, hi)};
}

/// ∫ |d| over an interval of length h where d is linear from d0 to d1.
double abs_linear_integral(double d0, double d1, double h) {
  if ((d0 >= 0.0) == (d1 >= 0.0)) return 0.5 * std::abs(d0 + d1) * h;
  // Sign change: two triangles meeting at the crossing.
  return 0.5 * h * (d0 * d0 + d1 * d1) / (std::abs(d0) + std::abs(d1));
}

}  // namespace

double discrepancy(const Profile& a, const Profile& b) {
  // PHYSICS.md §4 Discrepancy (paper eq. 3.1), on the union grid.
  std::vector<double> grid;
  grid.reserve(a.x.size() + b.x.size());
  grid.insert(grid.end(), a.x.begin(), a.x.end());
  grid.insert(grid.end(), b.x.begin(), b.x.end());
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  double d = 0.0;
  for (std::size_t k = 1; k < grid.size(); ++k) {
    const double lo = grid[k - 1], hi = grid[k];
    const auto [a0, a1] = on_interval(a, lo, hi);
    const auto [b0, b1] = on_interval(b, lo, hi);
    d += abs_linear_integral(a0 - b0, a1 - b1, hi - lo);
  }
  return d;
}

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',' || c == ';' || c == '\t') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    const auto b = s.find_first_not_of(' ');
    const auto e = s.find_last_not_of(' ');
    s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }
  return out;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

Profile read_profile_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the reference profile (a CSV of x,y rows)");
  auto fail = [&](int line, const std::string& what) {
    throw InputError(path + ":" + std::to_string(line) + ": " + what);
  };
  int col_x = 0, col_y = 1, col_t = -1;
  bool seen_data = false, seen_header = false;
  struct Row {
    double t, x, y;
  };
  std::vector<Row> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto fields = split_fields(line);
    double v = 0.0;
    if (!seen_data && !seen_header && !parse_number(fields[0], v)) {
      seen_header = true;
      col_x = col_y = -1;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        std::string f = fields[i];
        std::transform(f.begin(), f.end(), f.begin(),
                       [](unsigned char c) { return std::tolower(c); });
        const std::string base = f.substr(0, f.find_first_of(" ([_"));
        if (base == "x" && col_x < 0) col_x = static_cast<int>(i);
        if (base == "y" && col_y < 0) col_y = static_cast<int>(i);
        if ((base == "time" || base == "t") && col_t < 0) col_t = static_cast<int>(i);
      }
      if (col_x < 0 || col_y < 0) {
        if (fields.size() < 2) fail(line_no, "header '" + line + "' needs two columns x,y");
        col_x = 0;
        col_y = 1;
        col_t = -1;
      }
      continue;
    }
    seen_data = true;
    const int need = std::max({col_x, col_y, col_t}) + 1;
    if (static_cast<int>(fields.size()) < need)
      fail(line_no,
           "expected " + std::to_string(need) + " comma-separated numbers, got '" + line + "'");
    Row r{0.0, 0.0, 0.0};
    if (!parse_number(fields[col_x], r.x) || !std::isfinite(r.x))
      fail(line_no, "x value '" + fields[col_x] + "' is not a finite number");
    if (!parse_number(fields[col_y], r.y) || !std::isfinite(r.y))
      fail(line_no, "y value '" + fields[col_y] + "' is not a finite number");
    if (col_t >= 0 && !parse_number(fields[col_t], r.t))
      fail(line_no, "time value '" + fields[col_t] + "' is not a number");
    rows.push_back(r);
  }
  if (col_t >= 0 && !rows.empty()) {
    double t_last = -std::numeric_limits<double>::infinity();
    for (const auto& r : rows) t_last = std::max(t_last, r.t);
    std::erase_if(rows, [&](const Row& r) { return r.t != t_last; });
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.x < b.x; });
  Profile p;
  for (const auto& r : rows) {
    if (!p.x.empty() && r.x == p.x.back()) {
      p.y.back() = std::max(p.y.back(), r.y);
      continue;
    }
    p.x.push_back(r.x);
    p.y.push_back(r.y);
  }
  if (p.x.size() < 2)
    throw InputError(path +
                     ": a reference profile needs at least two points with distinct x, got " +
                     std::to_string(p.x.size()));
  return p;
}

double default_bin_width(const ParticleFrame& frame, const RankReduction& ranks) {
  // The particle's width in x (SPH: Δx), which may differ from its height (Δy).
  const std::vector<double>& w = frame.half_widths.empty() ? frame.extents : frame.half_widths;
  constexpr double none = std::numeric_limits<double>::infinity();
  const double r = ranks.min(w.empty() ? none : *std::min_element(w.begin(), w.end()));
  if (r == none)
    throw InputError("analysis.bin_width = 0 needs particles to take the smallest diameter from");
  if (!(r > 0.0)) throw InputError("analysis.bin_width = 0 but the smallest particle extent is 0");
  return 2.0 * r;
}

}  // namespace granflow
