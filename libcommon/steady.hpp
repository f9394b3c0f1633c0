// When the monitored series of a shear run became stationary (MSER of
// statistics.hpp), for the report (lsc-profiles) and for stopping a shear
// once it has been steady long enough (lsc-shear, shear.stop_steady_strain).
#pragma once
#include <string>
#include <vector>

#include "libcommon/schema.hpp"
#include "libcommon/statistics.hpp"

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

// The shear force of the walls on the bed: the mean of the lower wall's +x
// force and the upper wall's -x force [N].
std::vector<Scalar> wall_shear_force(const Series& se);

// The per-step series of a shear: kinetic energy, contacts, wall shear force.
SteadyState steady_state_of(const Series& se);

}  // namespace lsc
