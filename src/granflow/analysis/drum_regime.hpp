#pragma once
// The rotating drum's flow regime (Mellmann 2001, Powder Technol. 118:251): slipping, slumping,
// rolling, cascading, cataracting or centrifuging, named from what each frame shows (where the
// grains are, how they move against the wall, whether they fly) rather than from the Froude
// number. Criteria, thresholds and their reasons: docs/measures.md "Flow regime".
#include <string>
#include <vector>

#include "granflow/core/frame.hpp"
#include "granflow/core/rank_reduction.hpp"

namespace granflow {

struct RegimeGeometry {
  double radius = 0.125;          // drum radius R (m), centred at the origin
  double angular_velocity = 0.0;  // ω (rad/s), counter-clockwise positive
  double fill_fraction = 0.2;     // bulk area fraction of the drum the material fills
};

/// The thickness of the ring the fill makes when centrifuged, R (1 − √(1 − f)).
double ring_thickness(const RegimeGeometry& g);

/// What one frame shows. Fractions are weighted by particle size (extent^dimension: area in
/// 2D, volume in 3D), so they are fractions of the material, not of the particle count.
struct RegimeIndicators {
  double wall_band_fraction = 0.0;     // material whose outer edge lies within the wall band
  double wall_coverage = 0.0;          // fraction of the wall's sectors holding band material
  double above_centre_fraction = 0.0;  // material whose centre lies above the drum's centre
  double airborne_fraction = 0.0;      // material in free flight (see `airborne`)
  double corotation = 0.0;             // bed's angular momentum / that of solid-body rotation at ω
  double relative_speed = 0.0;  // mean |v − ω ẑ × r| (m/s): speed in the drum's turning frame
  double wall_slip = 0.0;  // 1 − ⟨v_θ⟩ / ⟨ω r⟩ over the material touching the wall (see below)
  double band_width = 0.0;      // the wall band used (m)
  double largest_extent = 0.0;  // the largest particle extent (m), over every process's part
  std::vector<char> airborne;   // per particle: 1 if in free flight
};

/// Wall band: max(2 × ring thickness, 2 × the largest particle diameter) — a centrifuged ring,
/// thicker at the bottom where gravity adds to the centrifugal push, stays within it.
/// Free flight: nothing (another particle's surface, the wall) within one own diameter of the
/// particle's surface — farther than the gaps of a dense or dilated flowing layer.
/// Touching the wall: a gap to it of at most half the particle's half-extent (DEM contacts
/// overlap; SPH particles keep about a third of theirs from the boundary particles). wall_slip is 0
/// where that material turns with the wall, 1 where it stands still; NaN where none touches or ω =
/// 0.
/// `ranks` combines the frame's parts on the processes of a distributed run.
RegimeIndicators regime_indicators(const ParticleFrame& frame, const RegimeGeometry& g,
                                   const RankReduction& ranks = whole_system());

/// True if the frame is a ring covering the wall (wall_coverage and wall_band_fraction both
/// >= kRingFraction): no free surface to measure.
bool is_ring(const RegimeIndicators& ind);
inline constexpr double kRingFraction = 0.9;

enum class Regime { none, slipping, slumping, rolling, cascading, cataracting, centrifuging };
/// Lower-case name, as in summary.json ("rolling", ...).
std::string regime_name(Regime r);
/// True for the regimes with a bed and a free surface to measure (all but centrifuging, none).
bool has_free_surface(Regime r);

/// The indicators averaged over the analysed frames, and the two that need the whole window.
struct RegimeEvidence {
  RegimeIndicators mean;          // per-frame indicators averaged (airborne list unused)
  double quiet_fraction = 0.0;    // frames whose relative speed is below kQuietSpeed × window max
  double surface_bend_deg = 0.0;  // slope of the mean surface's middle minus its end chord's
  double bend_threshold_deg = 0.0;
  int frames = 0;
};

struct RegimeThresholds {
  double ring = kRingFraction;   // centrifuging: coverage and band fraction
  double slip = 0.9;             // slipping: wall_slip at or above (the wall slides under the bed)
  double airborne = 0.02;        // cataracting: material in free flight at or above
  double quiet = 0.2;            // slumping: quiet frames at or above (flow is intermittent)
  double bend_floor_deg = 10.0;  // cascading: bend at or above max(floor, 3 × resolution)
};
inline constexpr double kQuietSpeed = 0.25;

struct RegimeResult {
  Regime regime = Regime::none;
  std::string note;  // which criterion decided, with its numbers
};

/// The decision, in this order: centrifuging, slipping, cataracting, slumping, cascading,
/// rolling (each test assumes the earlier ones failed). ω = 0 or no frames: none.
RegimeResult classify_regime(const RegimeEvidence& e, double angular_velocity,
                             const RegimeThresholds& t = {});

/// Bend of a surface (x ascending, NaN where empty): the signed angle (as dynamic_angle_deg)
/// of the line fitted to its middle `fit_fraction` of the x extent minus that of the chord
/// between its heights at the ends of the middle 90 % of the extent. A flat or uniformly
/// curved (parabolic) surface has none; the S of a cascading bed, steeper in the middle than
/// at its ends, has a positive bend. NaN with fewer than 4 points.
double surface_bend_deg(const std::vector<double>& x, const std::vector<double>& y,
                        double angular_velocity, double fit_fraction);

}  // namespace granflow
