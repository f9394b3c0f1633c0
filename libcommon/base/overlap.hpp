// Exact overlap geometry for coarse-graining: the volume of a ball inside an
// axis-aligned box (also summed over periodic images) and the length of a
// segment inside a box. Closed forms only, no quadrature.
#pragma once
#include <array>

#include "libcommon/base/types.hpp"

namespace lsc {

// Volume of {x : |x - centre| <= radius} intersected with the box [lo, hi].
// Valid for every placement (ball inside the box, box inside the ball, centre
// on a face, edge or corner, tangency, thin boxes, tiny balls). Returns 0 for
// radius <= 0, for an empty or degenerate box (lo[i] >= hi[i] on some axis)
// and for a box that does not reach into the ball. The absolute error is a few
// ulps of (4/3) pi radius^3; a box entirely inside the ball is exact (its own
// volume). Volumes much smaller than the ball (slivers at the surface) are thus
// accurate to about 1e-16 * (4/3) pi radius^3 in absolute terms.
Scalar sphere_box_volume(const Vec3& centre, Scalar radius, const Vec3& lo, const Vec3& hi);

// Length of the part of the segment a -> b inside the closed box [lo, hi]
// (slab clipping). Returns 0 for an empty box (lo[i] > hi[i] on some axis).
Scalar segment_box_length(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi);

// Sum of sphere_box_volume over the periodic images centre + k * period[i] * e_i
// (k integer, on every axis i with periodic[i]; the other axes are not
// shifted), using only the images that can reach the box. Images of a ball
// larger than half a period overlap one another and are all counted, so the
// volumes over the cells of one period always add up to (4/3) pi radius^3.
// Throws lsc::Error if period[i] is not positive and finite on a periodic axis,
// if the box is not finite there, or if more than 10^6 images would be needed.
Scalar sphere_box_volume_periodic(const Vec3& centre, Scalar radius, const Vec3& lo, const Vec3& hi,
                                  const Vec3& period, const std::array<bool, 3>& periodic);

}  // namespace lsc
