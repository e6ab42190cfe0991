// Compiled with MPI only (GRANFLOW_HAS_MPI).
#if GRANFLOW_HAS_MPI
#include "granflow/parallel/packing_bricks.hpp"

#include "granflow/parallel/whole_state.hpp"

namespace granflow::parallel {

template <int D>
PackingBricks<D>::~PackingBricks() {
  if (linked_ != nullptr) linked_->set_domain_link(nullptr);
}

template <int D>
void PackingBricks<D>::cut(const dem::DemSystem<D>& like, const std::vector<Vec<D>>& x,
                           const std::vector<double>& r) {
  const ParticleSweep<D> inserted = [&](const std::function<void(const Vec<D>&, double)>& f) {
    for (std::size_t i = 0; i < x.size(); ++i) f(x[i], r[i]);
  };
  // The grid from the inserted grains' extent and cuts that follow them as they settle.
  domain_ = std::make_unique<DemDomain<D>>(comm_, like, inserted);
}

template <int D>
void PackingBricks<D>::adopt(dem::DemSystem<D>& s) {
  domain_->adopt_brick(s);
  s.set_domain_link(domain_.get());
  linked_ = &s;
}

template <int D>
double PackingBricks<D>::sum(double v) const {
  double all = 0.0;
  MPI_Reduce(&v, &all, 1, MPI_DOUBLE, MPI_SUM, 0, comm());
  MPI_Bcast(&all, 1, MPI_DOUBLE, 0, comm());
  return all;
}

template <int D>
double PackingBricks<D>::max(double v) const {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm());  // exact: one of the values
  return v;
}

template <int D>
int PackingBricks<D>::size() const {
  int n = 1;
  MPI_Comm_size(comm(), &n);
  return n;
}

template <int D>
void PackingBricks<D>::write_state(BinaryWriter& out, const dem::DemSystem<D>& s) const {
  write_whole_state(out, s, comm());
}

template class PackingBricks<2>;
template class PackingBricks<3>;

}  // namespace granflow::parallel
#endif  // GRANFLOW_HAS_MPI
