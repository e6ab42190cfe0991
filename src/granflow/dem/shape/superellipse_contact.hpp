#pragma once
// Contact geometry of two superellipse grains, and of one with a plane or the drum
// (docs/dem.md "Shaped grains").
//
// Pairs: the midway point X of Podlozhnyuk, Pirker & Kloss (2017, Comp. Part. Mech. 4:101),
// where the two gauges are equal and their gradients opposite,
//   ∇G_i(X) + λ ∇G_j(X) = 0,  G_i(X) − G_j(X) = 0,  λ > 0,
// solved by Newton's method from the point of the centre line where G_i = G_j (exact for
// circles), with a bounded step and a backtracking line search. With gauges (degree-one
// homogeneous) the midway point is where the sections, scaled by k = G_i(X) = G_j(X) about
// their centres, touch: the grains overlap iff k < 1. The normal n (from j to i) is ∇G_j/|∇G_j|
// at X; each grain's contact point is where the line X + t n leaves it towards the other, and
// the overlap δ is the length between the two (R_i + R_j − |x_i − x_j| for circles).
// A Newton solve that does not converge falls back to a search for the same point: k as the
// largest u·(x_j − x_i) / (h_i(u) + h_j(−u)) over directions u (h the support functions;
// sampled, then golden section), and X where max(G_i, G_j) is least on the common tangent line
// of the scaled sections (golden section on a convex function): some hundred times slower,
// and always defined.
#include <array>
#include <cstdint>

#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/superellipse.hpp"
#include "granflow/dem/shape/warm_start.hpp"

namespace granflow::dem {

/// A superellipse grain placed in the world: centre and orientation (body → world).
struct PlacedSection {
  const Superellipse* shape;
  Vec2 centre;
  Turn2 turn;
  PlacedSection(const Superellipse* s, const Vec2& x, double angle)
      : shape(s), centre(x), turn(angle) {}
  PlacedSection(const Superellipse* s, const Vec2& x, const Turn2& t)
      : shape(s), centre(x), turn(t) {}
};

/// What the contact solve found (for both pairs and walls).
struct SectionContact {
  bool touching = false;
  Vec2 normal{};          // unit, from the partner (j or the wall) into grain i
  double overlap = 0.0;   // δ > 0 when touching
  Vec2 arm_i{}, arm_j{};  // contact point on each grain minus its centre (arm_j: pairs only)
  int iterations = 0;     // Newton iterations (0 also where the start already solves it)
  bool rejected = false;  // pairs: apart by the bounding circles or boxes, no solve made
  bool fallback = false;  // Newton did not converge; the search was used
  bool resolved = true;   // false: neither solve converged (the contact is skipped)
};

/// The contact of grains i and j (symmetric: swapping them gives the same point and opposite
/// normal to round-off). `warm`, if given, is the pair's warm start (warm_start.hpp: z = (X − x̄,
/// s, k), k the gauges' value at X): Newton starts from it and it is updated (zeroed when the
/// grains do not touch).
SectionContact section_pair_contact(const PlacedSection& i, const PlacedSection& j,
                                    WarmStart* warm = nullptr);

/// The same, by the search alone (the fallback; tests compare the two).
SectionContact section_pair_contact_by_search(const PlacedSection& i, const PlacedSection& j);

/// Grain i against a plane through `point` with unit `normal` towards the grain: exact, from the
/// support point in direction −normal.
SectionContact section_plane_contact(const PlacedSection& i, const Vec2& point, const Vec2& normal);

/// Grain i inside a circle of `radius` about the origin (the drum): the point of the grain
/// farthest from the axis (farthest_from_axis.hpp: the support point in the direction of its own
/// radius, the global maximum among several); `iterations` and `fallback` say how the search went.
SectionContact section_circle_contact(const PlacedSection& i, double radius);

}  // namespace granflow::dem
