// Shear-band fit (SPEC §3): at each height, the normalised x-velocity
// u(y) = v_x(y) / V0 is fitted to u(y) = -1/2 erf((y - y_c) / W) by
// Levenberg-Marquardt on (y_c, ln W) (so W stays positive), started from the
// zero crossing of u and W0 = sqrt(pi) * integral (1/2 - |u|) dy (exact for
// an erf profile), refined by a coarse scan of W.
#pragma once
#include <cstdint>
#include <vector>

#include "libcommon/base/types.hpp"

namespace lsc {

struct BandFitOptions {
  Scalar phi_min = 0.2;  // cells with phi below this are left out of a row's fit
  int min_points = 5;    // rows with fewer usable cells are skipped
  int max_iterations = 200;
  Scalar tolerance = 1e-10;  // relative step size and cost change that end the iteration
};

// Result of one fit. status: 0 = converged and determined by the data,
// 1 = skipped (too little material), 2 = not converged, 3 = converged but
// not determined by the data: W > 2 x the y span of the points or y_c more
// than W outside it (e.g. a flat profile before shearing, W -> infinity).
struct BandFit {
  Scalar y_c = 0, width = 0;  // [m]; NaN when skipped
  Scalar r2 = 0;              // 1 - SS_res / SS_tot
  Scalar rms = 0;             // sqrt(SS_res / n), in units of V0
  int points = 0, iterations = 0;
  bool fitted = false, converged = false;
  bool in_range = false;  // W <= 2 span and y_min - W <= y_c <= y_max + W
  int32_t status() const { return !fitted ? 1 : !converged ? 2 : in_range ? 0 : 3; }
};

// Fits u(y) = -1/2 erf((y - y_c) / W) to the points (y[i], u[i]). Needs at
// least 3 points with finite values (otherwise fitted = false).
BandFit fit_erf_profile(const std::vector<Scalar>& y, const std::vector<Scalar>& u,
                        const BandFitOptions& opt = {});

// One fit per z row of fields on a y-z grid: phi and vx are flat [ny][nz]
// (index iy * nz + iz), y the ny cell centres; u = vx / v0. Cells with
// phi < phi_min or a non-finite vx are left out; rows with fewer than
// min_points usable cells are skipped (fitted = false, status 1).
std::vector<BandFit> fit_band(const std::vector<Scalar>& y, int nz, const std::vector<Scalar>& phi,
                              const std::vector<Scalar>& vx, Scalar v0, const BandFitOptions& opt = {});

// Mean and standard deviation of W over the rows of status 0 whose centre z
// lies in [z_lo, z_hi] (e.g. the middle layer H/3 .. 2H/3); NaN if none.
struct BandWidth {
  Scalar mean = 0, stddev = 0;
  int rows = 0;
};
BandWidth mean_band_width(const std::vector<BandFit>& fits, const std::vector<Scalar>& z, Scalar z_lo,
                          Scalar z_hi);

}  // namespace lsc
