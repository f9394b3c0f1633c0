// Tests for libcommon/coarsegrain: packing fraction of simple cubic and FCC
// lattices, velocity and kinetic stress of known motions, the contact stress
// of a pressed pair against f (x) l / V cell by cell, conservation of the
// branch split (with rods, walls and periodic images), a settled bed whose
// sigma_zz carries the weight above, the bed height, and lsc-coarsegrain end
// to end. Expected values are computed here, independently of the library.
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <vector>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/analysis/fields_file.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/engine/material.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/engine/simulation.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/steady.hpp"

namespace fs = std::filesystem;
using namespace lsc;

namespace {

Scalar ball(Scalar r) { return 4.0 / 3.0 * kPi * r * r * r; }

int32_t add_sphere(State& s, const Vec3& x, Scalar r) {
  return add_body(s, x, Quat::Identity(), {Vec3::Zero()}, {r}, s.material.density);
}

// Two spheres of radius r = 0.1 in a box 1 x 2 x 2, the first at xa, the
// second 0.19 away along an oblique direction, pressed at p by a force fab
// with a tangential part.
struct ObliquePair {
  State s;
  Scalar r = 0.1;
  Vec3 xa, dir, xb, p, fab;
};
ObliquePair oblique_pair(const Vec3& xa) {
  ObliquePair o;
  o.s.domain.lo = Vec3(0, -1, -1);
  o.s.domain.hi = Vec3(1, 1, 1);
  o.xa = xa;
  o.dir = Vec3(0.3, -0.5, 0.8).normalized();
  o.xb = xa - (2 * o.r - 0.01) * o.dir;
  add_sphere(o.s, o.xa, o.r);
  add_sphere(o.s, o.xb, o.r);
  o.p = xa - (o.r - 0.005) * o.dir;
  o.fab = 3.0 * o.dir + Vec3(0.2, 0.1, -0.05);
  return o;
}

Scalar sum(const std::vector<Scalar>& a) {
  Scalar t = 0;
  for (Scalar v : a) t += v;
  return t;
}

// Length of [a, b] ∩ [lo, hi] (a <= b).
Scalar interval_overlap(Scalar a, Scalar b, Scalar lo, Scalar hi) {
  return std::max(Scalar(0), std::min(b, hi) - std::max(a, lo));
}

// A lattice of equal spheres with cubic cell a: n unit cells per axis,
// basis in units of a; x periodic with period n[0] a, the centres at
// x = (i + b_x) a also beyond the box (unwrapped) for some of them.
State lattice(Scalar a, Scalar r, const std::vector<Vec3>& basis, int nx, int ny, int nz,
              const Vec3& origin) {
  State s;
  s.domain.lo = Vec3(0, -10 * a, -10 * a);
  s.domain.hi = Vec3(nx * a, 20 * a, 20 * a);
  s.domain.periodic = {true, false, false};
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        for (const Vec3& b : basis) {
          Vec3 x = origin + a * (Vec3(i, j, k) + b);
          if ((i + j + k) % 3 == 0) x.x() += nx * a;  // an unwrapped image, same system
          add_sphere(s, x, r);
        }
  return s;
}

struct LatticeCase {
  const char* name;
  std::vector<Vec3> basis;
  Scalar r_over_a, phi, plane_spacing;  // plane spacing along y and z, in units of a
};

void check_lattice(const LatticeCase& lc) {
  const Scalar a = 1.3e-3, r = lc.r_over_a * a;
  const int nx = 3, ny = 6, nz = 5;
  const Vec3 origin(0.2 * a, 0.31 * a, 0.17 * a);
  const State s = lattice(a, r, lc.basis, nx, ny, nz, origin);
  Grid g;
  g.x_length = nx * a;
  g.hy = a;
  g.hz = a;  // whole unit cells: every interior cell holds the lattice fraction
  g.y0 = origin.y() - 1.77 * a;
  g.z0 = origin.z() - 1.42 * a;
  g.ny = ny + 4;
  g.nz = nz + 4;
  const Fields f = CoarseGrainer(s, g).compute(s, {});
  // Total volume: sum phi V_cell = N (4/3) pi r^3.
  const Scalar total = Scalar(s.num_spheres()) * ball(r);
  EXPECT_NEAR(sum(f.phi) * g.cell_volume(), total, 1e-12 * total) << lc.name;
  EXPECT_NEAR(f.outside_volume, 0, 1e-12 * total);
  // Interior: cells inside the region where the finite lattice looks infinite,
  // [first plane - spacing + r, last plane + spacing - r] on y and z.
  Scalar cmin_y = 1e9, cmax_y = -1e9, cmin_z = 1e9, cmax_z = -1e9;
  for (const Vec3& x : s.spheres.x) {
    cmin_y = std::min(cmin_y, x.y());
    cmax_y = std::max(cmax_y, x.y());
    cmin_z = std::min(cmin_z, x.z());
    cmax_z = std::max(cmax_z, x.z());
  }
  const Scalar p = lc.plane_spacing * a;
  int interior = 0;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int iz = 0; iz < g.nz; ++iz) {
      const Scalar y0 = g.y0 + iy * g.hy, z0 = g.z0 + iz * g.hz;
      const bool inside = y0 >= cmin_y - p + r && y0 + g.hy <= cmax_y + p - r && z0 >= cmin_z - p + r &&
                          z0 + g.hz <= cmax_z + p - r;
      const Scalar phi = f.phi[iy * g.nz + iz];
      if (inside) {
        ++interior;
        EXPECT_NEAR(phi, lc.phi, 1e-12) << lc.name << " cell " << iy << "," << iz;
      }
      EXPECT_LE(phi, lc.phi + 1e-12);
    }
  EXPECT_GE(interior, 12) << lc.name;
}

}  // namespace

TEST(CoarseGrain, SimpleCubicLatticePackingFraction) {
  check_lattice({"simple cubic", {Vec3(0.5, 0.5, 0.5)}, 0.5, kPi / 6, 1.0});
}

TEST(CoarseGrain, FccLatticePackingFraction) {
  // Conventional cubic cell, 4 spheres touching along the face diagonals.
  check_lattice({"fcc",
                 {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)},
                 std::sqrt(2.0) / 4,
                 kPi / (3 * std::sqrt(2.0)),
                 0.5});
}

