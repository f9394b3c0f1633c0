// Laguerre (radical / power Voronoi) cells of spheres: a packing measure
// independent of contact detection, computed with CGAL's regular triangulation.
#pragma once
#include <array>
#include <vector>

#include "libcommon/base/types.hpp"

namespace lsc {

// Volume of the Laguerre (radical Voronoi) cell of each sphere, clipped to
// the box [lo, hi] on non-periodic axes; periodic axes use images.
// Centres outside [lo, hi) on a periodic axis are wrapped; a sphere hidden in
// the power diagram (no cell) gets volume 0. The volumes sum to the box volume.
// Throws lsc::Error on NaN/inf input, a negative radius, mismatched sizes, an
// empty box or a centre outside the box on a non-periodic axis.
std::vector<Scalar> laguerre_cell_volumes(const std::vector<Vec3>& centres, const std::vector<Scalar>& radii,
                                          const Vec3& lo, const Vec3& hi,
                                          const std::array<bool, 3>& periodic);

}  // namespace lsc
