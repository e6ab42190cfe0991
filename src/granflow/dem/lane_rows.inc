// DemSystem::lane_rows for one lane width: included by dem_system.cpp once per width with
// GRANFLOW_LANE_ROWS (the member's name), GRANFLOW_LANE_NAMESPACE (lanes4 or lanes8 of
// contact/contact_lanes.hpp) and GRANFLOW_LANE_TARGET defined.

template <int D>
template <class Law, bool Halo>
[[gnu::target(GRANFLOW_LANE_TARGET)]] void DemSystem<D>::GRANFLOW_LANE_ROWS(std::int64_t lo,
                                                                            std::int64_t hi,
                                                                            const ForceSink& sink) {
  namespace lanes = granflow::dem::GRANFLOW_LANE_NAMESPACE;
  using lanes::gather;
  using lanes::Real;
  constexpr int W = lanes::kWidth;
  constexpr int R = D == 2 ? 1 : 3;      // components of a rotation
  constexpr std::uint32_t kBlock = 256;  // list entries (and rows) per block
  LaneScratch& s = lane_scratch_[omp_get_thread_num()];
  auto rot = [](auto& a, int c) -> decltype(auto) {  // component c of a rotation
    if constexpr (D == 2)
      return (a);
    else
      return (a[c]);
  };
  const bool one_material = pair_.size() == 1;  // the parameters are the same in every lane
  std::int64_t i = lo;
  while (i < hi) {
    // 1. The block's touching entries in list order, found without a branch per entry (half
    //    the list is within the skin but not touching: a coin toss for a branch); the history
    //    of the others zeroed, as pair_force does.
    const std::int64_t first = i;
    std::uint32_t c = 0;
    do {
      const std::uint32_t b = list_.offsets[i], e = list_.offsets[i + 1];
      if (s.k.size() < c + (e - b)) {
        s.k.resize(c + (e - b) + kBlock);
        s.row.resize(s.k.size());
      }
      if (s.row_end.size() < static_cast<std::size_t>(i - first) + 1)
        s.row_end.resize(i - first + kBlock);
      const Vec<D> xi = p_.x[i];
      const std::size_t si = species_.row_of(i);
      for (std::uint32_t k = b; k < e; ++k) {
        const std::uint32_t j = list_.nbr[k];
        const double rs = species_.pair(si, j).rs;
        const bool touch = !(norm2(xi - p_.x[j]) >= rs * rs);
        s.k[c] = k;
        s.row[c] = static_cast<std::uint32_t>(i);
        c += touch;
        // Zeroed only where not already all zero bits: a store per entry costs more than
        // reading it, and an open contact with history is rare (a predictable branch).
        if (static_cast<unsigned>(!touch) & static_cast<unsigned>(has_bits(list_.hist[k])))
          list_.hist[k] = ContactHistory<D>{};
      }
      s.row_end[i - first] = c;
      ++i;
    } while (i < hi && list_.offsets[i + 1] - list_.offsets[first] <= kBlock && i - first < kBlock);
    if (s.f.size() < c) {
      s.f.resize(c + kBlock);
      s.ti.resize(c + kBlock);
      s.tj.resize(c + kBlock);
    }
    // 2. W at a time; the last group repeats its last contact in the spare lanes and keeps
    //    only its own results.
    for (std::uint32_t g = 0; g < c; g += W) {
      std::uint32_t row_of[W];
      std::uint32_t kk[W], jj[W];
      const SpeciesPair* sp[W];
      const PairParams* pp[W];
      for (int l = 0; l < W; ++l) {
        const std::uint32_t q = std::min(g + l, c - 1);
        row_of[l] = s.row[q];
        kk[l] = s.k[q];
        jj[l] = list_.nbr[kk[l]];
        sp[l] = &species_.pair(species_.row_of(row_of[l]), jj[l]);
        pp[l] = one_material ? &pair_[0] : &pair_[sp[l]->pair_index];
      }
      lanes::V<D> d;
      lanes::Body<D> bi, bj;
      lanes::History<D> h;
      for (int a = 0; a < D; ++a) {
        d[a] = gather([&](int l) { return p_.x[row_of[l]][a] - p_.x[jj[l]][a]; });
        bi.v[a] = gather([&](int l) { return p_.v[row_of[l]][a]; });
        bj.v[a] = gather([&](int l) { return p_.v[jj[l]][a]; });
        h.xi[a] = gather([&](int l) { return list_.hist[kk[l]].xi[a]; });
      }
      for (int a = 0; a < R; ++a) {
        rot(bi.w, a) = gather([&](int l) { return rot(p_.w[row_of[l]], a); });
        rot(bj.w, a) = gather([&](int l) { return rot(p_.w[jj[l]], a); });
        rot(h.mk, a) = gather([&](int l) { return rot(list_.hist[kk[l]].mk, a); });
      }
      bi.r = gather([&](int l) { return p_.r[row_of[l]]; });
      bj.r = gather([&](int l) { return p_.r[jj[l]]; });
      const Real rs = gather([&](int l) { return sp[l]->rs; });
      const Real r_eff = gather([&](int l) { return sp[l]->r_eff; });
      const Real m_eff = gather([&](int l) { return sp[l]->m_eff; });
      const Real i_r = gather([&](int l) { return sp[l]->i_r; });
      PairParamsOf<Real> params;
      if (one_material)
        lanes::set_params<Law>(params, pair_[0]);
      else
        lanes::set_params<Law>(params, pp);
      const lanes::PairForce<D> out =
          lanes::pairs<Law, D>(params, d, rs, bi, bj, r_eff, m_eff, i_r, s_.time_step, h);
      const int valid = static_cast<int>(std::min<std::uint32_t>(W, c - g));
      for (int l = 0; l < valid; ++l) {
        ContactHistory<D>& hl = list_.hist[kk[l]];
        for (int a = 0; a < D; ++a) {
          hl.xi[a] = h.xi[a][l];
          s.f[g + l][a] = out.f[a][l];
        }
        for (int a = 0; a < R; ++a) {
          rot(hl.mk, a) = rot(h.mk, a)[l];
          rot(s.ti[g + l], a) = rot(out.ti, a)[l];
          rot(s.tj[g + l], a) = rot(out.tj, a)[l];
        }
      }
    }
    // 3. The walls of the block's rows: the touching ones listed in wall_forces' order (the
    //    history of the others zeroed), then W at a time.
    const int nw = walls_.count();
    const std::size_t most = static_cast<std::size_t>(i - first) * nw;
    if (s.wall_row.size() < most) {
      s.wall_row.resize(most);
      s.wall_id.resize(most);
      s.wall_contact.resize(most);
      s.wall_f.resize(most);
      s.wall_t.resize(most);
    }
    if (s.wall_end.size() < static_cast<std::size_t>(i - first)) s.wall_end.resize(i - first);
    std::uint32_t cw = 0;
    for (std::int64_t r = first; r < i; ++r) {
      for_each_touching_wall(r, [&](int w, const WallContact<D>& c, ContactHistory<D>&) {
        s.wall_row[cw] = static_cast<std::uint32_t>(r);
        s.wall_id[cw] = static_cast<std::uint32_t>(w);
        s.wall_contact[cw] = c;
        ++cw;
      });
      s.wall_end[r - first] = cw;
    }
    const bool one_wall_material = wall_.size() == 1;
    for (std::uint32_t g = 0; g < cw; g += W) {
      std::uint32_t rr[W];
      const WallContact<D>* wc[W];
      ContactHistory<D>* hh[W];
      for (int l = 0; l < W; ++l) {
        const std::uint32_t q = std::min(g + l, cw - 1);
        rr[l] = s.wall_row[q];
        wc[l] = &s.wall_contact[q];
        hh[l] = &wall_hist_[rr[l] * nw + s.wall_id[q]];
      }
      lanes::V<D> n, wall_v;
      lanes::R<D> wall_w;
      lanes::Body<D> bi;
      lanes::History<D> h;
      for (int a = 0; a < D; ++a) {
        n[a] = gather([&](int l) { return wc[l]->normal[a]; });
        bi.v[a] = gather([&](int l) { return p_.v[rr[l]][a]; });
        wall_v[a] = gather([&](int l) { return wc[l]->velocity[a]; });
        h.xi[a] = gather([&](int l) { return hh[l]->xi[a]; });
      }
      for (int a = 0; a < R; ++a) {
        rot(bi.w, a) = gather([&](int l) { return rot(p_.w[rr[l]], a); });
        rot(wall_w, a) = gather([&](int l) { return rot(wc[l]->omega, a); });
        rot(h.mk, a) = gather([&](int l) { return rot(hh[l]->mk, a); });
      }
      const Real distance = gather([&](int l) { return wc[l]->distance; });
      bi.r = gather([&](int l) { return p_.r[rr[l]]; });
      const Real m = gather([&](int l) { return p_.m[rr[l]]; });
      const Real i_r = gather([&](int l) { return 1.0 / p_.inv_roll[rr[l]]; });
      PairParamsOf<Real> params;
      if (one_wall_material) {
        lanes::set_params<Law>(params, wall_[0]);
      } else {
        const PairParams* pp[W];
        for (int l = 0; l < W; ++l) pp[l] = &wall_[p_.mat[rr[l]]];
        lanes::set_params<Law>(params, pp);
      }
      const lanes::PairForce<D> out =
          lanes::walls<Law, D>(params, n, distance, wall_v, wall_w, bi, m, i_r, s_.time_step, h);
      const int valid = static_cast<int>(std::min<std::uint32_t>(W, cw - g));
      for (int l = 0; l < valid; ++l) {
        for (int a = 0; a < D; ++a) {
          hh[l]->xi[a] = h.xi[a][l];
          s.wall_f[g + l][a] = out.f[a][l];
        }
        for (int a = 0; a < R; ++a) {
          rot(hh[l]->mk, a) = rot(h.mk, a)[l];
          rot(s.wall_t[g + l], a) = rot(out.ti, a)[l];
        }
      }
    }
    // 4. Summed row by row in list order, then the walls in order, as the scalar loop does.
    std::uint32_t q = 0, qw = 0;
    for (std::int64_t r = first; r < i; ++r) {
      Vec<D> fi{};
      Rot<D> ti{};
      for (; q < s.row_end[r - first]; ++q) {
        const std::uint32_t j = list_.nbr[s.k[q]];
        fi += s.f[q];
        ti += s.ti[q];
        sink.template partner<Halo>(j, s.f[q], s.tj[q]);
      }
      for (; qw < s.wall_end[r - first]; ++qw) {
        fi += s.wall_f[qw];
        ti += s.wall_t[qw];
      }
      sink.f[r] += fi;
      sink.t[r] += ti;
    }
  }
}
