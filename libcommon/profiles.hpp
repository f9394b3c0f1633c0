// Profiles of SPEC §4 (what the paper plots) from coarse-grained fields on a
// y-z grid (fields.h5) and from the bodies of a snapshot series: layers and
// slices of the bed, column averages at positions A and B, y profiles over
// the middle layer, rod alignment theta_x and a Laguerre-cell packing
// fraction per body. Pure functions of arrays; lsc-profiles wires them.
// Layout of the output: docs/hdf5-schema.md, section "profiles.h5".
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "libcommon/h5.hpp"
#include "libcommon/state.hpp"
#include "libcommon/types.hpp"

namespace lsc {

inline constexpr Scalar kProfilesNaN = std::numeric_limits<Scalar>::quiet_NaN();

// Mean and spread of a sample (NaN entries left out): std = population
// standard deviation (1/n, as fields.h5), sem = standard error of the mean
// = sample std / sqrt(n) = std / sqrt(n - 1). NaN mean for n = 0, NaN sem
// for n < 2. Snapshots of a window are correlated in time, so sem is a
// lower bound of the true uncertainty.
struct MeanSpread {
  Scalar mean = kProfilesNaN, std = kProfilesNaN, sem = kProfilesNaN;
  int64_t n = 0;
};
MeanSpread mean_spread(const std::vector<Scalar>& v);

// The bed 0..H cut into three equal layers (layer_edges = 0, H/3, 2H/3, H)
// and the middle layer cut into three equal slices j = 1, 2, 3 (slice_edges
// = H/3, 4H/9, 5H/9, 2H/3, bottom to top).
struct Layers {
  Scalar H = 0;
  std::array<Scalar, 4> layer_edges{}, slice_edges{};
  Scalar slice_centre(int j) const { return 0.5 * (slice_edges[j] + slice_edges[j + 1]); }
};
Layers make_layers(Scalar H);

// Index of the grid column containing y: y_edges[i] <= y < y_edges[i + 1]
// (y equal to the last edge belongs to the last column). Throws lsc::Error
// when y lies outside the grid.
int column_of(const std::vector<Scalar>& y_edges, Scalar y);

// Contiguous grid rows: first .. first + count - 1.
struct RowRange {
  int first = 0, count = 0;
};
// The rows whose centre lies in [lo, hi). When no centre does (a band
// thinner than a cell), the one row containing (lo + hi) / 2. count = 0 only
// when that point lies outside the grid too.
RowRange rows_between(const std::vector<Scalar>& z_edges, Scalar lo, Scalar hi);

// Mean of component `comp` of a flat field f[(iy * nz + iz) * stride + comp]
// over the rows of column iy (equal weights: the cells have one volume);
// NaN entries are left out; NaN when none is left.
Scalar column_mean(const std::vector<Scalar>& f, int nz, int iy, RowRange rows, int stride = 1,
                   int comp = 0);
// column_mean of every column iy = 0 .. ny - 1: the profile <f>_z(y).
std::vector<Scalar> layer_profile(const std::vector<Scalar>& f, int ny, int nz, RowRange rows,
                                  int stride = 1, int comp = 0);

// Free-surface height of each column: the bed-height definition of
// coarsegrain.hpp (bed_height(z, phi)) applied to the column's phi(z) - the
// highest z where phi is at least half the column's bulk value, linearly
// interpolated. phi is flat [ny][nz]; NaN for an empty column.
std::vector<Scalar> surface_profile(const std::vector<Scalar>& z_centres, int ny,
                                    const std::vector<Scalar>& phi);

// Rod axis p = q * (0, 0, 1) (rods are chains along their body z axis) and
// its angle to the shear direction x, theta_x = arccos(|p . x|) in [0, pi/2]
// radians.
Vec3 rod_axis(const Quat& q);
Scalar theta_x(const Quat& q);

// An axis-aligned selection of body centres in y and z (all x).
struct Selection {
  Scalar y_lo = 0, y_hi = 0, z_lo = 0, z_hi = 0;
  bool contains(const Vec3& x) const {
    return x.y() >= y_lo && x.y() < y_hi && x.z() >= z_lo && x.z() < z_hi;
  }
};

// theta_x [rad] over the rods (dynamic bodies of more than one sphere) whose
// centre x[b] lies in the selection; n = 0 and NaN when there is none (and
// always for spheres, AR = 1).
MeanSpread mean_theta_x(const std::vector<Vec3>& x, const std::vector<Quat>& q,
                        const std::vector<int32_t>& count, const std::vector<uint8_t>& kinematic,
                        const Selection& sel);

// Input of laguerre_cell_volumes for one state: every sphere (walls included,
// so the cells of the particles next to a wall are bounded by the wall
// spheres' cells) whose centre lies below z_top; the box is periodic in x
// (the domain's x range) and spans, in y and z, the spheres' centres padded
// by the largest radius, with its top at z_top (the cells of the spheres at
// the free surface, unbounded above, are clipped there). sphere[i] is the
// state's index of entry i.
struct VoronoiInput {
  std::vector<Vec3> centres;
  std::vector<Scalar> radii;
  std::vector<int32_t> sphere;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  std::array<bool, 3> periodic{true, false, false};
};
VoronoiInput voronoi_input(const State& s, Scalar z_top);

// Per-body packing fraction V_body / V_cell, V_body the volume of the body's
// spheres, V_cell the sum of the Laguerre cells of its spheres (cell_volumes
// in the order of `in`). NaN for wall bodies and for bodies with a sphere
// left out of `in` or with an empty cell.
std::vector<Scalar> body_packing_fractions(const State& s, const VoronoiInput& in,
                                           const std::vector<Scalar>& cell_volumes);

// Mean of per-body values over the dynamic bodies whose centre lies in the
// selection (NaN values left out).
MeanSpread mean_over_bodies(const std::vector<Scalar>& value, const std::vector<Vec3>& x,
                            const std::vector<uint8_t>& kinematic, const Selection& sel);

// Row k (along the first dimension) of a float64 dataset of any rank, e.g.
// one snapshot (ny * nz * 9 values) of fields.h5's /snapshots/stress.
// Throws lsc::Error naming the file and dataset.
std::vector<Scalar> read_row(const h5::Group& g, const std::string& name, hsize_t k);

}  // namespace lsc
