// Profiles of SPEC §4 (what the paper plots) from coarse-grained fields on a
// y-z grid (fields.h5) and from the bodies of a snapshot series: layers and
// slices of the bed, column averages at positions A and B, y profiles over
// the middle layer, rod alignment theta_x and a Laguerre-cell packing
// fraction per body. Pure functions of arrays, and compute_profiles, which
// puts them together for lsc-profiles. Reading fields.h5 and the snapshot
// series, and writing profiles.h5 and summary.json: profiles_file.hpp.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "libcommon/base/statistics.hpp"
#include "libcommon/base/types.hpp"
#include "libcommon/engine/state.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/steady.hpp"

namespace lsc {

inline constexpr Scalar kProfilesNaN = kNaN;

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
Scalar column_mean(const std::vector<Scalar>& f, int nz, int iy, RowRange rows, int stride = 1, int comp = 0);
// column_mean of every column iy = 0 .. ny - 1: the profile <f>_z(y).
std::vector<Scalar> layer_profile(const std::vector<Scalar>& f, int ny, int nz, RowRange rows, int stride = 1,
                                  int comp = 0);

// Free-surface height of each column: the bed-height definition of
// shear_cell.hpp (bed_height(z, phi)) applied to the column's phi(z) - the
// highest z where phi is at least half the column's bulk value, linearly
// interpolated. phi is flat [ny][nz]; NaN for an empty column.
std::vector<Scalar> surface_profile(const std::vector<Scalar>& z_centres, int ny,
                                    const std::vector<Scalar>& phi);

// The angle of a body's axis p = body_axis(q) (particle_template.hpp) to
// the shear direction x, theta_x = arccos(|p . x|) in [0, pi/2] radians.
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

// A column of the grid: the y interval [lo, hi) = centre -+ width / 2 and
// the grid columns it covers, each weighted by the fraction of its width
// inside. Throws lsc::Error when the interval leaves the grid or the width
// is not positive.
struct Column {
  Scalar lo = 0, hi = 0;
  std::vector<int> iy;
  std::vector<Scalar> w;
};
Column make_column(const std::vector<Scalar>& y_edges, Scalar centre, Scalar width);

// Overlap-weighted mean of component `comp` of a flat field
// f[(iy * nz + iz) * stride + comp] over the cells of the column and rows
// (NaN cells left out; NaN when none is left).
Scalar column_mean(const std::vector<Scalar>& f, int nz, const Column& col, RowRange rows, int stride = 1,
                   int comp = 0);

// The spread between columns of one width that tile the bed between B's
// columns: centres position_a + k width, each tile clear of B's columns at
// -+position_b (edges within them), each the overlap-weighted mean of a
// profile <f>_z(y) on the grid y_edges. In the filled bed (before any
// shear) every tile is another sample of what the column at A holds, so
// the tiles' sample standard deviation (MeanSpread::sem * sqrt(n)) is the
// error of A's value at t = 0 as a prediction of another fill's.
MeanSpread tile_spread(const std::vector<Scalar>& y_edges, const std::vector<Scalar>& profile,
                       const SceneConfig& cfg);

// One position's values in one snapshot, over the middle layer: pressure,
// packing fraction, the normal stresses, theta_x [deg] of the rods whose
// centre lies in the column (and their number), and the pressure of each
// slice.
struct PositionSample {
  Scalar pressure = kProfilesNaN, phi = kProfilesNaN, theta_x = kProfilesNaN;
  Vec3 stress = Vec3::Constant(kProfilesNaN);
  int64_t rods = 0;
  std::array<Scalar, 3> slice_pressure{kProfilesNaN, kProfilesNaN, kProfilesNaN};
};

// The bed's layers with the grid rows of the middle layer and of its three
// slices (make_layers, rows_between), from the filling height H.
struct BedGeometry {
  Layers layers;
  RowRange middle;
  std::array<RowRange, 3> slices;
};
BedGeometry bed_geometry(Scalar H, const std::vector<Scalar>& z_edges);

// One snapshot's fields, flat [ny][nz] (stress [ny][nz][9]), with the body
// centres and orientations.
struct FieldsFrame {
  const std::vector<Scalar>&P, &phi, &S;
  const std::vector<Vec3>& x;
  const std::vector<Quat>& q;
};
// The sample of the column `col` over the middle layer (slice pressures over
// the slices; theta_x of the rods of `st` whose centre lies in the column
// and the middle layer).
PositionSample sample_position(const FieldsFrame& f, int nz, const Column& col, const BedGeometry& bed,
                               const State& st);
// B: the union of the two mirror columns (equal weights; the rods of both).
PositionSample union_of(const PositionSample& a, const PositionSample& b);

// The time series of one position.
struct PositionSeries {
  std::vector<Scalar> pressure, phi, theta_x;
  std::vector<Vec3> stress;
  std::vector<int64_t> rods;
  std::array<std::vector<Scalar>, 3> slice_pressure;
  void push(const PositionSample& s);
  std::vector<Scalar> stress_component(int a) const;
};

// Window averages of one position (docs/statistics.md): for B the time
// statistics of the two-sided series plus the spread between its sides.
struct PositionWindow {
  Estimate pressure, phi, theta_x, rods;
  std::array<Estimate, 3> stress, slice_pressure;
};

// One snapshot's fields, flat [ny][nz] (stress [ny][nz][9]), and bodies.
struct FieldsSnapshot {
  std::vector<Scalar> P, phi, S;
  std::vector<Vec3> x;
  std::vector<Quat> q;
  FieldsFrame view() const { return {P, phi, S, x, q}; }
};

// What compute_profiles works on, as arrays: the grid, per snapshot the
// time, bed height and band width, the band fit and velocity of the window
// average, the series' initial state and per-step series, and each
// snapshot's fields and bodies on demand (all of them at once would not fit
// a small memory). read_profiles_data (profiles_file.hpp) fills it from
// fields.h5 and the snapshot series and checks that they agree; the paths
// name them in error messages.
struct ProfilesData {
  std::string fields_path, snapshots_path;
  std::vector<Scalar> y_edges, z_edges, y_centres, z_centres;
  std::vector<Scalar> time, bed_height, band_width;  // per snapshot
  std::vector<Scalar> band_y_c, band_w;              // /average/band, per row
  std::vector<int32_t> band_status;
  std::vector<Scalar> velocity;  // /average/v, flat [ny][nz][3]
  State initial;
  Series series;
  std::function<FieldsSnapshot(std::size_t k)> frame;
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

// Everything of profiles.h5 but the provenance (write_profiles, profiles_file.hpp). Series
// per snapshot k; A the column at cfg.position_a, B the two columns at
// -+cfg.position_b (B_minus, B_plus; B their union), all over the middle
// layer; "start" = snapshot 0 (the filled state), "end" = the window.
struct Profiles {
  SceneConfig cfg;  // the config used (window included)
  std::string fields_path, snapshots_path;
  std::vector<Scalar> y_edges, z_edges, y_centres, z_centres;  // fields.h5's grid

