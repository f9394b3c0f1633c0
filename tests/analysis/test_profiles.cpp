// Tests for libcommon/profiles and the lsc-profiles / lsc-plot tools: window
// statistics, layers, column and row selection, theta_x of rods with known
// orientations and of an isotropic sample (mean arccos|cos| on the sphere =
// 1 rad), the Laguerre packing fraction of crystals, compute_profiles on
// arrays alone (a known pressure field), and lsc-profiles end to
// end on a synthetic fields.h5 (known P, stress, phi, band) plus a synthetic
// sheared.h5 (rods of known orientations), checked against values computed
// here by hand; lsc-plot on the result, checked by pixel statistics.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/analysis/profiles.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#ifndef LSC_NO_CGAL
#include "libcommon/analysis/voronoi.hpp"
#endif

namespace fs = std::filesystem;
using namespace lsc;

namespace {
constexpr Scalar kDegree = kPi / 180;
Quat about_y(Scalar deg) { return Quat(Eigen::AngleAxisd(deg * kDegree, Vec3::UnitY())); }
Scalar ball(Scalar r) { return 4.0 / 3.0 * kPi * r * r * r; }
}  // namespace

TEST(Profiles, MeanSpreadIsPopulationStdAndStandardError) {
  const MeanSpread m = mean_spread({1, 2, 3, 4, std::nan("")});
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.std, std::sqrt(1.25), 1e-15);             // (2.25+0.25+0.25+2.25)/4
  EXPECT_NEAR(m.sem, std::sqrt(5.0 / 3.0) / 2.0, 1e-15);  // sample std / sqrt(4)
  EXPECT_TRUE(std::isnan(mean_spread({}).mean));
  EXPECT_TRUE(std::isnan(mean_spread({7}).sem));
  EXPECT_DOUBLE_EQ(mean_spread({7}).std, 0);
}

TEST(Profiles, LayersColumnsAndRows) {
  const Layers l = make_layers(0.09);
  EXPECT_NEAR(l.layer_edges[1], 0.03, 1e-15);
  EXPECT_NEAR(l.layer_edges[3], 0.09, 1e-15);
  EXPECT_NEAR(l.slice_edges[0], 0.03, 1e-15);
  EXPECT_NEAR(l.slice_edges[1], 0.04, 1e-15);
  EXPECT_NEAR(l.slice_edges[3], 0.06, 1e-15);
  EXPECT_NEAR(l.slice_centre(1), 0.045, 1e-15);

  const std::vector<Scalar> ye{-0.1, -0.06, -0.02, 0.02, 0.06, 0.1};

  std::vector<Scalar> ze;
  for (int i = 0; i <= 10; ++i) ze.push_back(0.01 * i);  // centres 0.005, 0.015, ...
  RowRange r = rows_between(ze, 0.012, 0.041);           // centres 0.015, 0.025, 0.035
  EXPECT_EQ(r.first, 1);
  EXPECT_EQ(r.count, 3);
  r = rows_between(ze, 0.021, 0.024);  // no centre: the row containing 0.0225
  EXPECT_EQ(r.first, 2);
  EXPECT_EQ(r.count, 1);

  // column_mean over rows, NaN left out; stride and component.
  const int ny = 2, nz = 3;
  std::vector<Scalar> f(ny * nz * 2);
  for (int iy = 0; iy < ny; ++iy)
    for (int iz = 0; iz < nz; ++iz) {
      f[(iy * nz + iz) * 2] = 10 * iy + iz;
      f[(iy * nz + iz) * 2 + 1] = -1;
    }
  f[(1 * nz + 2) * 2] = std::nan("");
  EXPECT_DOUBLE_EQ(column_mean(f, nz, 0, {0, 3}, 2, 0), 1.0);
  EXPECT_DOUBLE_EQ(column_mean(f, nz, 1, {1, 2}, 2, 0), 11.0);  // (11 + NaN) -> 11
  EXPECT_DOUBLE_EQ(column_mean(f, nz, 1, {0, 3}, 2, 1), -1.0);
  const std::vector<Scalar> p = layer_profile(f, ny, nz, {0, 2}, 2, 0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0], 0.5);
  EXPECT_DOUBLE_EQ(p[1], 10.5);

  // A column 0.02 wide at y = 0.05 lies in cell 3 (0.02 .. 0.06) and covers half of it.
  const Column c = make_column(ye, 0.05, 0.02);
  ASSERT_EQ(c.iy, (std::vector<int>{3}));
  EXPECT_NEAR(c.w[0], 0.5, 1e-12);
  const Column wide = make_column(ye, 0.04, 0.06);  // 0.01 .. 0.07
  ASSERT_EQ(wide.iy, (std::vector<int>{2, 3, 4}));
  EXPECT_NEAR(wide.w[0], 0.25, 1e-12);
  EXPECT_NEAR(wide.w[1], 1.0, 1e-12);
  EXPECT_NEAR(wide.w[2], 0.25, 1e-12);
  EXPECT_THROW(make_column(ye, 0.09, 0.04), Error);  // leaves the grid
  EXPECT_THROW(make_column(ye, 0.0, 0.0), Error);
  // Overlap-weighted: cells 0 (0.25) and 1 (1.0) of a 2-column grid.
  const std::vector<Scalar> ye2{0.0, 0.04, 0.08};
  const Column two = make_column(ye2, 0.045, 0.05);  // 0.02 .. 0.07: weights 0.5 and 0.75
  ASSERT_EQ(two.iy.size(), 2u);
  EXPECT_NEAR(column_mean(f, nz, two, {0, 1}, 2, 0), (0.5 * 0 + 0.75 * 10) / 1.25, 1e-12);
}