TEST(CoarseGrain, CellSizeThatIsNotAPeriodStillConservesVolume) {
  const Scalar a = 1e-3;
  const State s = lattice(a, 0.5 * a, {Vec3(0.5, 0.5, 0.5)}, 4, 5, 5, Vec3::Zero());
  Grid g;
  g.x_length = 4 * a;
  g.hy = g.hz = 0.37 * a;
  g.y0 = g.z0 = -0.1 * a;
  g.ny = g.nz = 16;
  const Fields f = CoarseGrainer(s, g).compute(s, {});
  const Scalar total = 100 * ball(0.5 * a);
  EXPECT_NEAR(sum(f.phi) * g.cell_volume(), total, 1e-12 * total);
  for (Scalar phi : f.phi) {
    EXPECT_GE(phi, 0);
    EXPECT_LE(phi, 1 + 1e-12);
  }
  // Spheres outside the grid are reported, not lost silently.
  g.ny = 8;
  const Fields h = CoarseGrainer(s, g).compute(s, {});
  EXPECT_NEAR(sum(h.phi) * g.cell_volume() + h.outside_volume, total, 1e-12 * total);
  EXPECT_GT(h.outside_volume, 0.3 * total);
}

TEST(CoarseGrain, VelocityIsMomentumWeightedAndKineticStressIsTheFluctuation) {
  State s;
  s.domain.lo = Vec3(0, -1, 0);
  s.domain.hi = Vec3(0.1, 1, 1);
  const Scalar r = 1e-3, rho = s.material.density, m = rho * ball(r);
  // Sphere A centred on the cell face y = 0 (half in each cell), sphere B in cell 1.
  add_sphere(s, Vec3(0.01, 0, 5e-3), r);
  add_sphere(s, Vec3(0.03, 4e-3, 5e-3), r);
  s.bodies.v[0] = Vec3(0.1, 0.2, -0.3);
  s.bodies.v[1] = Vec3(-0.4, 0.05, 0.1);
  // A rod of 3 spheres along x spinning about z, in cell 2.
  const int32_t rod = add_body(s, Vec3(0.05, 15e-3, 5e-3), Quat::Identity(),
                               {Vec3(-2 * r, 0, 0), Vec3(0, 0, 0), Vec3(2 * r, 0, 0)}, {r, r, r}, rho);
  const Scalar omega = 30;
  s.bodies.v[rod] = Vec3(0.02, 0, 0);
  s.bodies.w[rod] = Vec3(0, 0, omega);
  // A wall sphere moving fast in cell 1 must not count.
  add_wall_sphere(s, Vec3(0.07, 5e-3, 5e-3), r, Vec3(5, 5, 5));
  update_sphere_positions(s);

  Grid g;
  g.x_length = 0.1;
  g.y0 = -10e-3;
  g.hy = 10e-3;
  g.ny = 3;
  g.z0 = 0;
  g.hz = 10e-3;
  g.nz = 1;
  const Fields f = CoarseGrainer(s, g).compute(s, {});
  const Scalar V = g.cell_volume();
  // Cell 0: half of A.
  EXPECT_NEAR(f.phi[0], 0.5 * ball(r) / V, 1e-14);
  EXPECT_NEAR(f.mass[0], 0.5 * m, 1e-12 * m);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(f.v[d], s.bodies.v[0][d], 1e-14);
  // Cell 1: half of A + B: v = (m/2 vA + m vB) / (3m/2).
  const Vec3 v1 = (0.5 * s.bodies.v[0] + s.bodies.v[1]) / 1.5;
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(f.v[3 + d], v1[d], 1e-14);
  EXPECT_NEAR(f.phi[1], 1.5 * ball(r) / V, 1e-14);
  // Kinetic stress of cell 1: sum m_s (v_s - v1)(v_s - v1) / V.
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const Scalar e = (0.5 * m * (s.bodies.v[0][a] - v1[a]) * (s.bodies.v[0][b] - v1[b]) +
                        m * (s.bodies.v[1][a] - v1[a]) * (s.bodies.v[1][b] - v1[b])) /
                       V;
      EXPECT_NEAR(f.stress_kinetic[9 + 3 * a + b], e, 1e-12 * std::abs(e) + 1e-18);
    }
  // Cell 2: the rod; spheres move at (0.02, -2 r omega, 0), (0.02, 0, 0), (0.02, 2 r omega, 0).
  EXPECT_NEAR(f.v[6], 0.02, 1e-14);
  EXPECT_NEAR(f.v[7], 0, 1e-14);
  const Scalar syy = 2 * m * (2 * r * omega) * (2 * r * omega) / V;
  EXPECT_NEAR(f.stress_kinetic[18 + 4], syy, 1e-12 * syy);
  EXPECT_NEAR(f.stress_kinetic[18 + 0], 0, 1e-12 * syy);
  EXPECT_NEAR(f.stress_kinetic[18 + 1], 0, 1e-12 * syy);
  EXPECT_NEAR(f.pressure[2], syy / 3, 1e-12 * syy);
  // Kinetic stress only: contact part zero, total = kinetic.
  for (std::size_t e = 0; e < f.stress.size(); ++e) {
    EXPECT_EQ(f.stress_contact[e], 0);
    EXPECT_EQ(f.stress[e], f.stress_kinetic[e]);
  }
}

TEST(CoarseGrain, EmptyCellsHaveNaNVelocityAndZeroStress) {
  State s;
  add_sphere(s, Vec3(0.5, 0.25, 0.25), 0.1);
  Grid g;
  g.x_length = 1;
  g.y0 = 0;
  g.z0 = 0;
  g.hy = g.hz = 0.5;
  g.ny = g.nz = 2;
  const Fields f = CoarseGrainer(s, g).compute(s, {});
  EXPECT_FALSE(std::isnan(f.v[0]));
  for (int c = 1; c < 4; ++c) {
    EXPECT_TRUE(std::isnan(f.v[3 * c]));
    EXPECT_EQ(f.phi[c], 0);
    EXPECT_EQ(f.pressure[c], 0);
  }
}

// Two spheres of radius 1 along y, overlapping by 0.15, pressed apart by F,
// on a row of 7 cells of 0.6 along y.
struct PressedPair {
  static constexpr Scalar F = 2.5, yi = 1.1, yj = -0.75, xi = 0.15;
  State s;
  Vec3 p;  // contact point x_i - (R_i - xi/2) n
  std::vector<Contact> contacts;
  Grid g;
  PressedPair() {
    s.domain.lo = Vec3(0, -3, -1);
    s.domain.hi = Vec3(3, 3, 2);
    add_sphere(s, Vec3(0.37, yi, 0.5), 1);
    add_sphere(s, Vec3(0.37, yj, 0.5), 1);
    p = Vec3(0.37, yi - (1 - 0.5 * xi), 0.5);
    contacts = {{0, 1, 0, 1, p, Vec3(0, F, 0), Vec3::Zero()}};
    g.x_length = 3;
    g.y0 = -2;
    g.hy = 0.6;
    g.ny = 7;
    g.z0 = 0;
    g.hz = 1;
    g.nz = 1;
  }
};