  // layers and slices of the bed 0 .. H, H = bed height of snapshot 0
  BedGeometry bed;
  MeanSpread bed_height_window;
  Column col_A, col_Bm, col_Bp;
  Column col_Wm, col_Wp;  // the wide B, -outer .. -inner and inner .. outer

  // the averaging window
  std::vector<int64_t> window;  // snapshot indices

  // time series
  std::vector<Scalar> time, bed_height, band_width;
  PositionSeries A, B, Bm, Bp;
  PositionSeries W, Wm, Wp;  // the wide B: both sides, each side

  // window averages (Estimate: mean, se, se_time, se_space, tau_int, n)
  PositionWindow wA, wB;
  std::array<Estimate, 3> delta_P, delta_P_start;  // per slice, A - B
  Estimate delta_phi, sigma_yy_minus_xx_A, sigma_zz_minus_xx_A, band_width_w;
  Estimate theta_x_B_change;  // theta_x at B: window minus snapshot 0 [deg]
  // Per-snapshot pairs of this run (their covariance kept): the middle
  // layer's P_A - P_B and P_A / P_B - 1 (ratio of the window means, its
  // error from the linearised series); the lateral stress ratio K =
  // (sigma_xx + sigma_yy) / (2 sigma_zz) per snapshot at A and B and K_A -
  // K_B; the drops P_j - P_{j+1} between adjacent slices at A and B;
  // sigma_zz at A in the window minus its value in the filled bed, the
  // latter's error from the tiles of the filled bed (tile_spread; none for
  // a profiles file written before /profiles_y/sigma_zz_start).
  Estimate p_excess_mid, p_ratio_excess, k_A, k_B, k_A_minus_B, sigma_zz_A_change;
  Estimate sigma_zz_A_start;
  // The same differences in the filled bed (snapshot 0, with B's mirror
  // term): what the fill had, against what the shear made.
  Estimate p_excess_mid_start, k_A_minus_B_start, delta_phi_start;
  std::array<Estimate, 2> slice_drop_A, slice_drop_B;
  // The free surface at A minus B's at the end (window means per y,
  // independent errors) [m].
  Estimate surface_drop_A;
  // Against the wide B: its pressure, the middle layer's P_A - P_W and
  // P_A / P_W - 1, and per slice A - W.
  Estimate p_W, p_excess_mid_wide, p_ratio_excess_wide;
  std::array<Estimate, 3> delta_P_wide;
  SteadyState steady;

