#pragma once
// Contact geometry of two superquadric grains, and of one with a plane or the drum, in 3D
// (docs/dem.md "Shaped grains"); the 3D counterpart of superellipse_contact.hpp.
//
// Pairs: the midway point X of Podlozhnyuk, Pirker & Kloss (2017, Comp. Part. Mech. 4:101),
// where the two gauges are equal and their gradients opposite,
//   ∇G_i(X) + λ ∇G_j(X) = 0,  G_i(X) − G_j(X) = 0,  λ > 0,
// solved by Newton's method on (X, λ) (four unknowns) from the point of the centre line where
// G_i = G_j (exact for spheres), with a bounded step and a backtracking line search; where the
// Newton step fails (both grains nearly flat, the Jacobian near singular), Levenberg–Marquardt
// steps on the same residual take over. With gauges
// (degree-one homogeneous) the midway point is where the grains, scaled by k = G_i(X) = G_j(X)
// about their centres, touch: they overlap iff k < 1. The normal n (from j to i) is the common
// direction of the gradients at X; each grain's contact point is where the line X + t n leaves it
// towards the other, and the overlap δ is the length between the two (R_i + R_j − |x_i − x_j|
// for spheres).
// A Newton solve that does not converge falls back to a search for the same point, built on
// convexity alone: k = |d| / min h_M(u) over the plane u·d = |d| (d = x_j − x_i,
// h_M(u) = h_i(u) + h_j(−u) the support function of the Minkowski difference, convex), and X
// where max(G_i, G_j) is least on the common tangent plane of the scaled grains (convex too);
// both by nested golden sections after a sampling of directions. It is some hundred times
// slower, and always defined.
#include <array>

#include "granflow/core/vec.hpp"
#include "granflow/dem/shape/quaternion.hpp"
#include "granflow/dem/shape/superquadric.hpp"
#include "granflow/dem/shape/warm_start.hpp"

namespace granflow::dem {

/// A superquadric grain placed in the world: centre and orientation (body → world).
struct PlacedGrain {
  const Superquadric* shape;
  Vec3 centre;
  Quaternion orientation;
};

/// What the contact solve found (for both pairs and planes).
struct GrainContact {
  bool touching = false;
  Vec3 normal{};          // unit, from the partner (j or the plane) into grain i
  double overlap = 0.0;   // δ > 0 when touching
  Vec3 arm_i{}, arm_j{};  // contact point on each grain minus its centre (arm_j: pairs only)
  double scale_k = 0.0;   // the scaling k at which the grains touch (pairs; 0: rejected early)
  int iterations = 0;     // Newton iterations (0: quick rejection or converged at the start)
  bool fallback = false;  // Newton did not converge; the search was used
  bool resolved = true;   // false: neither solve converged (the contact is skipped)
};

/// The contact of grains i and j (symmetric: swapping them gives the same points and the
/// opposite normal, to the solver's tolerance). `warm`, if given, is the pair's warm
/// start (warm_start.hpp: z = (X − x̄, s)): Newton starts from it, and it is updated (zeroed
/// when the grains are rejected or Newton fails).
GrainContact superquadric_pair_contact(const PlacedGrain& i, const PlacedGrain& j,
                                       WarmStart* warm = nullptr);

/// The same, by the search alone (the fallback; tests compare the two).
GrainContact superquadric_pair_contact_by_search(const PlacedGrain& i, const PlacedGrain& j);

/// The scaling k at which the grains touch (k < 1: they overlap), by the search's first stage.
double superquadric_touching_scale(const PlacedGrain& i, const PlacedGrain& j);

/// Whether the grains' bounding boxes ([−a, a] × [−b, b] × [−c, c] in each body frame), each
/// enlarged by margin/2 on every side, are apart along one of the 15 separating axes of two boxes
/// (a test that can miss a separation, never invent one).
bool superquadric_boxes_apart(const PlacedGrain& i, const PlacedGrain& j, double margin = 0.0);

/// Grain i against a plane through `point` with unit `normal` towards the grain: exact, from the
/// support point in direction −normal.
GrainContact superquadric_plane_contact(const PlacedGrain& i, const Vec3& point,
                                        const Vec3& normal);

/// Grain i inside the cylinder of `radius` about the z axis (the drum): the point of the grain
/// farthest from the axis in the x–y plane (farthest_from_axis.hpp), the overlap its distance
/// from the axis − radius, the normal minus the radial unit vector there (in x–y). `iterations`
/// and `fallback` say how the search went; `resolved` false: a non-finite support point.
GrainContact superquadric_cylinder_contact(const PlacedGrain& i, double radius);

}  // namespace granflow::dem
