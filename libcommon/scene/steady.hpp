// When the monitored series of a shear run became stationary (MSER of
// statistics.hpp), for the report (lsc-profiles) and for stopping a shear
// once it has been steady long enough (lsc-shear, shear.stop_steady_strain).
#pragma once
#include <string>
#include <vector>

#include "libcommon/base/statistics.hpp"
#include "libcommon/io/schema.hpp"

namespace lsc {

// Each series' first steady time (NaN: not steady yet); steady_from is the
// latest of them, NaN if any is not steady.
struct SteadyState {
  std::vector<std::string> names;
  std::vector<Scalar> from;
  Scalar steady_from = kNaN;
  // MSER of x(t): batches of 5 samples from 100 samples up, else single ones.
  void add(const std::string& name, const std::vector<Scalar>& t, const std::vector<Scalar>& x);
};

// The shear force of the walls on the bed, positive when the walls drag
// it along their motion: the mean of the +x force of the lower wall (moving
// +x) and the -x force of the upper wall on the particles [N]. The series
// store the forces on the walls, hence the signs.
std::vector<Scalar> wall_shear_force(const Series& se);
// The same for one pair of wall forces (lower: the wall at y < 0).
inline Scalar wall_shear_force(const Vec3& lower, const Vec3& upper) { return 0.5 * (upper.x() - lower.x()); }

// The per-step series of a shear: kinetic energy, contacts, wall shear force.
SteadyState steady_state_of(const Series& se);

}  // namespace lsc
