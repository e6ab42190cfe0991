#include "granflow/analysis/measures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "granflow/analysis/coarse_grained_surface.hpp"
#include "granflow/analysis/drum_regime.hpp"
#include "granflow/analysis/drum_surface.hpp"
#include "granflow/analysis/velocity_grid.hpp"
#include "granflow/core/error.hpp"

namespace granflow {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

struct Speeds {
  double mean = nan;
  double max = nan;
};

/// Mean and largest in-plane particle speed, from the "velocity" field, over every process's
/// part of the frame.
Speeds speeds(const ParticleFrame& frame, const RankReduction& ranks) {
  const Field* v = frame.find("velocity");
  const auto stride = v != nullptr ? static_cast<std::size_t>(v->components) : 0;
  const std::size_t n = stride >= 2 ? std::min(frame.size(), v->values.size() / stride) : 0;
  double sums[2] = {0.0, 0.0};  // Σ speed, count
  double mx = 0.0;
  for (std::size_t p = 0; p < n; ++p) {
    const double sp = std::hypot(v->values[p * stride], v->values[p * stride + 1]);
    sums[0] += sp;
    mx = std::max(mx, sp);
  }
  sums[1] = static_cast<double>(n);
  ranks.sum(sums);
  mx = ranks.max(mx);
  Speeds s;
  if (sums[1] == 0.0) return s;
  s.mean = sums[0] / sums[1];
  s.max = mx;
  return s;
}

void put_quantities(BinaryWriter& out, const std::optional<std::vector<Quantity>>& q) {
  out.put<std::uint8_t>(q.has_value());
  if (!q) return;
  out.put<std::uint64_t>(q->size());
  for (const auto& x : *q) {
    out.put(x.name);
    out.put(x.value);
    out.put(x.unit);
    out.put(x.note);
  }
}

std::optional<std::vector<Quantity>> get_quantities(BinaryReader& in) {
  if (in.get<std::uint8_t>() == 0) return std::nullopt;
  const auto n = in.get<std::uint64_t>();
  if (n > 1000) throw RunError("checkpoint is damaged: measures");
  std::vector<Quantity> q(n);
  for (auto& x : q) {
    in.get(x.name);
    in.get(x.value);
    in.get(x.unit);
    in.get(x.note);
  }
  return q;
}

double value_of(const std::vector<Quantity>& q, const std::string& name) {
  for (const auto& x : q)
    if (x.name == name) return x.value;
  return nan;
}

// ---------------------------------------------------------------------------------------------
class ColumnMeasures final : public CaseMeasures {
 public:
  explicit ColumnMeasures(const ColumnMeasureSettings& s) : s_(s) {
    if (!(s_.x_max > s_.wall_x))
      throw InputError(fmt::format("column floor end x = {} m must lie past the back wall x = {} m",
                                   s_.x_max, s_.wall_x));
    if (!(s_.threshold >= 0.0))
      throw InputError(fmt::format("analysis.surface_threshold = {} must be >= 0 m", s_.threshold));
    if (s_.surface == SurfaceDefinition::coarse_grained && !(s_.coarse_graining_width > 0.0))
      throw InputError(fmt::format("analysis.coarse_graining_width = {} must be > 0 m",
                                   s_.coarse_graining_width));
  }

  bool reduces() const override { return true; }

