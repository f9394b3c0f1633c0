// Profiles of SPEC §4 (what the paper plots) from coarse-grained fields on a
// y-z grid (fields.h5) and from the bodies of a snapshot series: layers and
// slices of the bed, column averages at positions A and B, y profiles over
// the middle layer, rod alignment theta_x and a Laguerre-cell packing
// fraction per body. Pure functions of arrays, and compute_profiles /
// write_profiles, which put them together for lsc-profiles.
// Layout of the output: docs/hdf5-schema.md, section "profiles.h5".
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "libcommon/config.hpp"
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

// Per-element mean, std and sem (mean_spread) over the window snapshots of
// equally long rows (a profile or a field per snapshot).
struct RowSpread {
  std::vector<Scalar> mean, std, sem;
};

// The inputs of compute_profiles: coarse-grained fields (kind "fields") and
// the snapshot series they came from (kind "snapshots"), both open; the paths
// name them in error messages.
struct ProfilesInput {
  h5::Group fields, snapshots;
  std::string fields_path, snapshots_path;
};

// laguerre_cell_volumes of voronoi.hpp (in its own library, lscvoronoi).
using CellVolumesFn = std::vector<Scalar> (*)(const std::vector<Vec3>& centres,
                                              const std::vector<Scalar>& radii, const Vec3& lo,
                                              const Vec3& hi, const std::array<bool, 3>& periodic);

struct ProfilesOptions {
  // Window snapshots (evenly spaced, snapshot 0 added) for the Laguerre
  // packing fraction; 0 = none.
  int voronoi_snapshots = 5;
  // The Laguerre cell volumes; nullptr when built without CGAL (no Laguerre
  // packing fraction).
  CellVolumesFn cell_volumes = nullptr;
};

// Everything of profiles.h5 but the provenance (see write_profiles). Series
// per snapshot k; A and B the columns at cfg.position_a / position_b over the
// middle layer; "start" = snapshot 0 (the filled state), "end" = the window.
struct Profiles {
  SceneConfig cfg;  // the config used (window included)
  std::string fields_path, snapshots_path;
  std::vector<Scalar> y_edges, z_edges, y_centres, z_centres;  // fields.h5's grid

  // layers and slices of the bed 0 .. H, H = bed height of snapshot 0
  Layers layers;
  MeanSpread bed_height_window;
  RowRange middle;
  std::array<RowRange, 3> slices;
  int column_A = 0, column_B = 0;

  // the averaging window
  std::vector<int64_t> window;  // snapshot indices

  // time series and their window statistics
  std::vector<Scalar> time, bed_height, pressure_A, pressure_B, phi_A, phi_B, theta_x_A,
      theta_x_B, band_width;  // theta_x [deg]
  std::vector<Vec3> stress_A, stress_B;  // sigma_xx, yy, zz
  std::vector<int64_t> rods_A, rods_B;
  MeanSpread w_pressure_A, w_pressure_B, w_phi_A, w_phi_B, w_theta_x_A, w_theta_x_B,
      w_band_width;
  std::array<MeanSpread, 3> w_stress_A, w_stress_B;  // xx, yy, zz

  // pressure at A, at B and delta_P = A - B of each slice j over the window
  std::array<MeanSpread, 3> slice_pressure_A, slice_pressure_B, slice_delta_P;

  // middle-layer profiles vs y; P0 = pressure at B at t = 0
  Scalar P0 = 0;
  std::vector<Scalar> pressure_start, phi_start, surface_start;
  RowSpread pressure_end, pressure_ratio_end, phi_end, surface_end;

  // the band fit of the window-averaged fields (fields.h5's /average/band)
  // and its statistics over the middle-layer rows that fit
  std::vector<Scalar> band_y_c, band_w;
  std::vector<int32_t> band_status;
  MeanSpread band_mean_width, band_mean_y_c;

  // fields over the window, flat [ny][nz]
  std::vector<Scalar> field_pressure_start;
  RowSpread field_pressure, field_phi;

  // Laguerre packing fraction at the snapshots voronoi_snapshots
  bool have_voronoi = false;
  std::string voronoi_reason;  // why not, when !have_voronoi
  Scalar z_top = 0;
  std::vector<int64_t> voronoi_snapshots, voronoi_bodies_A, voronoi_bodies_B;
  std::vector<Scalar> voronoi_phi_A, voronoi_phi_B;
  MeanSpread voronoi_window_phi_A, voronoi_window_phi_B;  // over those in the window
};

// The profiles of SPEC §4 with the config `cfg` (fields.h5's /config, the
// window possibly overridden). Checks that the fields and the series agree
// (grid, snapshot count and times); throws lsc::Error naming the file.
Profiles compute_profiles(const ProfilesInput& in, const SceneConfig& cfg,
                          const ProfilesOptions& opt);

// Writes the groups of profiles.h5 (grid, layers, positions, window,
// time_series, window_average, slices, profiles_y, band, field, voronoi) and
// the root attributes fields_file and snapshots_file under `out`; the
// provenance is the caller's.
void write_profiles(const h5::Group& out, const Profiles& p);

}  // namespace lsc