TEST(CoarseGrain, PressedPairContactStressCellByCell) {
  const PressedPair pair;
  const Scalar F = pair.F, yi = pair.yi, yj = pair.yj;
  const Grid& g = pair.g;
  const Fields f = CoarseGrainer(pair.s, g).compute(pair.s, pair.contacts);
  const Scalar V = g.cell_volume();
  Scalar total_yy = 0;
  for (int iy = 0; iy < g.ny; ++iy) {
    // sigma_yy = F |l| (length of the branch inside the cell / |l|) / V, compression > 0.
    const Scalar len = interval_overlap(yj, yi, g.y0 + iy * g.hy, g.y0 + (iy + 1) * g.hy);
    const Scalar* t = &f.stress_contact[9 * iy];
    EXPECT_NEAR(t[4], F * len / V, 1e-14) << "cell " << iy;
    for (int e = 0; e < 9; ++e)
      if (e != 4) {
        EXPECT_EQ(t[e], 0) << "cell " << iy << " component " << e;
      }
    EXPECT_NEAR(f.pressure[iy], F * len / (3 * V), 1e-14);
    total_yy += t[4] * V;
  }
  // Summed over the grid: f (x) l with l = x_i - x_j.
  EXPECT_NEAR(total_yy, F * (yi - yj), 1e-13);
  EXPECT_GT(f.stress_contact[9 * 3 + 4], 0);  // compression positive
}

TEST(CoarseGrain, ObliquePairAndWallContactSumToFTimesBranch) {
  ObliquePair o = oblique_pair(Vec3(0.5, 0.12, 0.23));
  State& s = o.s;
  const Vec3 &xa = o.xa, &xb = o.xb, &p = o.p, &fab = o.fab;
  add_wall_sphere(s, Vec3(0.2, 0.05, -0.1), o.r, Vec3::Zero());
  update_sphere_positions(s);
  // Wall contact: sphere 1 on the wall sphere (index 2); the wall is body j.
  const Vec3 pw = xb + Vec3(0.02, -0.01, -0.09), fw(0.1, -0.3, 1.7);
  const std::vector<Contact> contacts = {{0, 1, 0, 1, p, fab, Vec3::Zero()},
                                         {2, 1, 2, 1, pw, -fw, Vec3::Zero()}};
  Grid g;
  g.x_length = 1;
  g.y0 = -0.3;
  g.z0 = -0.2;
  g.hy = g.hz = 0.045;
  g.ny = g.nz = 16;
  const Fields f = CoarseGrainer(s, g).compute(s, contacts);
  // sum_c V sigma_c = f_ab (x) (x_a - x_b) + f_w (x) (x_b - p_w) (particle side only).
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      Scalar got = 0;
      for (std::size_t c = 0; c < g.size(); ++c) got += f.stress_contact[9 * c + 3 * a + b];
      got *= g.cell_volume();
      const Scalar expect = fab[a] * (xa[b] - xb[b]) + fw[a] * (xb[b] - pw[b]);
      EXPECT_NEAR(got, expect, 1e-14) << a << b;
    }
}

TEST(CoarseGrain, BranchSplitConservesWithRodsWallsAndPeriodicImages) {
  // Rods of 3 spheres in a box periodic in x and y; some bodies unwrapped by
  // whole periods; random contacts between nearby spheres and with a floor of
  // wall spheres; forces at arbitrary points near the pair.
  const Scalar L = 12e-3;
  State s;
  s.domain.lo = Vec3(0, 0, -2e-3);
  s.domain.hi = Vec3(L, L, 14e-3);
  s.domain.periodic = {true, true, false};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<Scalar> u(0, 1);
  std::normal_distribution<Scalar> gauss(0, 1);
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  for (int n = 0; n < 60; ++n) {
    rod_shape(2e-3 * (0.8 + 0.4 * u(rng)), 3, off, rad);
    const Vec3 x(u(rng) * L, u(rng) * L, 1e-3 + 10e-3 * u(rng));
    const Quat q = Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
    add_body(s, x, q, off, rad, s.material.density);
  }
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) add_wall_sphere(s, Vec3(i * 2e-3, j * 2e-3, 0), 1e-3, Vec3::Zero());
  const int n_particles = 60;
  for (int b = 0; b < n_particles; b += 5) s.bodies.x[b] += Vec3(L * (b % 2 ? 1 : -1), b % 3 ? L : -2 * L, 0);
  update_sphere_positions(s);

  std::vector<Contact> contacts;
  Eigen::Matrix3d expect = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < s.num_spheres(); ++i)
    for (std::size_t j = i + 1; j < s.num_spheres(); ++j) {
      const int32_t bi = s.spheres.body[i], bj = s.spheres.body[j];
      if (bi == bj || (s.bodies.kinematic[bi] && s.bodies.kinematic[bj])) continue;
      const Vec3 d = minimum_image(s.spheres.x[i] - s.spheres.x[j], s.domain);
      if (d.norm() > 1.2 * (s.spheres.r[i] + s.spheres.r[j])) continue;
      const Vec3 shift = s.spheres.x[i] - d - s.spheres.x[j];  // x_j + shift is next to x_i
      const Vec3 p = s.spheres.x[i] - 0.5 * d + 1e-4 * Vec3(gauss(rng), gauss(rng), gauss(rng));
      const Vec3 f(gauss(rng), gauss(rng), gauss(rng));
      contacts.push_back({int32_t(i), int32_t(j), bi, bj, p, f, shift});
      // Expected: f (x) (x_bi - p) + (-f) (x) (x_bj + shift - p), walls left out.
      if (!s.bodies.kinematic[bi]) expect += f * (s.bodies.x[bi] - p).transpose();
      if (!s.bodies.kinematic[bj]) expect += -f * (s.bodies.x[bj] + shift - p).transpose();
    }
  ASSERT_GT(contacts.size(), 40u);
  int wall_contacts = 0;
  for (const Contact& c : contacts) wall_contacts += s.bodies.kinematic[c.bi] || s.bodies.kinematic[c.bj];
  ASSERT_GT(wall_contacts, 3);

  Grid g;  // one period in y (periodic images), all of the material in z
  g.x_length = L;
  g.y0 = 0;
  g.ny = 7;
  g.hy = L / g.ny;
  g.z0 = -2e-3;
  g.nz = 9;
  g.hz = 16e-3 / g.nz;
  const Fields f = CoarseGrainer(s, g).compute(s, contacts);
  auto integral = [&](const Fields& fi) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (std::size_t c = 0; c < g.size(); ++c)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m(a, b) += fi.stress_contact[9 * c + 3 * a + b] * g.cell_volume();
    return m;
  };
  const Eigen::Matrix3d got = integral(f);
  EXPECT_LT((got - expect).cwiseAbs().maxCoeff(), 1e-12 * expect.cwiseAbs().maxCoeff())
      << "got\n"
      << got << "\nexpected\n"
      << expect;
  // Branch vectors from the contact spheres' centres: f (x) (x_si - p), the
  // rods' internal lever arms f (x) (x_b - x_s) left out.
  Eigen::Matrix3d spheres = Eigen::Matrix3d::Zero();
  for (const Contact& c : contacts) {
    if (!s.bodies.kinematic[c.bi]) spheres += c.force * (s.spheres.x[c.si] - c.point).transpose();
    if (!s.bodies.kinematic[c.bj]) spheres += -c.force * (s.spheres.x[c.sj] + c.shift - c.point).transpose();
  }
  const Eigen::Matrix3d by_sphere =
      integral(CoarseGrainer(s, g, CgMethod::kExact, 0, CgBranch::kSphere).compute(s, contacts));
  EXPECT_LT((by_sphere - spheres).cwiseAbs().maxCoeff(), 1e-12 * spheres.cwiseAbs().maxCoeff());
  EXPECT_GT((by_sphere - got).cwiseAbs().maxCoeff(), 0.05 * got.cwiseAbs().maxCoeff());  // rods: they differ
  // The packing fraction with y images holds all the particle volume.
  Scalar vol = 0;
  for (std::size_t k = 0; k < s.num_spheres(); ++k)
    if (!s.bodies.kinematic[s.spheres.body[k]]) vol += ball(s.spheres.r[k]);
  EXPECT_NEAR(sum(f.phi) * g.cell_volume(), vol, 1e-12 * vol);
  EXPECT_NEAR(f.outside_volume, 0, 1e-12 * vol);
  // Same result on one thread and on two (fixed blocks).
  omp_set_num_threads(1);
  const Fields f1 = CoarseGrainer(s, g).compute(s, contacts);
  omp_set_num_threads(2);
  const Fields f2 = CoarseGrainer(s, g).compute(s, contacts);
  EXPECT_EQ(f1.stress, f2.stress);
  EXPECT_EQ(f1.phi, f2.phi);
}