  FrameMeasures at_frame(const ParticleFrame& frame, const RankReduction& ranks) override {
    if (!(bin_width_ > 0.0)) {
      bin_width_ = s_.bin_width > 0.0 ? s_.bin_width : default_bin_width(frame, ranks);
      double largest[2] = {0.0, 0.0};  // largest height, largest width
      for (double e : frame.extents) largest[0] = std::max(largest[0], 2.0 * e);
      for (double e : frame.half_widths) largest[1] = std::max(largest[1], 2.0 * e);
      ranks.max(largest);
      gap_ = s_.runout_gap > 0.0 ? s_.runout_gap : std::max(2.0 * largest[0], bin_width_);
      largest_ = std::max(largest[0], largest[1]);
    }
    FrameMeasures m;
    // The bin tops are the surface of the "bins" definition, and in either definition they
    // place the farthest particle (PHYSICS.md §4: reported separately).
    const Profile bins = free_surface(frame, bin_width_, s_.wall_x, s_.x_max, ranks);
    const bool cg = s_.surface == SurfaceDefinition::coarse_grained;
    double bulk = nan;
    if (cg) {
      CoarseGrainingSettings c;
      c.width = s_.coarse_graining_width;
      c.x_min = s_.wall_x;
      c.x_max = s_.x_max;
      const CoarseGrainedSurface g = coarse_grained_surface(frame, c, ranks);
      m.surface = g.surface;
      bulk = g.bulk_fraction;
    } else {
      m.surface = bins;
    }
    const Speeds sp = speeds(frame, ranks);
    double hmax = 0.0;
    for (double y : m.surface.y) hmax = std::max(hmax, y);
    // PHYSICS.md §4: run-out, height at the wall, area. The coarse-grained surface does not see
    // lone grains, so its run-out is the farthest crossing; the bin tops need the gap rule.
    const double toe =
        cg ? runout(m.surface, s_.threshold) : runout_connected(m.surface, s_.threshold, gap_);
    m.values = {
        {"runout_m", toe, "m",
         cg ? "farthest x with S > threshold (coarse-grained S)"
            : "toe of the connected deposit: last x with S > threshold"},
        {"height_at_wall_m", m.surface.y.front(), "m",
         cg ? "S at the back wall" : "S in the bin next to the back wall"},
        {"deposit_area_m2", area(m.surface), "m^2", "∫ S dx (volume per unit depth)"},
        {"max_height_m", hmax, "m", "max S"},
        {"mean_speed_m_s", sp.mean, "m/s", "mean particle speed"},
        {"max_speed_m_s", sp.max, "m/s", "largest particle speed"},
        {"runout_farthest_m", runout(bins, s_.threshold), "m",
         "farthest x where a particle's top (bin tops) is above the threshold, detached grains "
         "included"},
    };
    if (cg)
      m.values.push_back({"bulk_volume_fraction", bulk, "-",
                          "φ_b: median coarse-grained φ in the deposit's interior"});
    if (s_.reference)
      m.values.push_back({"discrepancy_cm2", discrepancy(m.surface, *s_.reference) * 1e4, "cm^2",
                          "∫|S_ref − S| dx (paper eq. 3.1)"});
    times_.push_back(frame.time);
    runouts_.push_back(m.values[0].value);
    if (!first_) first_ = m.values;
    last_ = m.values;
    return m;
  }

  std::vector<Quantity> summary() const override {
    if (!last_) return {};
    std::vector<Quantity> out = *last_;
    out.push_back({"deposit_area_initial_m2", value_of(*first_, "deposit_area_m2"), "m^2",
                   "∫ S dx at the first frame"});
    // The toe's stopping time: from then on the run-out stays within one bin (coarse-grained:
    // one grid step) of its final value.
    double stop = times_.back();
    const double res = resolution();
    for (std::size_t k = times_.size(); k-- > 0;) {
      if (std::abs(runouts_[k] - runouts_.back()) > res) break;
      stop = times_[k];
    }
    out.push_back(
        {"toe_stop_time_s", stop, "s", "run-out within one bin (grid step) of its final value"});
    out.push_back({"bin_width_m", bin_width_, "m", "bin width of the bin-top surface"});
    out.push_back(
        {"runout_gap_m", gap_, "m", "gap that detaches grains from the deposit (bin-top run-out)"});
    if (s_.surface == SurfaceDefinition::coarse_grained) {
      out.push_back({"coarse_graining_width_m", s_.coarse_graining_width, "m",
                     "w: standard deviation of the Gaussian, cut at 3w"});
      out.push_back({"grid_spacing_m", res, "m", "coarse-graining grid step in x"});
      // A particle wider than w is resolved as a blob of its own (docs/measures.md).
      out.push_back({"largest_particle_width_m", largest_, "m",
                     "largest particle width or height; w should exceed it"});
    }
    return out;
  }

  std::string surface_definition() const override {
    return s_.surface == SurfaceDefinition::coarse_grained ? "coarse_grained" : "bins";
  }

  void save_state(BinaryWriter& out) const override {
    out.tag("column-measures-v2");
    out.put(bin_width_);
    out.put(gap_);
    out.put(largest_);
    out.put(times_);
    out.put(runouts_);
    put_quantities(out, first_);
    put_quantities(out, last_);
  }

  void load_state(BinaryReader& in) override {
    in.expect_tag("column-measures-v2");
    in.get(bin_width_);
    in.get(gap_);
    in.get(largest_);
    in.get(times_);
    in.get(runouts_);
    if (times_.size() != runouts_.size()) throw RunError("checkpoint is damaged: measures");
    first_ = get_quantities(in);
    last_ = get_quantities(in);
  }