TEST(Profiles, TileSpreadIsTheSampleStdOfTheTilesBetweenB) {
  std::vector<Scalar> ye, prof;
  for (int i = 0; i <= 20; ++i) ye.push_back(-0.1 + 0.01 * i);
  for (int i = 0; i < 20; ++i) prof.push_back(100 + (i * i) % 7);
  SceneConfig cfg;
  cfg.position_a = 0;
  cfg.position_b = 0.08;
  cfg.column_width = 0.02;
  // Tiles of two cells at y = -0.06 .. 0.06 (clear of B's 0.07 .. 0.09):
  // cells 3-4, 5-6, ..., 15-16.
  std::vector<Scalar> t;
  for (int c = 3; c <= 15; c += 2) t.push_back(0.5 * (prof[c] + prof[c + 1]));
  Scalar m = 0, ss = 0;
  for (Scalar v : t) m += v / Scalar(t.size());
  for (Scalar v : t) ss += (v - m) * (v - m);
  const MeanSpread s = tile_spread(ye, prof, cfg);
  EXPECT_EQ(s.n, 7);
  EXPECT_NEAR(s.mean, m, 1e-12);
  EXPECT_NEAR(s.sem * std::sqrt(7.0), std::sqrt(ss / 6), 1e-12);
  // No profile (a file written before it): no tiles.
  EXPECT_EQ(tile_spread(ye, {}, cfg).n, 0);
  // A off the centre: the tiles go from A to either B, clear of both
  // (centres -0.05 .. 0.05 for A at -0.01: cells 4-5 .. 14-15; a tile at
  // -0.07 would reach into B's column at -0.09 .. -0.07).
  cfg.position_a = -0.01;
  std::vector<Scalar> u;
  for (int c = 4; c <= 14; c += 2) u.push_back(0.5 * (prof[c] + prof[c + 1]));
  Scalar mu = 0;
  for (Scalar v : u) mu += v / Scalar(u.size());
  const MeanSpread off = tile_spread(ye, prof, cfg);
  EXPECT_EQ(off.n, 6);
  EXPECT_NEAR(off.mean, mu, 1e-12);
}

TEST(Profiles, SurfaceProfileIsTheHalfBulkHeightPerColumn) {
  std::vector<Scalar> z;
  for (int i = 0; i < 10; ++i) z.push_back(0.01 * i + 0.005);
  // Column 0 filled (phi 0.6) up to row 5, column 1 up to row 2.
  std::vector<Scalar> phi(20, 0);
  for (int i = 0; i <= 5; ++i) phi[i] = 0.6;
  for (int i = 0; i <= 2; ++i) phi[10 + i] = 0.6;
  const std::vector<Scalar> h = surface_profile(z, 2, phi);
  // Half of 0.6 is reached half way between the last full row and the next.
  EXPECT_NEAR(h[0], 0.055 + 0.005, 1e-12);
  EXPECT_NEAR(h[1], 0.025 + 0.005, 1e-12);
}

TEST(Profiles, ThetaXOfKnownOrientations) {
  EXPECT_NEAR(theta_x(Quat::Identity()), kPi / 2, 1e-12);  // axis z
  EXPECT_NEAR(theta_x(about_y(90)), 0, 1e-7);              // axis +x
  EXPECT_NEAR(theta_x(about_y(-90)), 0, 1e-7);             // axis -x: |p.x| = 1
  EXPECT_NEAR(theta_x(about_y(30)), 60 * kDegree, 1e-12);  // p = (sin 30, 0, cos 30)
  EXPECT_NEAR(theta_x(about_y(150)), 60 * kDegree, 1e-12);
  const Quat qz(Eigen::AngleAxisd(0.7, Vec3::UnitZ()));
  EXPECT_NEAR(theta_x(qz * about_y(90)), 0.7, 1e-12);  // axis in the x-y plane at 0.7 rad
  EXPECT_NEAR(body_axis(about_y(90)).x(), 1, 1e-12);

  // Selection: rods only, centres in the box.
  const std::vector<Vec3> x{{0, 0, 0.5}, {0, 0.1, 0.5}, {0, 0, 0.5}, {0, 0, 2}, {0, 0, 0.5}};
  const std::vector<Quat> q{about_y(90), about_y(90), about_y(30), Quat::Identity(), Quat::Identity()};
  const std::vector<int32_t> count{5, 5, 5, 5, 1};  // the last is a sphere
  const std::vector<uint8_t> kin{0, 0, 0, 0, 0};
  const MeanSpread m = mean_theta_x(x, q, count, kin, {-0.05, 0.05, 0, 1});
  EXPECT_EQ(m.n, 2);
  EXPECT_NEAR(m.mean, 30 * kDegree, 1e-7);
  EXPECT_TRUE(std::isnan(mean_theta_x(x, q, {1, 1, 1, 1, 1}, kin, {-0.05, 0.05, 0, 1}).mean));
}

TEST(Profiles, IsotropicRodsAverageOneRadian) {
  // Uniform random rotations (normalised 4-D Gaussians): the axis is uniform on
  // the sphere, u = |p.x| uniform on [0, 1], E[arccos u] = int_0^1 arccos u du = 1;
  // Var = (pi - 2) - 1, so the standard error at n = 200000 is 8.4e-4.
  std::mt19937_64 rng(11);
  std::normal_distribution<Scalar> g;
  const int n = 200000;
  std::vector<Vec3> x(n, Vec3::Zero());
  std::vector<Quat> q(n);
  for (Quat& r : q) r = Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
  const MeanSpread m =
      mean_theta_x(x, q, std::vector<int32_t>(n, 5), std::vector<uint8_t>(n, 0), {-1, 1, -1, 1});
  EXPECT_EQ(m.n, n);
  EXPECT_NEAR(m.mean, 1.0, 4e-3);
  EXPECT_NEAR(m.std, std::sqrt(kPi - 3), 4e-3);
}

TEST(Profiles, BodyPackingFractionSumsSpheresAndCells) {
  // Two bodies (a 2-sphere rod and a sphere) and a wall, with given cell volumes.
  State s;
  add_body(s, Vec3(0, 0, 1), Quat::Identity(), {Vec3(0, 0, -0.5), Vec3(0, 0, 0.5)}, {0.5, 0.5}, 1);
  add_body(s, Vec3(0, 0, 3), Quat::Identity(), {Vec3::Zero()}, {0.4}, 1);
  add_wall_sphere(s, Vec3(0, 0, -1), 0.5, Vec3::Zero());
  update_sphere_positions(s);
  VoronoiInput in;
  in.sphere = {0, 1, 2, 3};
  const std::vector<Scalar> pf = body_packing_fractions(s, in, {1.0, 2.0, 0.5, 9.0});
  EXPECT_NEAR(pf[0], 2 * ball(0.5) / 3.0, 1e-14);
  EXPECT_NEAR(pf[1], ball(0.4) / 0.5, 1e-14);
  EXPECT_TRUE(std::isnan(pf[2]));  // wall
  // A body with a sphere left out of the tessellation gets NaN.
  in.sphere = {0, 2};
  EXPECT_TRUE(std::isnan(body_packing_fractions(s, in, {1.0, 0.5})[0]));
  const MeanSpread m = mean_over_bodies(pf, s.bodies.x, s.bodies.kinematic, {-1, 1, 0, 5});
  EXPECT_EQ(m.n, 2);
  EXPECT_NEAR(m.mean, 0.5 * (pf[0] + pf[1]), 1e-14);
}