namespace {

// A bed of ~300 spheres settled by the engine on a floor of fixed wall
// spheres in a box periodic in x and y (built once, ~10-20 s).
struct SettledBed {
  State state;
  std::vector<std::vector<Contact>> contacts;  // last snapshots
  std::vector<State> snapshots;
  Scalar kinetic = 0;
};

const SettledBed& settled_bed() {
  static SettledBed bed = [] {
    SettledBed b;
    State& s = b.state;
    const Scalar L = 12e-3, d = 2e-3, spacing = 2.4e-3;
    s.domain.lo = Vec3(0, 0, -1.5e-3);
    s.domain.hi = Vec3(L, L, 40e-3);
    s.domain.periodic = {true, true, false};
    s.material.friction = 0.5;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<Scalar> u(-1, 1);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        add_wall_sphere(s, Vec3((i + 0.5) * d, (j + 0.5) * d, 0), 0.5 * d, Vec3::Zero());
    // 12 layers of 5 x 5 spheres of diameter d (1 +- 10 %), jittered sideways.
    for (int k = 0; k < 12; ++k)
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
          const Scalar r = 0.5 * d * (1 + 0.1 * u(rng));
          add_sphere(s,
                     Vec3((i + 0.5) * spacing + 0.1e-3 * u(rng), (j + 0.5) * spacing + 0.1e-3 * u(rng),
                          2.5e-3 + k * spacing),
                     r);
        }
    const Scalar dt = default_time_step(0.9e-3, s.material);
    Simulation sim(s, dt, 0.2e-3);
    // Settle until the kinetic energy is below 1e-9 of N m g d (or 1 s).
    const Scalar scale = 300 * s.material.density * ball(1e-3) * 9.81 * d;
    const int64_t chunk = static_cast<int64_t>(0.01 / dt);
    for (int n = 0; n < 100; ++n) {
      sim.run(chunk);
      if (n >= 20 && sim.kinetic_energy() < 1e-9 * scale) break;
    }
    // Ten snapshots over the next 10 ms (a time average, as in the tool).
    for (int k = 0; k < 10; ++k) {
      sim.run(chunk / 10);
      b.snapshots.push_back(s);
      b.contacts.push_back(sim.contacts());
    }
    b.kinetic = sim.kinetic_energy() / scale;
    return b;
  }();
  return bed;
}

}  // namespace