 private:
  /// The surface's resolution in x: the bin width, or the coarse-graining grid's x step (the
  /// grid has x_max − wall_x split into ceil(range / (w/4)) steps, see volume_fraction()).
  double resolution() const {
    if (s_.surface != SurfaceDefinition::coarse_grained) return bin_width_;
    const double range = s_.x_max - s_.wall_x;
    return range / std::ceil(range / (0.25 * s_.coarse_graining_width) - 1e-9);
  }

  ColumnMeasureSettings s_;
  double bin_width_ = 0.0;
  double gap_ = 0.0;
  double largest_ = 0.0;  // the first frame's largest particle width or height
  std::vector<double> times_, runouts_;
  std::optional<std::vector<Quantity>> first_, last_;
};

// ---------------------------------------------------------------------------------------------
class DrumMeasures final : public CaseMeasures {
 public:
  explicit DrumMeasures(const DrumMeasureSettings& s) : s_(s) {
    if (!(s_.radius > 0.0))
      throw InputError(fmt::format("drum.radius = {} must be > 0 m", s_.radius));
    if (!(s_.fit_fraction > 0.0 && s_.fit_fraction <= 1.0))
      throw InputError(fmt::format("drum fit fraction = {} must lie in (0, 1]", s_.fit_fraction));
    const double cell = s_.velocity_cell > 0.0 ? s_.velocity_cell : 2.0 * s_.radius / 25.0;
    grid_template_ = VelocityGrid(-s_.radius, s_.radius, -s_.radius, s_.radius, cell);
  }

  bool reduces() const override { return true; }

  FrameMeasures at_frame(const ParticleFrame& frame, const RankReduction& ranks) override {
    if (!(bin_width_ > 0.0)) {
      bin_width_ = s_.bin_width > 0.0 ? s_.bin_width : default_bin_width(frame, ranks);
      bins_ = static_cast<std::size_t>(std::ceil(2.0 * s_.radius / bin_width_ - 1e-9));
    }
    const RegimeIndicators ind = regime_indicators(frame, geometry(), ranks);
    largest_ = std::max(largest_, 2.0 * ind.largest_extent);
    FrameMeasures m;
    // The bed's surface: grains in free flight are above it, not part of it.
    m.surface = drum_surface(without_airborne(frame, ind.airborne), bin_width_, s_.radius, ranks);
    const LineFit fit = fit_surface_middle(m.surface, s_.fit_fraction);
    double tilt = fit.points >= 2 ? std::atan(fit.slope) * 180.0 / std::numbers::pi : nan;
    double angle = dynamic_angle_deg(m.surface, s_.angular_velocity, s_.fit_fraction);
    double a = drum_area(m.surface, s_.radius, bin_width_);
    if (is_ring(ind)) tilt = angle = a = nan;  // a ring on the wall has no free surface
    const Speeds sp = speeds(frame, ranks);
    m.values = {
        {"dynamic_angle_deg", angle, "deg", "surface slope, + rising toward the carried-up side"},
        {"surface_tilt_deg", tilt, "deg", "atan(dS/dx) in the lab, + rising toward +x"},
        {"area_m2", a, "m^2", "material area between the drum bottom and S"},
        {"mean_speed_m_s", sp.mean, "m/s", "mean particle speed"},
        {"max_speed_m_s", sp.max, "m/s", "largest particle speed"},
        {"wall_band_fraction", ind.wall_band_fraction, "-", "material within the wall band"},
        {"wall_coverage", ind.wall_coverage, "-", "fraction of wall sectors holding material"},
        {"above_centre_fraction", ind.above_centre_fraction, "-", "material above the centre"},
        {"airborne_fraction", ind.airborne_fraction, "-", "material in free flight"},
        {"corotation", ind.corotation, "-", "bed angular momentum / solid-body rotation's"},
        {"relative_speed_m_s", ind.relative_speed, "m/s", "mean speed in the drum's frame"},
        {"wall_slip", ind.wall_slip, "-", "1 − speed of the material on the wall / the wall's"},
    };
    // Kept per frame for the post-equilibrium statistics (a few hundred numbers per frame).
    Sample smp;
    smp.time = frame.time;
    smp.angle = angle;
    smp.tilt = tilt;
    smp.area = a;
    smp.regime = ind;
    smp.regime.airborne.clear();
    smp.surface.assign(bins_, nan);
    for (std::size_t i = 0; i < m.surface.x.size(); ++i) {
      const auto b =
          std::min(bins_ - 1, static_cast<std::size_t>((m.surface.x[i] + s_.radius) / bin_width_));
      smp.surface[b] = m.surface.y[i];
    }
    smp.grid = grid_template_;
    smp.grid.add(frame, ranks);
    samples_.push_back(std::move(smp));
    return m;
  }

