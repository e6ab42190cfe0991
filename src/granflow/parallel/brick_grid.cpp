#include "granflow/parallel/brick_grid.hpp"

#include <cmath>

namespace granflow::parallel {

template <int D>
std::array<int, D> BrickGrid<D>::choose_dims(int ranks, const Vec<D>& extent) {
  std::array<int, D> best{}, d{};
  double best_area = std::numeric_limits<double>::infinity();
  // Every factorisation ranks = d[0] × … × d[D−1]; the area of one brick's faces,
  // Σ_k Π_{j≠k} e_j / d_j, is what its halo grows with.
  auto search = [&](auto&& self, int k, int left) -> void {
    if (k == D - 1) {
      d[k] = left;
      double area = 0.0;
      for (int a = 0; a < D; ++a) {
        double face = 1.0;
        for (int j = 0; j < D; ++j)
          if (j != a) face *= std::max(extent[j], 1e-12) / d[j];
        area += face;
      }
      if (area < best_area * (1.0 - 1e-12)) {
        best_area = area;
        best = d;
      }
      return;
    }
    for (int f = left; f >= 1; --f)
      if (left % f == 0) {
        d[k] = f;
        self(self, k + 1, left / f);
      }
  };
  search(search, 0, ranks);
  return best;
}

template <int D>
void BrickGrid<D>::cut_by_histogram(int k, double lo, double hi,
                                    const std::vector<double>& counts) {
  const int slabs = dims[k];
  cuts[k].assign(slabs - 1, 0.0);
  double total = 0.0;
  for (double c : counts) total += c;
  const double width = (hi - lo) / static_cast<double>(counts.size());
  double below = 0.0;
  std::size_t bin = 0;
  for (int s = 1; s < slabs; ++s) {
    const double want = total * s / slabs;
    while (bin < counts.size() && below + counts[bin] < want) below += counts[bin++];
    double x = hi;
    if (bin < counts.size())
      x = lo + width * (static_cast<double>(bin) +
                        (counts[bin] > 0 ? (want - below) / counts[bin] : 0.0));
    cuts[k][s - 1] = s > 1 ? std::max(x, cuts[k][s - 2]) : x;
  }
}

template struct BrickGrid<2>;
template struct BrickGrid<3>;

}  // namespace granflow::parallel