// compute_profiles on arrays alone (no file): a pressure field
// P = 100 + 10 iz + 3 (iy - 2)^2 Pa, constant in time, on 5 columns 40 mm
// wide and 9 rows 10 mm high; A = column 2 and B = columns 0 and 4, so
// P_B - P_A = 12 Pa in every slice and every snapshot, and the slices of the
// middle layer (H = 90 mm: rows 3, 4, 5) carry 130, 140, 150 Pa at A.
TEST(Profiles, ComputeProfilesIsAFunctionOfArrays) {
  const int ny = 5, nz = 9, n = 4;
  ProfilesData d;
  for (int i = 0; i <= ny; ++i) d.y_edges.push_back(-0.1 + 0.04 * i);
  for (int i = 0; i <= nz; ++i) d.z_edges.push_back(0.01 * i);
  for (int i = 0; i < ny; ++i) d.y_centres.push_back(-0.08 + 0.04 * i);
  for (int i = 0; i < nz; ++i) d.z_centres.push_back(0.005 + 0.01 * i);
  d.time = {0, 1, 2, 3};
  d.bed_height.assign(n, 0.09);
  d.band_width.assign(n, kNaN);
  d.band_y_c.assign(nz, kNaN);
  d.band_w.assign(nz, kNaN);
  d.band_status.assign(nz, 1);
  d.velocity.assign(std::size_t(ny * nz * 3), 0.0);
  int frames = 0;
  d.frame = [&](std::size_t) {
    ++frames;
    FieldsSnapshot f;
    for (int iy = 0; iy < ny; ++iy)
      for (int iz = 0; iz < nz; ++iz) {
        const Scalar P = 100 + 10 * iz + 3 * (iy - 2) * (iy - 2);
        f.P.push_back(P);
        f.phi.push_back(0.6);
        for (int a = 0; a < 9; ++a) f.S.push_back(a % 4 == 0 ? P : 0.0);
      }
    return f;
  };
  SceneConfig cfg;
  cfg.aspect_ratio = 1;
  cfg.position_a = 0;
  cfg.position_b = 0.08;
  cfg.column_width = 0.04;
  cfg.window_begin = 1;
  cfg.window_end = 3;
  ProfilesOptions opt;
  opt.voronoi_snapshots = 0;
  const Profiles p = compute_profiles(d, cfg, opt);
  EXPECT_EQ(frames, n);
  EXPECT_EQ(p.window, (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(p.bed.middle.first, 3);
  EXPECT_EQ(p.bed.middle.count, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(p.wA.slice_pressure[j].mean, 130 + 10 * j, 1e-9);
    EXPECT_NEAR(p.delta_P[j].mean, -12, 1e-9);
    EXPECT_NEAR(p.delta_P_start[j].mean, -12, 1e-9);
  }
  EXPECT_NEAR(p.wA.pressure.mean, 140, 1e-9);
  EXPECT_NEAR(p.P0, 152, 1e-9);
  EXPECT_NEAR(p.pressure_ratio_end[2].mean, 140.0 / 152, 1e-12);
  EXPECT_NEAR(p.pressure_ratio_end[0].mean, 1.0, 1e-12);
  EXPECT_FALSE(p.have_voronoi);
  // sigma_zz = P: the tiles between B's columns are the cells iy = 1, 2, 3,
  // middle-layer means 143, 140, 143 (sample std sqrt(3)); A is the 140.
  EXPECT_NEAR(p.sigma_zz_A_start.mean, 140, 1e-9);
  EXPECT_NEAR(p.sigma_zz_A_start.se, std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(p.sigma_zz_A_change.mean, 0, 1e-9);
  EXPECT_NEAR(p.sigma_zz_A_change.se_space, std::sqrt(3.0), 1e-9);
  EXPECT_GE(p.sigma_zz_A_change.se, std::sqrt(3.0) - 1e-9);
  // Arrays that do not fit the grid are refused, not read past their end.
  ProfilesData bad = d;
  bad.velocity.pop_back();
  EXPECT_THROW(compute_profiles(bad, cfg, opt), Error);
}

#ifndef LSC_NO_CGAL
TEST(Profiles, LaguerrePackingOfCrystalsIsTheCrystals) {
  // Simple cubic lattice (spacing a, touching spheres of radius a/2) periodic
  // in x, bounded by the box of voronoi_input (centres padded by the radius:
  // the cube faces); columns of two spheres form rods along z. Every cell is
  // a^3, every body's packing fraction is pi / 6.
  const Scalar a = 0.01, r = 0.5 * a;
  const int n = 4;
  State s;
  s.domain.lo = Vec3::Zero();
  s.domain.hi = Vec3(n * a, 10 * a, 10 * a);
  s.domain.periodic = {true, false, false};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; k += 2)
        add_body(s, a * Vec3(i + 0.5, j + 0.5, k + 1), Quat::Identity(),
                 {Vec3(0, 0, -0.5 * a), Vec3(0, 0, 0.5 * a)}, {r, r}, 850);
  update_sphere_positions(s);
  const VoronoiInput in = voronoi_input(s, n * a);
  ASSERT_EQ(in.centres.size(), std::size_t(n * n * n));
  EXPECT_NEAR(in.lo.y(), 0, 1e-15);
  EXPECT_NEAR(in.hi.y(), n * a, 1e-15);
  EXPECT_NEAR(in.lo.z(), 0, 1e-15);
  const std::vector<Scalar> cells = laguerre_cell_volumes(in.centres, in.radii, in.lo, in.hi, in.periodic);
  const std::vector<Scalar> pf = body_packing_fractions(s, in, cells);
  for (Scalar p : pf) EXPECT_NEAR(p, kPi / 6, 1e-10);

  // FCC, periodic on all axes, spheres as bodies: pi / (3 sqrt 2).
  State f;
  const std::vector<Vec3> basis{{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
  const Scalar rf = a / (2 * std::sqrt(2.0));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (const Vec3& b : basis)
          add_body(f, a * (Vec3(i, j, k) + b + Vec3(0.1, 0.2, 0.3)), Quat::Identity(), {Vec3::Zero()}, {rf},
                   850);
  update_sphere_positions(f);
  VoronoiInput fi = voronoi_input(f, 1.0);
  fi.lo = Vec3::Zero();
  fi.hi = Vec3::Constant(3 * a);
  fi.periodic = {true, true, true};
  const std::vector<Scalar> pff =
      body_packing_fractions(f, fi, laguerre_cell_volumes(fi.centres, fi.radii, fi.lo, fi.hi, fi.periodic));
  for (Scalar p : pff) EXPECT_NEAR(p, kPi / (3 * std::sqrt(2.0)), 1e-10);
}
#endif

// ---------------------------------------------------------------------------
// lsc-profiles and lsc-plot end to end on synthetic inputs.

namespace {

// Synthetic grid: 5 columns of 0.04 m in y in [-0.1, 0.1] (A: y = 0 is column 2,
// B: y = 0.08 column 4), 18 rows of 0.01 m from z = 0 (centres 0.005 + 0.01 i).
// Bed height of snapshot 0: H = 0.126 -> layers at 0.042 and 0.084, middle
// rows (centres in [0.042, 0.084)): 4..7; slices [0.042, 0.056), [0.056, 0.070),
// [0.070, 0.084): rows {4, 5}, {6}, {7}.
constexpr int kNy = 5, kNz = 18, kN = 4;
constexpr Scalar kH0 = 0.126;
Scalar yc(int iy) { return -0.1 + 0.04 * (iy + 0.5); }
Scalar zc(int iz) { return 0.005 + 0.01 * iz; }
// The pressure field: hydrostatic in z, a Gaussian peak at y = 0 growing with k.
Scalar pressure(int iy, int iz, int k) {
  return 1000 * (0.13 - zc(iz)) + 50.0 * k * std::exp(-yc(iy) * yc(iy) / (2 * 0.02 * 0.02));
}
Scalar phi_of(int iy, int iz, int k) {
  if (zc(iz) > 0.13) return 0;
  return iy == 2 && k > 0 ? 0.58 : 0.6;
}

class ProfilesTool : public ::testing::Test {
 protected:
  void SetUp() override {
    exe_ = std::string(LSC_BIN_DIR) + "/lsc-profiles";
    if (!fs::exists(exe_)) GTEST_SKIP() << exe_ << " not built";
    dir_ = fs::path("/tmp") / ("lsc_test_prof_" + std::to_string(::getpid()) + "_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cfg_.aspect_ratio = 5;
    cfg_.material.friction = 0.2;
    cfg_.column_width = 0.04;  // A = grid column 2, B = columns 0 and 4
    write_fields(file("fields.h5"));
    write_snapshots(file("sheared.h5"));
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string file(const std::string& n) const { return (dir_ / n).string(); }
  int sh(const std::string& cmd) const {
    const int rc = std::system((cmd + " >" + file("out.txt") + " 2>" + file("err.txt")).c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  int run(const std::string& args) const { return sh(exe_ + " " + args); }
  std::string err() const {
    std::ifstream in(file("err.txt"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::string out() const {
    std::ifstream in(file("out.txt"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  void write_fields(const std::string& path) const {
    h5::AtomicFile o(path);
    h5::File& f = o.file();
    write_provenance(f, "fields", {"test", "test", cfg_.to_toml()});
    std::vector<Scalar> ye, ze, y, z;
    for (int i = 0; i <= kNy; ++i) ye.push_back(-0.1 + 0.04 * i);
    for (int i = 0; i <= kNz; ++i) ze.push_back(0.01 * i);
    for (int i = 0; i < kNy; ++i) y.push_back(yc(i));
    for (int i = 0; i < kNz; ++i) z.push_back(zc(i));
    f.write("grid/y_edges", ye, "m");
    f.write("grid/z_edges", ze, "m");
    f.write("grid/y_centres", y, "m");
    f.write("grid/z_centres", z, "m");
    std::vector<Scalar> P, phi, S;
    for (int k = 0; k < kN; ++k)
      for (int iy = 0; iy < kNy; ++iy)
        for (int iz = 0; iz < kNz; ++iz) {
          const Scalar p = pressure(iy, iz, k);
          P.push_back(p);
          phi.push_back(phi_of(iy, iz, k));
          // sigma_xx = 0.8 P, sigma_yy = P, sigma_zz = 1.2 P, off-diagonal 0.1 P.
          const Scalar s[9] = {0.8 * p, 0.1 * p, 0.1 * p, 0.1 * p, p, 0.1 * p, 0.1 * p, 0.1 * p, 1.2 * p};
          S.insert(S.end(), s, s + 9);
        }
    const hsize_t n = kN, ny = kNy, nz = kNz;
    f.write("snapshots/pressure", P, {n, ny, nz}, "Pa");
    f.write("snapshots/phi", phi, {n, ny, nz}, "1");
    f.write("snapshots/stress", S, {n, ny, nz, 9}, "Pa");
    f.write("snapshots/time", std::vector<Scalar>{0, 1, 2, 3}, "s");
    f.write("snapshots/bed_height", std::vector<Scalar>{kH0, 0.127, 0.128, 0.127}, "m");
    f.write("snapshots/band/mean_width", std::vector<Scalar>{std::nan(""), 0.02, 0.021, 0.022}, "m");
    std::vector<Scalar> byc, bw;
    std::vector<int32_t> bst;
    for (int iz = 0; iz < kNz; ++iz) {
      byc.push_back(0.001 * iz);
      bw.push_back(0.01 + 0.001 * iz);
      bst.push_back(iz == 5 ? 2 : 0);  // row 5 not converged
    }
    std::vector<Scalar> v;  // v_x = -V0/2 erf(y / 0.02), v_y = v_z = 0
    for (int iy = 0; iy < kNy; ++iy)
      for (int iz = 0; iz < kNz; ++iz) v.insert(v.end(), {-0.019 * std::erf(yc(iy) / 0.02), 0.0, 0.0});
    f.write("average/v", v, {hsize_t(kNy), hsize_t(kNz), 3}, "m/s");
    f.write("average/band/y_c", byc, "m");
    f.write("average/band/width", bw, "m");
    f.write("average/band/status", bst);
    o.commit();
  }

  // Rods of 5 spheres along their body z axis; orientations change with k.
  void write_snapshots(const std::string& path) const {
    State s;
    s.domain.lo = Vec3(0, -0.1, -0.01);
    s.domain.hi = Vec3(0.05, 0.1, 0.2);
    s.domain.periodic = {true, false, false};
    const Scalar r = 0.002;
    std::vector<Vec3> off;
    for (int i = 0; i < 5; ++i) off.push_back(Vec3(0, 0, (i - 2) * 2 * r));
    const std::vector<Scalar> radii(5, r);
    auto rod = [&](const Vec3& x, const Quat& q) { return add_body(s, x, q, off, radii, 850); };
    rod({0.01, 0.0, 0.06}, about_y(90));        // 0: A, middle layer, axis x (0 deg)
    rod({0.035, 0.01, 0.07}, about_y(30));      // 1: A, middle layer, 60 deg at k = 0
    rod({0.02, 0.08, 0.05}, Quat::Identity());  // 2: B, 90 deg
    rod({0.04, 0.0, 0.02}, Quat::Identity());   // 3: column A, bottom layer: excluded
    rod({0.01, 0.04, 0.06}, Quat::Identity());  // 4: column 3: excluded
    for (int i = 0; i < 10; ++i) add_wall_sphere(s, Vec3(0.005 * i, 0.0, 0.0), r, Vec3::Zero());
    h5::AtomicFile o(path);
    write_provenance(o.file(), "snapshots", {"test", "test", cfg_.to_toml()});
    SnapshotWriter w(o.file(), s);
    for (int k = 0; k < kN; ++k) {
      s.time = k;
      s.step = k;
      s.bodies.q[1] = about_y(30 + 10 * k);  // theta_x = 60 - 10 k degrees
      update_sphere_positions(s);
      w.append(s, {});
    }
    w.flush();
    o.commit();
  }

  SceneConfig cfg_;
  std::string exe_;
  fs::path dir_;
};

// A whole float64 dataset of any shape.
std::vector<Scalar> read_all(const h5::File& f, const std::string& name) {
  hsize_t n = 1;
  for (hsize_t d : f.shape(name)) n *= d;
  std::vector<Scalar> a(n);
  const h5::Handle d(H5Dopen2(f.id(), name.c_str(), H5P_DEFAULT));
  if (!d.valid() || H5Dread(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data()) < 0)
    throw Error("cannot read " + name);
  return a;
}

// Mean of pressure over the given rows of a column at snapshot k (by hand).
Scalar p_rows(int iy, std::initializer_list<int> rows, int k) {
  Scalar s = 0;
  for (int iz : rows) s += pressure(iy, iz, k);
  return s / Scalar(rows.size());
}

}  // namespace

TEST_F(ProfilesTool, ProfilesEqualHandComputedValues) {
  ASSERT_EQ(run("--fields " + file("fields.h5") + " --snapshots " + file("sheared.h5") + " -o " +
                file("profiles.h5") + " --window 1 3 --voronoi-snapshots 2 --threads 1"),
            0)
      << err();
  const h5::File f = open_checked(file("profiles.h5"), "profiles");
  const SceneConfig cfg = parse_config(read_provenance(f).config_toml, "profiles.h5");
  EXPECT_EQ(cfg.window_begin, 1);
  EXPECT_EQ(cfg.aspect_ratio, 5);

  // Geometry.
  EXPECT_DOUBLE_EQ(f.open_group("layers").attr_double("bed_height"), kH0);
  EXPECT_EQ(f.open_group("layers").attr_int("middle_row_first"), 4);
  EXPECT_EQ(f.open_group("layers").attr_int("middle_row_count"), 4);
  EXPECT_EQ(f.read_i32("layers/slice_row_first"), (std::vector<int32_t>{4, 6, 7}));
  EXPECT_EQ(f.read_i32("layers/slice_row_count"), (std::vector<int32_t>{2, 1, 1}));
  const std::vector<Scalar> zj = f.read_f64("slices/z");
  EXPECT_NEAR(zj[0], 0.049, 1e-12);
  EXPECT_NEAR(zj[2], 0.077, 1e-12);
  EXPECT_NEAR(f.open_group("positions").attr_double("y_lo_A"), -0.02, 1e-12);
  EXPECT_NEAR(f.open_group("positions").attr_double("y_hi_B"), 0.1, 1e-12);
  EXPECT_EQ(f.read_i64("window/snapshots"), (std::vector<int64_t>{1, 2, 3}));

  // Time series over the middle layer (rows 4..7).
  const std::vector<Scalar> pA = f.read_f64("time_series/pressure_A"),
                            pB = f.read_f64("time_series/pressure_B");
  const std::vector<Scalar> pBm = f.read_f64("time_series/pressure_B_minus");
  for (int k = 0; k < kN; ++k) {
    EXPECT_NEAR(pA[k], p_rows(2, {4, 5, 6, 7}, k), 1e-9);
    // B: both mirror columns 0 and 4 (equal here: the field is symmetric in y).
    EXPECT_NEAR(pB[k], 0.5 * (p_rows(4, {4, 5, 6, 7}, k) + p_rows(0, {4, 5, 6, 7}, k)), 1e-9);
    EXPECT_NEAR(pBm[k], p_rows(0, {4, 5, 6, 7}, k), 1e-9);
  }
  const std::vector<Vec3> sA = f.read_vec3("time_series/stress_A");
  EXPECT_NEAR(sA[2].x(), 0.8 * pA[2], 1e-9);
  EXPECT_NEAR(sA[2].y(), pA[2], 1e-9);
  EXPECT_NEAR(sA[2].z(), 1.2 * pA[2], 1e-9);
  const std::vector<Scalar> phiA = f.read_f64("time_series/phi_A"), phiB = f.read_f64("time_series/phi_B");
  EXPECT_NEAR(phiA[0], 0.6, 1e-12);
  EXPECT_NEAR(phiA[2], 0.58, 1e-12);
  EXPECT_NEAR(phiB[2], 0.6, 1e-12);

  // Rod alignment: A holds rods 0 (0 deg) and 1 (60 - 10 k deg), B rod 2 (90 deg).
  const std::vector<Scalar> tA = f.read_f64("time_series/theta_x_A"),
                            tB = f.read_f64("time_series/theta_x_B");
  for (int k = 0; k < kN; ++k) {
    EXPECT_NEAR(tA[k], 0.5 * (0 + 60 - 10 * k), 1e-5) << k;
    EXPECT_NEAR(tB[k], 90, 1e-9);
  }
  EXPECT_EQ(f.read_i64("time_series/theta_x_count_A"), (std::vector<int64_t>{2, 2, 2, 2}));
  EXPECT_EQ(f.read_i64("time_series/theta_x_count_B"), (std::vector<int64_t>{1, 1, 1, 1}));
  // Window statistics of theta_A over k = 1, 2, 3: 25, 20, 15 deg. Three
  // snapshots cannot resolve a correlation time: tau_int = n/2 and se =
  // sqrt(2 tau s^2 / n) = s = 5 (one independent sample).
  // Columns: mean, se, se_time, se_space, tau_int, n.
  const std::vector<Scalar> wt = f.read_f64("window_average/theta_x_A");
  ASSERT_EQ(wt.size(), 6u);
  EXPECT_NEAR(wt[0], 20, 1e-5);
  EXPECT_NEAR(wt[1], 5, 1e-5);
  EXPECT_NEAR(wt[2], 5, 1e-5);
  EXPECT_TRUE(std::isnan(wt[3]));  // A has no mirror position
  EXPECT_DOUBLE_EQ(wt[4], 1.5);
  EXPECT_EQ(wt[5], 3);
  // theta_x at B: rod 2 only (B_plus); B_minus holds no rod: no spatial term.
  const std::vector<Scalar> wtB = f.read_f64("window_average/theta_x_B");
  EXPECT_NEAR(wtB[0], 90, 1e-9);
  EXPECT_NEAR(f.read_f64("window_average/theta_x_count_B")[0], 1, 1e-12);

  // Slices: window mean over k = 1..3 of the slice means.
  // (3, 6) estimates: [j * 6 + 0] the mean, [j * 6 + 1] its se.
  const std::vector<Scalar> sPA = read_all(f, "slices/pressure_A"), sPB = read_all(f, "slices/pressure_B"),
                            dP = read_all(f, "slices/delta_P"), dP0 = read_all(f, "slices/delta_P_start");
  const std::initializer_list<int> rows[3] = {{4, 5}, {6}, {7}};
  for (int j = 0; j < 3; ++j) {
    Scalar a = 0, b = 0;
    std::vector<Scalar> as;
    for (int k = 1; k <= 3; ++k) {
      as.push_back(p_rows(2, rows[j], k));
      a += as.back() / 3;
      b += p_rows(4, rows[j], k) / 3;
    }
    EXPECT_NEAR(sPA[6 * j], a, 1e-9) << j;
    EXPECT_NEAR(sPB[6 * j], b, 1e-9) << j;
    EXPECT_NEAR(dP[6 * j], a - b, 1e-9) << j;
    // Three snapshots: one independent sample, se = the sample std; B's
    // sides are equal, so no spatial term.
    Scalar ss = 0;
    for (Scalar v : as) ss += (v - a) * (v - a);
    EXPECT_NEAR(sPA[6 * j + 1], std::sqrt(ss / 2), 1e-9) << j;
    EXPECT_NEAR(sPB[6 * j + 3], 0, 1e-9) << j;
    // In the filled state (k = 0) the field has no excess: Delta P = 0.
    EXPECT_NEAR(dP0[6 * j], 0, 1e-9) << j;
  }
  EXPECT_GT(dP[0], 0);  // the Gaussian excess at A
  // The series still change through the window: no steady state.
  const h5::Group steady = f.open_group("steady");
  EXPECT_TRUE(std::isnan(steady.attr_double("steady_from")));
  EXPECT_EQ(steady.attr_int("window_before_steady"), 1);
  // summary.json beside the output, with the window means and their errors.
  std::ifstream js(file("summary.json"));
  const std::string summary((std::istreambuf_iterator<char>(js)), {});
  auto value = [&](const std::string& key) {
    const auto at = summary.find("\"" + key + "\": ");
    return at == std::string::npos ? std::nan("")
                                   : std::strtod(summary.c_str() + at + key.size() + 4, nullptr);
  };
  EXPECT_NEAR(value("p_A"), p_rows(2, {4, 5, 6, 7}, 2), 1e-6);
  EXPECT_NEAR(value("theta_x_A_deg"), 20, 1e-6);
  EXPECT_NEAR(value("theta_x_A_deg_se"), 5, 1e-6);
  EXPECT_NEAR(value("theta_x_A_count"), 2, 1e-12);
  EXPECT_NEAR(value("friction"), 0.2, 1e-12);
  EXPECT_NE(summary.find("\"delta_p\": ["), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"steady_from\": null"), std::string::npos) << summary;

  // y profiles: start (k = 0), end (window mean), ratio to P0 = P_B(t = 0).
  const Scalar P0 = p_rows(4, {4, 5, 6, 7}, 0);
  EXPECT_NEAR(f.open_group("profiles_y").attr_double("P0"), P0, 1e-9);
  // (ny, 6) estimates; [iy * 6] the mean.
  const std::vector<Scalar> ps = f.read_f64("profiles_y/pressure_start"),
                            pe = read_all(f, "profiles_y/pressure_end"),
                            rs = read_all(f, "profiles_y/pressure_ratio_end"),
                            fe = read_all(f, "profiles_y/phi_end"),
                            he = read_all(f, "profiles_y/surface_end"),
                            h0 = f.read_f64("profiles_y/surface_start");
  for (int iy = 0; iy < kNy; ++iy) {
    const Scalar end =
        (p_rows(iy, {4, 5, 6, 7}, 1) + p_rows(iy, {4, 5, 6, 7}, 2) + p_rows(iy, {4, 5, 6, 7}, 3)) / 3;
    EXPECT_NEAR(ps[iy], p_rows(iy, {4, 5, 6, 7}, 0), 1e-9);
    EXPECT_NEAR(pe[6 * iy], end, 1e-9);
    EXPECT_NEAR(pe[6 * iy + 3], 0, 1e-9);  // mirror-symmetric field: no spatial term
    EXPECT_NEAR(rs[6 * iy], end / P0, 1e-12);
    EXPECT_NEAR(fe[6 * iy], iy == 2 ? 0.58 : 0.6, 1e-12);
    // phi filled up to row 12 (centre 0.125), empty from row 13: h = 0.13.
    EXPECT_NEAR(he[6 * iy], 0.13, 1e-12);
    EXPECT_NEAR(h0[iy], 0.13, 1e-12);
  }

  // Shear band: middle rows 4..7 without the unconverged row 5.
  const h5::Group band = f.open_group("band");
  EXPECT_NEAR(band.attr_double("mean_width"), (0.014 + 0.016 + 0.017) / 3, 1e-12);
  EXPECT_EQ(band.attr_int("rows"), 3);
  EXPECT_NEAR(band.attr_double("mean_y_c"), (0.004 + 0.006 + 0.007) / 3, 1e-12);
  EXPECT_NEAR(f.read_f64("window_average/band_width")[0], 0.021, 1e-12);

  // Window-mean 2-D field.
  const std::vector<Scalar> field = read_all(f, "field/pressure");
  ASSERT_EQ(field.size(), std::size_t(kNy * kNz));
  EXPECT_NEAR(field[2 * kNz + 3], (pressure(2, 3, 1) + pressure(2, 3, 2) + pressure(2, 3, 3)) / 3, 1e-9);

  // Laguerre packing fraction: snapshot 0 and 2 window snapshots (1 and 3).
  const h5::Group vg = f.open_group("voronoi");
#ifndef LSC_NO_CGAL
  EXPECT_EQ(vg.attr_int("available"), 1);
  EXPECT_EQ(f.read_i64("voronoi/snapshots"), (std::vector<int64_t>{0, 1, 3}));
  for (Scalar v : f.read_f64("voronoi/phi_A")) {
    EXPECT_GT(v, 0);
    EXPECT_LT(v, 1);
  }
  EXPECT_EQ(f.read_i64("voronoi/bodies_A"), (std::vector<int64_t>{2, 2, 2}));
#else
  EXPECT_EQ(vg.attr_int("available"), 0);
#endif

  // lsc-plot on the result: every figure, PNG and PDF, with real content.
  const std::string plot = std::string(LSC_SOURCE_DIR) + "/tools/lsc-plot";
  if (sh("/usr/bin/python3 -c 'import h5py, matplotlib'") != 0)
    GTEST_SKIP() << "/usr/bin/python3 lacks h5py/matplotlib";
  ASSERT_EQ(sh(plot + " " + dir_.string() + " -o " + file("fig")), 0) << err();
  const char* names[] = {"pressure_field_yz", "sampling_layout",   "pressure_vs_z",
                         "pressure_vs_y",     "pressure_vs_time",  "stress_vs_time_A",
                         "packing_vs_time",   "alignment_vs_time", "pressure_ratio_vs_y_AR5",
                         "packing_vs_y_AR5",  "velocity_profile",  "excess_vs_time"};
  // No placeholder figure for an aspect ratio without cases; a caption for every figure.
  EXPECT_FALSE(fs::exists(file("fig/pressure_ratio_vs_y_AR1.png")));
  std::ifstream cj(file("fig/captions.json"));
  const std::string captions((std::istreambuf_iterator<char>(cj)), {});
  for (const char* n : names) {
    EXPECT_GT(fs::file_size(file(std::string("fig/") + n + ".pdf")), 1000u) << n;
    EXPECT_NE(captions.find(std::string("\"") + n + "\": \""), std::string::npos) << n;
    // Pixel statistics: distinct colours and the non-white share of the PNG.
    const std::string py =
        "/usr/bin/python3 -c \"import matplotlib.image as m, numpy as np; "
        "a = m.imread('" +
        file(std::string("fig/") + n + ".png") +
        "')[..., :3]; print(len(np.unique((a * 255).astype(int).reshape(-1, 3), axis=0)), "
        "float((a.min(axis=2) < 0.9).mean()))\"";
    ASSERT_EQ(sh(py), 0) << n << ": " << err();
    std::istringstream in(out());
    int colours = 0;
    double dark = 0;
    in >> colours >> dark;
    EXPECT_GT(colours, 20) << n;
    EXPECT_GT(dark, 0.01) << n;
    if (std::string(n) == "pressure_field_yz") {
      EXPECT_GT(dark, 0.3) << n;  // the colour map fills the axes
    }
  }

  // A second aspect ratio (the same file, relabelled AR 1): the figures
  // across cases get one panel per aspect ratio, side by side.
  const std::string ar1 = file("profiles_ar1.h5");
  fs::copy_file(file("profiles.h5"), ar1);
  ASSERT_EQ(sh("/usr/bin/python3 -c \"import h5py, re; f = h5py.File('" + ar1 +
               "', 'r+'); c = f['config'].asstr()[()]; del f['config']; "
               "f['config'] = re.sub(r'aspect_ratio *= *5', 'aspect_ratio = 1', c)\""),
            0)
      << err();
  ASSERT_EQ(sh(plot + " " + file("profiles.h5") + " " + ar1 + " -o " + file("fig2")), 0) << err();
  EXPECT_TRUE(fs::exists(file("fig2/pressure_ratio_vs_y_AR1.png")));
  const auto width = [&](const std::string& png) {
    if (sh("/usr/bin/python3 -c \"import matplotlib.image as m; print(m.imread('" + png + "').shape[1])\"") !=
        0) {
      ADD_FAILURE() << png << ": " << err();
      return -1;
    }
    return std::stoi(out());
  };
  for (const char* n : {"pressure_vs_z", "excess_vs_time", "pressure_vs_y"})
    EXPECT_EQ(width(file(std::string("fig2/") + n + ".png")),
              2 * width(file(std::string("fig/") + n + ".png")))
        << n;
  // Rod alignment: only the rods' panel.
  EXPECT_EQ(width(file("fig2/alignment_vs_time.png")), width(file("fig/alignment_vs_time.png")));
}

// The paired quantities of one run are consistent with its window means,
// and --from-profiles re-derives the summary from profiles.h5 alone, equal
// to the one lsc-profiles wrote from the fields (the estimators unchanged).
TEST_F(ProfilesTool, PairedQuantitiesAndASummaryFromTheProfilesFile) {
  ASSERT_EQ(run("--fields " + file("fields.h5") + " --snapshots " + file("sheared.h5") + " -o " +
                file("profiles.h5") + " --window 1 3 --voronoi-snapshots 0 --threads 1"),
            0)
      << err();
  auto read = [&](const std::string& name) {
    std::ifstream js(file(name));
    return std::string((std::istreambuf_iterator<char>(js)), {});
  };
  const std::string summary = read("summary.json");
  auto value = [&](const std::string& key, int i = -1) {
    auto at = summary.find("\"" + key + "\": ");
    if (at == std::string::npos) return std::nan("");
    at += key.size() + 4;
    for (int k = 0; k <= i; ++k) at = summary.find_first_of(k ? "," : "[", at) + 1;
    return std::strtod(summary.c_str() + at, nullptr);
  };
  EXPECT_NEAR(value("p_excess_mid"), value("p_A") - value("p_B"), 1e-9);
  EXPECT_GT(value("p_excess_mid"), 0);  // the Gaussian excess at A
  EXPECT_NEAR(value("p_ratio_excess"), value("p_A") / value("p_B") - 1, 1e-12);
  EXPECT_NEAR(value("slice_drop_A", 0), value("p_A_slices", 0) - value("p_A_slices", 1), 1e-9);
  EXPECT_NEAR(value("slice_drop_B", 1), value("p_B_slices", 1) - value("p_B_slices", 2), 1e-9);
  EXPECT_GT(value("slice_drop_B", 0), 0);  // hydrostatic: P falls with z
  EXPECT_NEAR(value("k_A_minus_B"), value("k_A") - value("k_B"), 1e-12);
  // The filled bed (snapshot 0) has no Gaussian excess at A: 50 k Pa, k = 0.
  EXPECT_NEAR(value("p_excess_mid_start"), 0, 1e-9);
  EXPECT_GT(value("p_excess_mid"), value("p_excess_mid_start"));
  // ... and is uniform in y: its tiles have no spread (the value is written).
  EXPECT_NEAR(value("sigma_zz_A_start_se"), 0, 1e-9);
  EXPECT_NEAR(value("sigma_zz_A_change_se"), value("sigma_zz_A_se"), 1e-9);
  EXPECT_NEAR(value("strain_per_second"), cfg_.shear_speed / cfg_.wall_diameter, 1e-12);
  // The wide B (0.06-0.095 m) lies in the same grid columns as B (0.06-0.1 m).
  EXPECT_NEAR(value("p_B_wide"), value("p_B"), 1e-9);
  EXPECT_NEAR(value("p_excess_mid_wide"), value("p_A") - value("p_B_wide"), 1e-9);
  EXPECT_NEAR(value("delta_p_wide", 0), value("delta_p", 0), 1e-9);
  ASSERT_EQ(run("--from-profiles " + file("profiles.h5") + " --summary " + file("again.json")), 0) << err();
  EXPECT_EQ(read("again.json"), summary);
  // Misuse: no --summary, fields as well, a window, a file of another kind.
  EXPECT_EQ(run("--from-profiles " + file("profiles.h5")), 2);
  EXPECT_NE(run("--from-profiles " + file("profiles.h5") + " --fields " + file("fields.h5") + " --summary " +
                file("x.json")),
            0);
  EXPECT_EQ(run("--from-profiles " + file("profiles.h5") + " --summary " + file("x.json") + " --window 1 2"),
            2);
  EXPECT_EQ(run("--from-profiles " + file("fields.h5") + " --summary " + file("x.json")), 1);
  EXPECT_NE(err().find("expected 'profiles'"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(file("x.json")));
}

TEST_F(ProfilesTool, BadInputFailsWithOneLineAndLeavesOutputUntouched) {
  {
    std::ofstream o(file("profiles.h5"));
    o << "keep";
  }
  // The config's window [400, 500] s holds no snapshot.
  EXPECT_EQ(run("--fields " + file("fields.h5") + " --snapshots " + file("sheared.h5") + " -o " +
                file("profiles.h5")),
            1);
  const std::string e = err();
  EXPECT_NE(e.find("window"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  // Files swapped: wrong kinds.
  EXPECT_EQ(run("--fields " + file("sheared.h5") + " --snapshots " + file("fields.h5") + " -o " +
                file("profiles.h5") + " --window 1 3"),
            1);
  EXPECT_NE(err().find("expected 'fields'"), std::string::npos) << err();
  EXPECT_EQ(run("--fields " + file("missing.h5") + " --snapshots " + file("sheared.h5") + " -o " +
                file("profiles.h5") + " --window 1 3"),
            1);
  EXPECT_EQ(run("--fields " + file("fields.h5") + " --snapshots " + file("sheared.h5") + " -o " +
                file("profiles.h5") + " --window 3 1"),
            2);
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run("--version"), 0);
  std::ifstream in(file("profiles.h5"));
  std::string s;
  in >> s;
  EXPECT_EQ(s, "keep");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // lsc-plot: a non-profiles input is a one-line error.
  const std::string plot = std::string(LSC_SOURCE_DIR) + "/tools/lsc-plot";
  if (sh("/usr/bin/python3 -c 'import h5py, matplotlib'") == 0) {
    EXPECT_NE(sh(plot + " " + file("fields.h5") + " -o " + file("fig")), 0);
    EXPECT_NE(err().find("profiles"), std::string::npos) << err();
  }
}