  std::vector<Quantity> summary() const override {
    if (samples_.empty()) return {};
    const Stats st = stats();
    const RegimeEvidence ev = evidence(st);
    const RegimeResult reg = classify_regime(ev, s_.angular_velocity);
    const RegimeIndicators& mi = ev.mean;
    std::vector<Quantity> out = {
        {"dynamic_angle_deg", st.angle, "deg", "mean after equilibrium (docs/measures.md sign)"},
        {"dynamic_angle_std_deg", st.angle_std, "deg", "std of the angle after equilibrium"},
        {"surface_tilt_deg", st.tilt, "deg", "mean atan(dS/dx) in the lab after equilibrium"},
        {"surface_std_m", st.surface_std, "m",
         "RMS over x of the std of S over the frames after equilibrium"},
        {"area_m2", st.area, "m^2", "mean material area after equilibrium"},
        {"equilibrium_time_s", st.equilibrium, "s",
         st.reached ? "angle steady within tolerance from here"
                    : "not detected: statistics over the last half of the frames"},
        {"equilibrium_reached", st.reached ? 1.0 : 0.0, "-", "1 if dynamic equilibrium detected"},
        {"averaged_frames", static_cast<double>(st.frames), "-", "frames after equilibrium"},
        {"bin_width_m", bin_width_, "m", "free-surface bin width"},
        {"regime_code", static_cast<double>(reg.regime), "-",
         "0 none, 1 slipping, 2 slumping, 3 rolling, 4 cascading, 5 cataracting, 6 centrifuging"},
        {"froude", froude(), "-", "ω² R / g, g = 9.81 m/s²"},
        {"wall_band_fraction", mi.wall_band_fraction, "-", "mean over the analysed frames"},
        {"wall_band_m", mi.band_width, "m", "wall band width"},
        {"wall_coverage", mi.wall_coverage, "-", "mean over the analysed frames"},
        {"above_centre_fraction", mi.above_centre_fraction, "-", "mean over the analysed frames"},
        {"airborne_fraction", mi.airborne_fraction, "-", "mean over the analysed frames"},
        {"corotation", mi.corotation, "-", "mean over the analysed frames"},
        {"relative_speed_m_s", mi.relative_speed, "m/s", "mean over the analysed frames"},
        {"wall_slip", mi.wall_slip, "-", "mean over the analysed frames"},
        {"quiet_fraction", ev.quiet_fraction, "-", "frames with the bed at rest in the drum"},
        {"surface_bend_deg", ev.surface_bend_deg, "deg", "mean surface: middle minus chord slope"},
        {"surface_bend_threshold_deg", ev.bend_threshold_deg, "deg", "cascading from here"},
    };
    // Without a free surface the angle, the band and the area measure nothing.
    if (!has_free_surface(reg.regime))
      for (auto& q : out)
        if (q.name == "dynamic_angle_deg" || q.name == "dynamic_angle_std_deg" ||
            q.name == "surface_tilt_deg" || q.name == "surface_std_m" || q.name == "area_m2")
          q.value = nan;
    return out;
  }

  std::vector<Label> summary_labels() const override {
    if (samples_.empty()) return {};
    const RegimeResult reg = classify_regime(evidence(stats()), s_.angular_velocity);
    return {{"regime", regime_name(reg.regime)}, {"regime_note", reg.note}};
  }

  std::vector<OutputFile> files() const override {
    if (samples_.empty()) return {};
    const Stats st = stats();
    const RegimeResult reg = classify_regime(evidence(st), s_.angular_velocity);
    std::string surf = fmt::format(
        "# drum free surface averaged over {} frames from t = {:.6g} s (drum-centred lab axes)\n"
        "# regime: {}: {}\n"
        "x_m,mean_y_m,std_y_m,frames\n",
        st.frames, samples_[st.first].time, regime_name(reg.regime), reg.note);
    for (std::size_t b = 0; b < bins_; ++b) {
      if (st.count[b] == 0) continue;
      surf += fmt::format("{:.6g},{:.6g},{:.6g},{}\n", -s_.radius + (b + 0.5) * bin_width_,
                          st.mean[b], st.std[b], st.count[b]);
    }
    VelocityGrid g = grid_template_;
    for (std::size_t k = st.first; k < samples_.size(); ++k) g.add(samples_[k].grid);
    return {{"drum_surface_mean.csv", surf}, {"drum_velocity_grid.csv", velocity_grid_csv(g)}};
  }