  // middle-layer profiles vs y; P0 = pressure at B at t = 0
  Scalar P0 = 0;
  std::vector<Scalar> pressure_start, phi_start, surface_start, sigma_zz_start;
  std::vector<Estimate> pressure_end, pressure_ratio_end, phi_end, surface_end;

  // the band fit of the window-averaged fields (fields.h5's /average/band)
  // and its statistics over the middle-layer rows that fit
  std::vector<Scalar> band_y_c, band_w;
  std::vector<int32_t> band_status;
  MeanSpread band_mean_width, band_mean_y_c;

  // the per-step series of the shear (sheared.h5's /series) and the number
  // of particles, for the series figure of each case
  Series series;
  int64_t particles = 0;

  // window-mean v_x(y) / V0 at the rows of the slice centres (fields.h5's
  // /average/v), [3][ny], with the band fit of those rows
  std::array<int, 3> velocity_rows{};
  std::vector<Scalar> velocity_x;  // flat [3][ny]

  // fields over the window, flat [ny][nz]
  std::vector<Scalar> field_pressure_start, field_pressure, field_pressure_std, field_phi;

  // Laguerre packing fraction at the snapshots voronoi_snapshots
  bool have_voronoi = false;
  std::string voronoi_reason;  // why not, when !have_voronoi
  Scalar z_top = 0;
  std::vector<int64_t> voronoi_snapshots, voronoi_bodies_A, voronoi_bodies_B;
  std::vector<Scalar> voronoi_phi_A, voronoi_phi_B;
  MeanSpread voronoi_window_phi_A, voronoi_window_phi_B;  // over those in the window
};

// The differences A - B the steady state watches, in lsc-profiles and in the
// shear's stop rule alike: the middle layer's ("pressure_excess") and each
// slice's ("delta_p_1" .. "delta_p_3"), from the series of A and B.
void add_differences(SteadyState& s, const std::vector<Scalar>& t, const std::vector<Scalar>& a,
                     const std::vector<Scalar>& b, const std::array<std::vector<Scalar>, 3>& slice_a,
                     const std::array<std::vector<Scalar>, 3>& slice_b);

// The window estimates of profiles whose series, window, end profiles and
// band fit are set: A, B and their differences, the paired quantities, the
// surface drop. compute_profiles calls it, and so does lsc-profiles
// --from-profiles on a profiles.h5 read back (read_profiles_series), to
// re-derive a summary with the present estimators.
void window_estimates(Profiles& p);

// The profiles of SPEC §4 with the config `cfg` (fields.h5's /config, the
// window possibly overridden). Throws lsc::Error naming the fields file when
// the window holds no snapshot or the bed or a position leaves the grid.
Profiles compute_profiles(const ProfilesData& d, const SceneConfig& cfg, const ProfilesOptions& opt);

}  // namespace lsc