TEST(CoarseGrain, SettledBedCarriesItsWeight) {
  const SettledBed& bed = settled_bed();
  const State& s = bed.state;
  EXPECT_LT(bed.kinetic, 1e-8);
  const Scalar L = 12e-3, g0 = 9.81, A = L * L;
  Grid g;
  g.x_length = L;
  g.y0 = 0;
  g.ny = 3;
  g.hy = L / 3;
  g.z0 = 0;
  g.hz = 2e-3;  // one diameter
  g.nz = 16;
  const CoarseGrainer cg(s, g);
  FieldsAccumulator acc;
  for (std::size_t k = 0; k < bed.snapshots.size(); ++k)
    acc.add(cg.compute(bed.snapshots[k], bed.contacts[k]));
  const Fields f = acc.mean();
  const State& last = bed.snapshots.back();
  // Bed top: highest particle top.
  Scalar top = 0;
  for (std::size_t k = 0; k < last.num_spheres(); ++k)
    if (!last.bodies.kinematic[last.spheres.body[k]])
      top = std::max(top, last.spheres.x[k].z() + last.spheres.r[k]);
  // Below the highest particle-wall contact the wall spheres carry part of the weight.
  Scalar floor = 0;
  for (const Contact& c : bed.contacts.back())
    if (last.bodies.kinematic[c.bi] || last.bodies.kinematic[c.bj]) floor = std::max(floor, c.point.z());
  int checked = 0;
  Scalar worst_com = 0, worst_vol = 0;
  for (int iz = 0; iz < g.nz; ++iz) {
    const Scalar z0 = g.z0 + iz * g.hz, z1 = z0 + g.hz;
    if (z0 < floor || z1 > top - 2e-3) continue;  // leave out the floor and the top diameter
    // Independent expectations for the slab average of sigma_zz:
    //  (a) point masses at the centres: (g / (A hz)) sum_b m_b |[z0, z1] ∩ (-inf, z_b]|
    //      (exact for the branch-vector stress of a bed in equilibrium);
    //  (b) mass spread over the sphere volume: weight above each height, by
    //      spherical caps, averaged over the slab with Simpson's rule.
    Scalar com = 0;
    for (std::size_t b = 0; b < last.num_bodies(); ++b)
      if (!last.bodies.kinematic[b])
        com += last.bodies.mass[b] * std::clamp(last.bodies.x[b].z() - z0, Scalar(0), g.hz);
    com *= g0 / (A * g.hz);
    auto weight_above = [&](Scalar z) {  // sum_s rho V(sphere above z) g / A
      Scalar w = 0;
      for (std::size_t k = 0; k < last.num_spheres(); ++k) {
        if (last.bodies.kinematic[last.spheres.body[k]]) continue;
        const Scalar r = last.spheres.r[k], h = last.spheres.x[k].z() + r - z;  // cap height
        const Scalar cap = h <= 0 ? 0 : h >= 2 * r ? ball(r) : kPi * h * h * (3 * r - h) / 3;
        w += last.material.density * cap;
      }
      return w * g0 / A;
    };
    Scalar vol = 0;
    const int m = 40;
    for (int i = 0; i <= m; ++i)
      vol += (i == 0 || i == m ? 1 : i % 2 ? 4 : 2) * weight_above(z0 + g.hz * i / m);
    vol /= 3 * m;
    Scalar szz = 0, sxz = 0, syz = 0, sxx = 0, syy = 0;
    for (int iy = 0; iy < g.ny; ++iy) {
      const Scalar* t = &f.stress[9 * (iy * g.nz + iz)];
      sxx += t[0] / g.ny;
      syy += t[4] / g.ny;
      szz += t[8] / g.ny;
      sxz += t[2] / g.ny;
      syz += t[5] / g.ny;
    }
    worst_com = std::max(worst_com, std::abs(szz / com - 1));
    worst_vol = std::max(worst_vol, std::abs(szz / vol - 1));
    EXPECT_NEAR(szz, com, 0.01 * com) << "row " << iz << " z " << z0;
    EXPECT_NEAR(szz, vol, 0.03 * vol) << "row " << iz << " z " << z0;
    EXPECT_LT(std::abs(sxz), 0.05 * szz);
    EXPECT_LT(std::abs(syz), 0.05 * szz);
    EXPECT_GT(sxx, 0);  // compression positive
    EXPECT_GT(syy, 0);
    ++checked;
  }
  EXPECT_GE(checked, 4);
  std::printf(
      "  settled bed: KE = %.3g N m g d, %d rows, worst |szz/weight - 1| = %.3g (centres), "
      "%.3g (volumes)\n",
      bed.kinetic, checked, worst_com, worst_vol);
}

TEST(CoarseGrain, BedHeightOfTheSettledBed) {
  const SettledBed& bed = settled_bed();
  const State& s = bed.snapshots.back();
  // Independent estimate: the particle volume spread over the area at the
  // bulk packing fraction, measured here by exact caps in the lower half.
  const Scalar L = 12e-3, A = L * L;
  Scalar vol = 0, zmin = 1e9;
  for (std::size_t k = 0; k < s.num_spheres(); ++k)
    if (!s.bodies.kinematic[s.spheres.body[k]]) {
      vol += ball(s.spheres.r[k]);
      zmin = std::min(zmin, s.spheres.x[k].z() - s.spheres.r[k]);
    }
  // H from the fields on a fine grid (rows of d/8) and on a coarse one (d/2).
  auto height = [&](Scalar hz) {
    Grid g;
    g.x_length = L;
    g.y0 = 0;
    g.ny = 3;
    g.hy = L / 3;
    g.z0 = 0;
    g.hz = hz;
    g.nz = static_cast<int>(std::ceil(30e-3 / hz));
    const Fields f = CoarseGrainer(s, g).compute(s, {});
    return bed_height(g.z_centres(), row_mean_phi(g, f.phi));
  };
  const Scalar H = height(0.25e-3);
  ASSERT_TRUE(std::isfinite(H));
  // H - zmin times a packing fraction of 0.5 .. 0.66 holds the volume.
  EXPECT_GT(H - zmin, vol / (0.66 * A));
  EXPECT_LT(H - zmin, vol / (0.50 * A));
  EXPECT_NEAR(height(1e-3), H, 0.5e-3);
  std::printf("  settled bed: H = %.4g mm (rows of d/8), %.4g mm (rows of d/2), volume / (0.6 A) = %.4g mm\n",
              H * 1e3, height(1e-3) * 1e3, (zmin + vol / (0.6 * A)) * 1e3);
}

TEST(CoarseGrain, DefaultGridFollowsTheConfig) {
  SceneConfig cfg;
  State s;
  const Vec3 len = cfg.cell_length();
  s.domain.lo = Vec3(0, -0.5 * len.y() - 5e-3, -5e-3);
  s.domain.hi = Vec3(len.x(), 0.5 * len.y() + 5e-3, len.z());
  add_sphere(s, Vec3(0.1, 0, 0.5e-3), 3e-3);  // reaches 2.5 mm below z = 0
  update_sphere_positions(s);
  const Scalar h = default_cell_size(cfg);
  EXPECT_DOUBLE_EQ(h, 1.9e-3);  // a quarter of a mean diameter (spheres)
  const Grid g = default_grid(s, cfg, h);
  EXPECT_EQ(g.ny % 2, 1);
  EXPECT_LE(g.hy, h);
  EXPECT_GT(g.hy, 0.9 * h);
  EXPECT_NEAR(g.y0, -0.5 * len.y(), 1e-15);
  EXPECT_NEAR(g.y0 + g.ny * g.hy, 0.5 * len.y(), 1e-15);
  EXPECT_NEAR(g.z0, -2 * h, 1e-15);  // whole cells down to the sphere 2.5 mm below 0
  EXPECT_NEAR(g.z0 + g.nz * g.hz, len.z(), 1e-12);
  EXPECT_LE(g.hz, h * (1 + 1e-12));  // to rounding
  EXPECT_DOUBLE_EQ(g.x_length, len.x());
  cfg.aspect_ratio = 5;
  EXPECT_NEAR(default_cell_size(cfg), 0.5 * 7.6e-3 / std::cbrt(5.0), 1e-15);
  cfg.cg_cell_size = 5e-3;
  EXPECT_DOUBLE_EQ(default_cell_size(cfg), 5e-3);
}