  void save_state(BinaryWriter& out) const override {
    out.tag("drum-measures-v2");
    out.put(bin_width_);
    out.put(largest_);
    out.put<std::uint64_t>(bins_);
    out.put<std::uint64_t>(samples_.size());
    for (const auto& smp : samples_) {
      out.put(smp.time);
      out.put(smp.angle);
      out.put(smp.tilt);
      out.put(smp.area);
      out.put(smp.surface);
      const RegimeIndicators& r = smp.regime;
      for (double v :
           {r.wall_band_fraction, r.wall_coverage, r.above_centre_fraction, r.airborne_fraction,
            r.corotation, r.relative_speed, r.wall_slip, r.band_width})
        out.put(v);
      smp.grid.save_state(out);
    }
  }

  void load_state(BinaryReader& in) override {
    in.expect_tag("drum-measures-v2");
    in.get(bin_width_);
    in.get(largest_);
    bins_ = static_cast<std::size_t>(in.get<std::uint64_t>());
    const auto n = in.get<std::uint64_t>();
    if (n > (std::uint64_t{1} << 24)) throw RunError("checkpoint is damaged: drum measures");
    samples_.assign(static_cast<std::size_t>(n), Sample{});
    for (auto& smp : samples_) {
      in.get(smp.time);
      in.get(smp.angle);
      in.get(smp.tilt);
      in.get(smp.area);
      in.get(smp.surface);
      if (smp.surface.size() != bins_) throw RunError("checkpoint is damaged: drum surface");
      RegimeIndicators& r = smp.regime;
      for (double* v :
           {&r.wall_band_fraction, &r.wall_coverage, &r.above_centre_fraction, &r.airborne_fraction,
            &r.corotation, &r.relative_speed, &r.wall_slip, &r.band_width})
        in.get(*v);
      smp.grid.load_state(in);
    }
  }

 private:
  struct Sample {
    double time = 0.0, angle = nan, tilt = nan, area = nan;
    std::vector<double> surface;  // per bin, NaN where empty
    RegimeIndicators regime;      // without the per-particle list
    VelocityGrid grid;
  };
  struct Stats {
    bool reached = false;
    double equilibrium = nan, angle = nan, angle_std = nan, tilt = nan, area = nan;
    double surface_std = nan;
    std::size_t first = 0, frames = 0;
    std::vector<double> mean, std;
    std::vector<int> count;
  };

  static double mean_of(const std::vector<double>& v) {
    double s = 0.0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) s += x, ++n;
    return n > 0 ? s / n : nan;
  }
  static double std_of(const std::vector<double>& v) {  // sample std (n − 1)
    const double m = mean_of(v);
    double s = 0.0;
    int n = 0;
    for (double x : v)
      if (std::isfinite(x)) s += (x - m) * (x - m), ++n;
    return n > 1 ? std::sqrt(s / (n - 1)) : nan;
  }

  Stats stats() const {
    Stats st;
    std::vector<double> t, ang;
    for (const auto& s : samples_) {
      t.push_back(s.time);
      ang.push_back(s.angle);
    }
    const auto te = equilibrium_time(t, ang, s_.equilibrium_window, s_.equilibrium_tolerance);
    st.reached = te.has_value();
    st.first = samples_.size() / 2;
    if (te) {
      st.equilibrium = *te;
      st.first = static_cast<std::size_t>(std::find(t.begin(), t.end(), *te) - t.begin());
    }
    st.frames = samples_.size() - st.first;
    std::vector<double> a, tl, ar;
    for (std::size_t k = st.first; k < samples_.size(); ++k) {
      a.push_back(samples_[k].angle);
      tl.push_back(samples_[k].tilt);
      ar.push_back(samples_[k].area);
    }
    st.angle = mean_of(a);
    st.angle_std = std_of(a);
    st.tilt = mean_of(tl);
    st.area = mean_of(ar);
    st.mean.assign(bins_, nan);
    st.std.assign(bins_, nan);
    st.count.assign(bins_, 0);
    double var_sum = 0.0;
    int var_bins = 0;
    for (std::size_t b = 0; b < bins_; ++b) {
      std::vector<double> col;
      for (std::size_t k = st.first; k < samples_.size(); ++k)
        col.push_back(samples_[k].surface[b]);
      for (double y : col) st.count[b] += std::isfinite(y) ? 1 : 0;
      st.mean[b] = mean_of(col);
      st.std[b] = std_of(col);
      // The band is taken where the surface exists in every averaged frame.
      if (st.count[b] == static_cast<int>(st.frames) && std::isfinite(st.std[b])) {
        var_sum += st.std[b] * st.std[b];
        ++var_bins;
      }
    }
    st.surface_std = var_bins > 0 ? std::sqrt(var_sum / var_bins) : nan;
    return st;
  }

  RegimeGeometry geometry() const { return {s_.radius, s_.angular_velocity, s_.fill_fraction}; }
  double froude() const { return s_.angular_velocity * s_.angular_velocity * s_.radius / 9.81; }

  /// The frame with the particles in free flight taken out of the surface: their x is made
  /// NaN, which the surface bins skip, so every per-particle array stays aligned.
  static ParticleFrame without_airborne(const ParticleFrame& f, const std::vector<char>& flying) {
    ParticleFrame out = f;
    out.fields.clear();
    for (std::size_t i = 0; i < out.size() && i < flying.size(); ++i)
      if (flying[i]) out.positions[i][0] = nan;
    return out;
  }

  /// The regime's evidence over the analysed frames (those of the statistics).
  RegimeEvidence evidence(const Stats& st) const {
    RegimeEvidence ev;
    ev.frames = static_cast<int>(st.frames);
    if (st.frames == 0) return ev;
    RegimeIndicators& m = ev.mean;
    double max_rel = 0.0;
    for (std::size_t k = st.first; k < samples_.size(); ++k) {
      const RegimeIndicators& r = samples_[k].regime;
      m.wall_band_fraction += r.wall_band_fraction;
      m.wall_coverage += r.wall_coverage;
      m.above_centre_fraction += r.above_centre_fraction;
      m.airborne_fraction += r.airborne_fraction;
      m.corotation += r.corotation;
      m.relative_speed += r.relative_speed;
      m.wall_slip += r.wall_slip;
      m.band_width = r.band_width;
      max_rel = std::max(max_rel, r.relative_speed);
    }
    const double n = static_cast<double>(st.frames);
    for (double* v : {&m.wall_band_fraction, &m.wall_coverage, &m.above_centre_fraction,
                      &m.airborne_fraction, &m.corotation, &m.relative_speed, &m.wall_slip})
      *v /= n;
    int quiet = 0;
    for (std::size_t k = st.first; k < samples_.size(); ++k)
      quiet += samples_[k].regime.relative_speed < kQuietSpeed * max_rel ? 1 : 0;
    ev.quiet_fraction = quiet / n;
    // The bend of the time-averaged surface, over the bins occupied in every analysed frame.
    std::vector<double> xs, ys;
    for (std::size_t b = 0; b < bins_; ++b)
      if (st.count[b] == static_cast<int>(st.frames)) {
        xs.push_back(-s_.radius + (b + 0.5) * bin_width_);
        ys.push_back(st.mean[b]);
      }
    ev.surface_bend_deg = surface_bend_deg(xs, ys, s_.angular_velocity, s_.fit_fraction);
    // Resolution: one largest grain of height at one end of the chord.
    const double chord = xs.size() >= 2 ? 0.9 * (xs.back() - xs.front()) : 0.0;
    const double resolution =
        chord > 0.0 ? std::atan(largest_ / chord) * 180.0 / std::numbers::pi : 90.0;
    ev.bend_threshold_deg = std::max(RegimeThresholds{}.bend_floor_deg, 3.0 * resolution);
    return ev;
  }

  DrumMeasureSettings s_;
  double largest_ = 0.0;  // largest particle diameter seen (m)
  double bin_width_ = 0.0;
  std::size_t bins_ = 0;
  VelocityGrid grid_template_;
  std::vector<Sample> samples_;
};

}  // namespace

std::unique_ptr<CaseMeasures> make_column_measures(const ColumnMeasureSettings& s) {
  return std::make_unique<ColumnMeasures>(s);
}

std::unique_ptr<CaseMeasures> make_drum_measures(const DrumMeasureSettings& s) {
  return std::make_unique<DrumMeasures>(s);
}

}  // namespace granflow