// ---------------------------------------------------------------------------
// lsc-coarsegrain end to end.

namespace {

// A whole float64 dataset of any shape.
std::vector<Scalar> read_all(const h5::File& f, const std::string& name) {
  const std::vector<hsize_t> dims = f.shape(name);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<Scalar> a(n);
  h5::Handle d(H5Dopen2(f.id(), name.c_str(), H5P_DEFAULT));
  if (!d.valid() || H5Dread(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data()) < 0)
    throw Error("cannot read " + name);
  return a;
}

class Tool : public ::testing::Test {
 protected:
  void SetUp() override {
    exe_ = std::string(LSC_BIN_DIR) + "/lsc-coarsegrain";
    if (!fs::exists(exe_)) GTEST_SKIP() << exe_ << " not built";
    dir_ = fs::path("/tmp") / ("lsc_test_cg_" + std::to_string(::getpid()) + "_" +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string file(const std::string& n) const { return (dir_ / n).string(); }
  int run(const std::string& args) const {
    const std::string cmd = exe_ + " " + args + " >" + file("out.txt") + " 2>" + file("err.txt");
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  std::string err() const {
    std::ifstream in(file("err.txt"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  // A small sheared.h5: a split floor of wall spheres moving at +-V0/2 and
  // spheres with the erf velocity profile of a band of width w, 6 snapshots
  // at t = 0, 1, ..., 5 s.
  void write_snapshots(const std::string& path, Scalar w) {
    SceneConfig cfg;
    cfg.wall_diameter = 2e-3;
    cfg.size = Vec3(6, 12, 6);
    cfg.mean_diameter = 2e-3;
    cfg.cg_cell_size = 2e-3;
    cfg.window_begin = 2;
    cfg.window_end = 4;
    const Vec3 len = cfg.cell_length();
    State s;
    s.domain.lo = Vec3(0, -0.5 * len.y() - 1e-3, -1e-3);
    s.domain.hi = Vec3(len.x(), 0.5 * len.y() + 1e-3, len.z());
    s.domain.periodic = {true, false, false};
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 12; ++j) {
        const Scalar y = -0.5 * len.y() + (j + 0.5) * 2e-3;
        add_wall_sphere(s, Vec3((i + 0.5) * 2e-3, y, 0), 1e-3,
                        Vec3(y < 0 ? 0.5 * cfg.shear_speed : -0.5 * cfg.shear_speed, 0, 0));
      }
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 12; ++j) {
          const Scalar y = -0.5 * len.y() + (j + 0.5) * 2e-3;
          const int32_t b = add_sphere(s, Vec3((i + 0.5) * 2e-3, y, 2e-3 + 2e-3 * k), 0.99e-3);
          s.bodies.v[b] = Vec3(-0.5 * cfg.shear_speed * std::erf(y / w), 0, 0);
        }
    update_sphere_positions(s);
    h5::AtomicFile out(path);
    write_provenance(out.file(), "snapshots", {"test", "test", cfg.to_toml()});
    SnapshotWriter wr(out.file(), s);
    for (int t = 0; t <= 5; ++t) {
      s.time = t;
      s.step = t * 100;
      // A vertical contact between the first two layers of column (0, 0).
      const int32_t lower = 72, upper = 72 + 72;
      std::vector<Contact> c = {{s.bodies.first[upper], s.bodies.first[lower], upper, lower,
                                 s.bodies.x[upper] - Vec3(0, 0, 1e-3), Vec3(0, 0, 1e-3 * (t + 1)),
                                 Vec3::Zero()}};
      wr.append(s, c);
    }
    wr.flush();
    out.commit();
  }

  std::string exe_;
  fs::path dir_;
};

}  // namespace

TEST_F(Tool, WritesFieldsWithAveragesAndBandFit) {
  // A band several cells wide: the cells' smoothing (sphere radius 1 mm,
  // columns 1.85 mm) widens it by only ~2 %.
  const Scalar w = 8e-3;
  write_snapshots(file("sheared.h5"), w);
  ASSERT_EQ(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") + " --threads 2"), 0)
      << err();
  h5::File f = open_checked(file("fields.h5"), "fields");
  EXPECT_EQ(read_provenance(f).program, "lsc-coarsegrain");
  const SceneConfig cfg = parse_config(read_provenance(f).config_toml, "fields.h5");
  EXPECT_EQ(cfg.window_begin, 2);
  const auto ye = f.read_f64("grid/y_edges"), ze = f.read_f64("grid/z_edges");
  const int ny = int(ye.size()) - 1, nz = int(ze.size()) - 1;
  EXPECT_EQ(ny, 13);  // 24 mm / 2 mm = 12 -> odd 13
  EXPECT_EQ(f.units("grid/y_edges"), "m");
  EXPECT_EQ(f.shape("snapshots/phi"), (std::vector<hsize_t>{6, hsize_t(ny), hsize_t(nz)}));
  EXPECT_EQ(f.shape("snapshots/stress"), (std::vector<hsize_t>{6, hsize_t(ny), hsize_t(nz), 9}));
  EXPECT_EQ(f.shape("snapshots/v"), (std::vector<hsize_t>{6, hsize_t(ny), hsize_t(nz), 3}));
  EXPECT_EQ(f.shape("average/stress_contact_std"), (std::vector<hsize_t>{hsize_t(ny), hsize_t(nz), 9}));
  EXPECT_EQ(f.read_f64("snapshots/time"), (std::vector<Scalar>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(f.read_i64("average/snapshots"), (std::vector<int64_t>{2, 3, 4}));
  // Total particle volume: 216 spheres.
  const auto phi = read_all(f, "average/phi");
  const Scalar V = 12e-3 * (ye[1] - ye[0]) * (ze[1] - ze[0]);
  EXPECT_NEAR(sum(phi) * V, 216 * ball(0.99e-3), 1e-9 * 216 * ball(0.99e-3));
  // Contact force grows with t: the window mean of its stress sum is the t = 2..4 mean.
  const auto sc = read_all(f, "average/stress_contact"), sc_std = read_all(f, "average/stress_contact_std");
  Scalar zz = 0, zz_std = 0;
  for (int c = 0; c < ny * nz; ++c) {
    zz += sc[9 * c + 8] * V;
    zz_std += sc_std[9 * c + 8] * V;
  }
  // Force 1e-3 (t + 1) N along +z on the upper sphere, branch 2 mm: f l = 2e-6 (t + 1).
  EXPECT_NEAR(zz, 2e-6 * 4, 1e-15);
  EXPECT_NEAR(zz_std, 2e-6 * std::sqrt(2.0 / 3.0), 1e-15);
  // The band: every row with material fits W and y_c = 0.
  const auto width = f.read_f64("average/band/width"), yc = f.read_f64("average/band/y_c");
  const auto status = f.read_i32("average/band/status");
  int fitted = 0;
  for (int iz = 0; iz < nz; ++iz)
    if (status[iz] == 0) {
      ++fitted;
      EXPECT_NEAR(width[iz], w, 0.1 * w) << "row " << iz;
      EXPECT_NEAR(yc[iz], 0, 0.05 * w);
    }
  EXPECT_GE(fitted, 2);
  EXPECT_EQ(f.shape("snapshots/band/width"), (std::vector<hsize_t>{6, hsize_t(nz)}));
  const Scalar H = f.open_group("average").attr_double("bed_height");
  EXPECT_GT(H, 5e-3);
  EXPECT_LT(H, 8e-3);
}

TEST_F(Tool, BadInputLeavesExistingOutputUntouched) {
  write_snapshots(file("sheared.h5"), 3e-3);
  {
    std::ofstream o(file("fields.h5"));
    o << "keep me";
  }
  // No snapshot in the window.
  EXPECT_NE(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") + " --window 10 20"), 0);
  const std::string e = err();
  EXPECT_NE(e.find("no snapshot"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  // A missing input, a wrong kind, a bad cell size.
  EXPECT_NE(run("--input " + file("missing.h5") + " --output " + file("fields.h5")), 0);
  EXPECT_NE(run("--input " + file("fields.h5") + " --output " + file("fields.h5")), 0);
  EXPECT_EQ(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") + " --cell-size -1"), 2);
  EXPECT_EQ(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") + " --window 4 2"), 2);
  // A setting that coarse-graining cannot apply (the run's friction) is
  // refused, named in one line; an unknown method too.
  EXPECT_EQ(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") +
                " --set material.friction=0.1"),
            2);
  const std::string refused = err();
  EXPECT_NE(refused.find("material.friction"), std::string::npos) << refused;
  EXPECT_EQ(std::count(refused.begin(), refused.end(), '\n'), 1) << refused;
  EXPECT_EQ(run("--input " + file("sheared.h5") + " --output " + file("fields.h5") +
                " --set coarsegrain.method=gauss"),
            2);
  std::ifstream in(file("fields.h5"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "keep me");
}

// ---- the other sharing methods (coarsegrain.method) ----

// Centre binning: each sphere's whole volume and mass in the cell of its
// centre, a pressed pair's f (x) l in the cells of the two centres.
TEST(CoarseGrainMethods, CentreBinsWholeSpheresAndBranches) {
  const PressedPair pair;
  const State& s = pair.s;
  const Scalar F = pair.F, yi = pair.yi, yj = pair.yj;
  const Vec3& p = pair.p;
  const Grid& g = pair.g;
  const Fields f = CoarseGrainer(s, g, CgMethod::kCentre).compute(s, pair.contacts);
  const int ci = int(std::floor((yi - g.y0) / g.hy)), cj = int(std::floor((yj - g.y0) / g.hy));
  const Scalar V = g.cell_volume(), m = s.bodies.mass[0];
  for (int iy = 0; iy < g.ny; ++iy) {
    const int n = (iy == ci) + (iy == cj);
    EXPECT_NEAR(f.phi[iy], n * ball(1) / V, 1e-14) << iy;
    EXPECT_NEAR(f.mass[iy], n * m, 1e-14 * m) << iy;
    // Piece of i: f (x) (x_i - p); of j: (-f) (x) (x_j - p).
    const Scalar yy = (iy == ci ? F * (yi - p.y()) : 0) + (iy == cj ? -F * (yj - p.y()) : 0);
    EXPECT_NEAR(f.stress_contact[9 * iy + 4], yy / V, 1e-14) << iy;
  }
}

// Lucy: the kernel integrates to 1 over the plane, so a sphere far from the
// grid's edges keeps its volume and mass (to the quadrature of the cell-centre
// sum), the field is centred on the sphere, and the branch pieces of a pair
// sum to f (x) l.
TEST(CoarseGrainMethods, LucyKernelConservesVolumeMassAndVirial) {
  const ObliquePair o = oblique_pair(Vec3(0.5, 0.013, 0.027));
  const State& s = o.s;
  const Scalar r = o.r;
  const Vec3 &xa = o.xa, &xb = o.xb, &p = o.p, &fab = o.fab;
  const std::vector<Contact> contacts = {{0, 1, 0, 1, p, fab, Vec3::Zero()}};
  Grid g;
  g.x_length = 1;
  g.y0 = g.z0 = -0.6;
  g.hy = g.hz = 0.01;
  g.ny = g.nz = 120;
  const Scalar c = 0.15;
  const Fields f = CoarseGrainer(s, g, CgMethod::kLucy, c).compute(s, contacts);
  const Scalar V = g.cell_volume();
  EXPECT_NEAR(sum(f.phi) * V, 2 * ball(r), 1e-4 * 2 * ball(r));
  EXPECT_NEAR(sum(f.mass), s.bodies.mass[0] + s.bodies.mass[1], 1e-4 * 2 * s.bodies.mass[0]);
  // The mass-weighted centre of the field is the pair's centre.
  Scalar my = 0, mz = 0;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int iz = 0; iz < g.nz; ++iz) {
      my += f.mass[iy * g.nz + iz] * (g.y0 + (iy + 0.5) * g.hy);
      mz += f.mass[iy * g.nz + iz] * (g.z0 + (iz + 0.5) * g.hz);
    }
  EXPECT_NEAR(my / sum(f.mass), 0.5 * (xa.y() + xb.y()), 1e-5);
  EXPECT_NEAR(mz / sum(f.mass), 0.5 * (xa.z() + xb.z()), 1e-5);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      Scalar got = 0;
      for (std::size_t k = 0; k < g.size(); ++k) got += f.stress_contact[9 * k + 3 * a + b] * V;
      EXPECT_NEAR(got, fab[a] * (xa - xb)[b], 1e-4 * fab.norm() * (xa - xb).norm()) << a << b;
    }
  EXPECT_THROW(CoarseGrainer(s, g, CgMethod::kLucy, 0), Error);
}

// The method is chosen by name in the scene and a wrong one is refused.
TEST(CoarseGrainMethods, SceneNamesTheMethod) {
  SceneConfig c = default_config();
  EXPECT_EQ(cg_method(c), CgMethod::kExact);
  set_value(c, "coarsegrain.method", "lucy");
  EXPECT_EQ(cg_method(c), CgMethod::kLucy);
  EXPECT_EQ(cg_kernel_radius(c), c.mean_diameter);
  set_value(c, "coarsegrain.kernel_radius", "0.004");
  EXPECT_EQ(cg_kernel_radius(c), 0.004);
  EXPECT_THROW(set_value(c, "coarsegrain.method", "gauss"), UsageError);
  SceneConfig d = default_config();
  set_value(d, "coarsegrain.kernel_radius", "0.004");  // either order of --set; refused where applied
  EXPECT_THROW(cg_kernel_radius(d), UsageError);
  d.cg_kernel_radius = 0;
  set_value(d, "coarsegrain.method", "\"centre\"");
  EXPECT_EQ(cg_method(d), CgMethod::kCentre);
}

namespace {
// A series that relaxes from a transient (exponential, time constant tau)
// to noise about a constant, sampled every dt up to t_end.
Series relaxing_series(double dt, double t_end, double tau, unsigned seed) {
  Series se;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  for (double t = 0; t <= t_end + 1e-9; t += dt) {
    const double relax = std::exp(-t / tau);
    se.time.push_back(t);
    se.kinetic_energy.push_back(1 + 50 * relax + 0.1 * noise(rng));
    se.contacts.push_back(int64_t(std::lround(1000 - 400 * relax + 5 * noise(rng))));
    se.mean_overlap.push_back(1e-5);
    se.wall_force_lower.push_back(Vec3(-(2 + 20 * relax + 0.1 * noise(rng)), 0, 0));
    se.wall_force_upper.push_back(Vec3(2 + 20 * relax + 0.1 * noise(rng), 0, 0));
  }
  return se;
}
}  // namespace

TEST(RunWindow, StartsAtTheLaterOfTheSteadyStateAndTheMinimumStrain) {
  const Series se = relaxing_series(0.01, 100, 5, 1);
  std::vector<Scalar> times;
  for (int k = 0; k <= 100; ++k) times.push_back(k);
  const double steady = steady_state_of(se).steady_from;
  ASSERT_TRUE(steady > 5 && steady < 60) << steady;  // the transient's few time constants
  SceneConfig c;
  const double per_dp = c.wall_diameter / c.shear_speed;  // s per d_p of wall travel
  RunWindow w = run_window(times, se, c, kNaN, "test");
  EXPECT_EQ(w.begin, steady);
  EXPECT_EQ(w.end, 100);
  c.min_strain_before_window = 70 / per_dp;  // 70 s of wall travel: later than the steady state
  w = run_window(times, se, c, kNaN, "test");
  EXPECT_NEAR(w.begin, 70, 1e-9);
  c.min_strain_before_window = 99.5 / per_dp;  // one snapshot left: refused
  EXPECT_THROW(run_window(times, se, c, kNaN, "test"), Error);
  // With a stop rule: its last stop_steady_strain, from the recorded steady
  // state when that is later.
  c.min_strain_before_window = 0;
  c.stop_steady_strain = 30 / per_dp;
  EXPECT_NEAR(run_window(times, se, c, kNaN, "test").begin, 70, 1e-9);
  EXPECT_EQ(run_window(times, se, c, 80.0, "test").begin, 80.0);
  // A run still relaxing at its end has no window of its own.
  c.stop_steady_strain = 0;
  const Series drifting = relaxing_series(0.01, 100, 500, 2);
  EXPECT_THROW(run_window(times, drifting, c, kNaN, "test"), Error);
}

// The one list of fields (field_descriptors) is what fields.h5 holds and
// what docs/hdf5-schema.md documents: each field's /snapshots and /average
// rows name it with its shape and units, and each points at its own member.
TEST(FieldDescriptors, EveryFieldIsDocumentedWithItsShapeAndUnits) {
  std::ifstream in(std::string(LSC_SOURCE_DIR) + "/docs/hdf5-schema.md");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GT(lines.size(), 100u);
  auto documented = [&](const std::string& group, const std::string& name, const std::string& shape,
                        const std::string& units) {
    for (const std::string& l : lines) {
      if (l.rfind("| `/" + group + "/", 0) != 0) continue;
      const std::string cell = l.substr(0, l.find(" | "));
      const bool named = cell.find("`/" + group + "/" + name + "`") != std::string::npos ||
                         cell.find("`" + name + "`") != std::string::npos;
      if (named && l.find("| " + shape + " |") != std::string::npos &&
          l.find("| " + units + " |") != std::string::npos)
        return true;
    }
    return false;
  };
  std::vector<std::vector<Scalar> Fields::*> members;
  for (const FieldDescriptor& d : field_descriptors()) {
    const std::string c = d.components == 1 ? "" : "," + std::to_string(d.components);
    EXPECT_TRUE(documented("snapshots", d.name, "(n,ny,nz" + c + ")", d.units)) << d.name;
    EXPECT_TRUE(documented("average", d.name, "(ny,nz" + c + ")", d.units)) << d.name;
    EXPECT_TRUE(documented("average", std::string(d.name) + "_std", "(ny,nz" + c + ")", d.units)) << d.name;
    EXPECT_EQ(std::count(members.begin(), members.end(), d.values), 0) << d.name << " shares its member";
    members.push_back(d.values);
  }
  EXPECT_EQ(members.size(), 6u);
}

// The window's description names a gap in its snapshots (a fill carried
// from another machine has none between t = 0 and its checkpoint).
TEST(FieldsFile, DescribeWindowNamesAGapInTheSnapshots) {
  const std::vector<Scalar> even = {0, 10, 10.5, 11, 11.5, 12};
  EXPECT_EQ(describe_window(even, {2, 3, 4, 5}), "#2-#5 of 6 (t = 10.5-12 s)");
  const std::vector<Scalar> gap = {0, 0.5, 1, 5, 5.5, 6};
  EXPECT_EQ(describe_window(gap, {0, 1, 2, 3, 4, 5}),
            "#0-#5 of 6 (t = 0-6 s), with no snapshots between t = 1 and 5 s");
}
