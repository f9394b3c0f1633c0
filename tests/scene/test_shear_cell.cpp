// The geometry of the cell's walls: how deep the smallest rod sphere can sit
// in the bottom lattice, across the split, at every offset of the two walls
// (the pinch of docs/reliability.md), computed here from the wall spheres
// that make_cell places.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "libcommon/base/cli.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/shear_cell.hpp"

using namespace lsc;

namespace {

struct Pocket {
  Scalar z = 1e9;          // the lowest height a sphere of radius r rests at [m]
  Scalar elevation = 0;    // its contact normals' angle above the horizontal [deg]
  Scalar fraction_up = 0;  // z over the sphere's radius
};

// The lowest resting height of a sphere of radius r over the bottom |y| <
// y_max: on a grid of positions (x, y), the height where the sphere touches
// the highest wall sphere below it; the y > 0 wall moved by `offset` in x.
Pocket deepest_pocket(const State& s, Scalar r, Scalar offset, Scalar y_max) {
  const Scalar Lx = s.domain.hi[0] - s.domain.lo[0];
  Pocket p;
  const int n = 240;
  const Scalar R_max = 2 * s.spheres.r[0] + r;
  for (int ix = 0; ix < n; ++ix)
    for (int iy = 0; iy <= n; ++iy) {
      const Scalar x = Lx * ix / n, y = y_max * (2.0 * iy / n - 1);
      Scalar z = -1e9, reach = 0;
      for (std::size_t k = 0; k < s.num_spheres(); ++k) {
        const Vec3& c = s.spheres.x[k];
        if (c[2] != 0 || std::abs(c[1] - y) > R_max) continue;  // side walls above the bottom row
        Scalar dx = std::remainder(x - c[0] - (c[1] > 0 ? offset : 0), Lx);
        const Scalar R = s.spheres.r[k], d2 = dx * dx + (y - c[1]) * (y - c[1]);
        if (d2 < (R + r) * (R + r) && std::sqrt((R + r) * (R + r) - d2) > z) {
          z = std::sqrt((R + r) * (R + r) - d2);
          reach = R + r;
        }
      }
      if (z < p.z) {
        p.z = z;
        p.elevation = std::asin(z / reach) * 180 / kPi;
      }
    }
  p.fraction_up = p.z / r;
  return p;
}

}  // namespace

TEST(ShearCell, TriangularBottomKeepsTheSmallestRodSphereOutOfThePocketsAtTheSplit) {
  SceneConfig c;
  c.size = Vec3(5, 25, 20);
  // The smallest constituent sphere of AR 5: d_min / 5^(1/3) (SPEC §1).
  const Scalar r = 0.5 * c.mean_diameter * (1 - c.spread) / std::cbrt(5.0);
  const Scalar dp = c.wall_diameter;
  Scalar square_worst = 90, triangular_worst = 90;
  c.split_row_density = 1;  // the plain lattices
  for (const char* lattice : {"square", "triangular"}) {
    c.wall_lattice = lattice;
    c.validate(false);
    const State s = make_cell(c);
    for (int k = 0; k < 8; ++k) {
      const Scalar offset = dp * k / 8;
      // At the split: pockets made of spheres of both walls.
      const Pocket split = deepest_pocket(s, r, offset, 1.2 * dp);
      // Nowhere does the sphere pass through the bottom (z > 0 everywhere).
      EXPECT_GT(split.z, 0) << lattice << " offset " << offset;
      Scalar& worst = c.wall_lattice == "square" ? square_worst : triangular_worst;
      worst = std::min(worst, split.elevation);
    }
    // The whole bottom up to the side walls, at the start.
    EXPECT_GT(deepest_pocket(s, r, 0, 0.5 * c.cell_length()[1] - 0.5 * dp).z, 0) << lattice;
  }
  // Square: the sphere sinks almost into the plane of the wall-sphere centres
  // (hole 3.54 mm for a 3.56 mm sphere), its contacts nearly horizontal: a
  // closing pocket squeezes it sideways (the jam). Triangular: the deepest
  // pocket is the aligned d_p x sqrt(3)/2 d_p rectangle, contacts at
  // asin(sqrt((R + r)^2 - d_p^2 / 4 - 3 d_p^2 / 16) / (R + r)) ~ 21 deg.
  const Scalar R = dp / 2;
  const Scalar rect =
      std::asin(std::sqrt((R + r) * (R + r) - dp * dp / 4 - 3 * dp * dp / 16) / (R + r)) * 180 / kPi;
  std::printf(
      "deepest contact elevation at the split: square %.1f deg, triangular %.1f deg (rectangle %.1f)\n",
      square_worst, triangular_worst, rect);
  EXPECT_LT(square_worst, 5);
  EXPECT_NEAR(triangular_worst, rect, 0.5);
  EXPECT_GT(triangular_worst, 20);
}

TEST(ShearCell, TriangularBottomIsAClosedLatticeOfWallSpheresAtZero) {
  SceneConfig c;
  c.size = Vec3(5, 25, 20);
  c.wall_lattice = "triangular";
  c.split_row_density = 1;  // the plain lattice
  const State s = make_cell(c);
  const Scalar dp = c.wall_diameter, h = std::sqrt(3.0) / 2 * dp;
  int bottom = 0;
  for (std::size_t k = 0; k < s.num_spheres(); ++k) {
    const Vec3& x = s.spheres.x[k];
    if (x[2] != 0 || std::abs(x[1]) >= 0.5 * c.cell_length()[1]) continue;
    ++bottom;
    // Rows at (j + 1/2) h; odd rows shifted by half a sphere in x.
    const Scalar j = x[1] / h - 0.5;
    ASSERT_NEAR(j, std::round(j), 1e-9);
    const bool odd = (static_cast<int>(std::lround(j)) & 1) != 0;
    EXPECT_NEAR(std::remainder(x[0] / dp - (odd ? 0.0 : 0.5), 1.0), 0, 1e-9);
    EXPECT_EQ(wall_side(s, s.spheres.body[k]), x[1] < 0 ? 1 : -1);
  }
  // 5 spheres per row; rows up to a quarter sphere inside the side walls.
  const int rows = 2 * static_cast<int>(std::ceil((0.5 * c.cell_length()[1] - 0.25 * dp) / h - 0.5));
  EXPECT_EQ(bottom, 5 * rows);
}

TEST(ShearCell, BedHeightOfAStepProfile) {
  // phi = 0.6 up to z = 10 (rows of 1), then 0: H at the half-way point of
  // the interpolation between the last full row (9.5) and the first empty (10.5).
  std::vector<Scalar> z, phi;
  for (int i = 0; i < 20; ++i) {
    z.push_back(i + 0.5);
    phi.push_back(i < 10 ? 0.6 : 0);
  }
  EXPECT_NEAR(bed_height(z, phi), 10.0, 1e-12);
  // A loose top layer (0.2 < 0.3 = half bulk) does not count; bulk from the lower half.
  phi[10] = 0.2;
  phi[11] = 0.4;  // 0.4 >= 0.3: counts; crossing between 11.5 (0.4) and 12.5 (0)
  EXPECT_NEAR(bed_height(z, phi), 11.5 + 0.1 / 0.4, 1e-12);
  EXPECT_TRUE(std::isnan(bed_height(z, std::vector<Scalar>(20, 0))));
}

TEST(ShearCell, DenseRowsBesideTheSplitLiftTheSmallestRodSphereAtEveryOffset) {
  SceneConfig c;
  c.size = Vec3(5, 25, 20);
  c.wall_lattice = "triangular";
  const Scalar r = 0.5 * c.mean_diameter * (1 - c.spread) / std::cbrt(5.0);
  const Scalar dp = c.wall_diameter, h = std::sqrt(3.0) / 2 * dp, R = dp / 2;
  const Scalar friction_angle = std::atan(0.8) * 180 / kPi;  // the study's largest mu
  for (int n : {1, 2, 3, 4}) {
    c.split_row_density = n;
    c.validate(false);
    const State s = make_cell(c);
    Scalar worst = 90;
    for (int k = 0; k < 16; ++k)  // between the two rows beside the split: pockets of both walls
      worst = std::min(worst, deepest_pocket(s, r, dp * k / 16, 0.5 * h).elevation);
    // The deepest pocket: the two rows' gaps (d_p / n wide) side by side, the
    // sphere touching four wall spheres at sqrt(h^2 / 4 + d_p^2 / (4 n^2))
    // horizontally; n = 1 is the rectangle of the test above.
    const Scalar z = std::sqrt((R + r) * (R + r) - h * h / 4 - dp * dp / (4 * n * n));
    const Scalar expected = std::asin(z / (R + r)) * 180 / kPi;
    std::printf("split rows of %d spheres per d_p: deepest contact elevation %.1f deg (expected %.1f)\n", n,
                worst, expected);
    EXPECT_NEAR(worst, expected, 0.5) << n;
    // A closing pocket lifts the sphere where its contacts are steeper than
    // the friction angle; the lattice alone (n = 1) is not, at mu = 0.8.
    if (n == 1) EXPECT_LT(worst, friction_angle);
    if (n >= 3) EXPECT_GT(worst, friction_angle + 10);
  }
}

TEST(ShearCell, DenseRowsBesideTheSplitAddSpheresOnlyThere) {
  SceneConfig c;
  c.size = Vec3(5, 25, 20);
  c.wall_lattice = "triangular";
  c.split_row_density = 1;
  const std::size_t plain = make_cell(c).num_spheres();
  c.split_row_density = 3;
  const State s = make_cell(c);
  const Scalar dp = c.wall_diameter, h = std::sqrt(3.0) / 2 * dp;
  // Two rows of 5 spheres each become rows of 15, d_p / 3 apart, at y = +-h/2.
  EXPECT_EQ(s.num_spheres(), plain + 2 * 5 * 2);
  for (Scalar y : {-0.5 * h, 0.5 * h}) {
    std::vector<Scalar> xs;
    for (std::size_t k = 0; k < s.num_spheres(); ++k)
      if (s.spheres.x[k][2] == 0 && std::abs(s.spheres.x[k][1] - y) < 1e-12) xs.push_back(s.spheres.x[k][0]);
    ASSERT_EQ(xs.size(), 15u) << y;
    std::sort(xs.begin(), xs.end());
    for (std::size_t q = 1; q < xs.size(); ++q) EXPECT_NEAR(xs[q] - xs[q - 1], dp / 3, 1e-12) << y;
  }
  for (int bad : {0, 9}) {
    c.split_row_density = bad;
    EXPECT_THROW(c.validate(false), UsageError) << bad;
  }
}

TEST(ShearCell, SplitRowDensityOneIsThePlainLatticeInItsOrder) {
  // The wall spheres of files written before the setting existed: the
  // lattice formula of make_cell then, in its loop order, bit for bit.
  for (const char* lattice : {"square", "triangular"}) {
    SceneConfig c;
    c.size = Vec3(5, 25, 20);
    c.wall_lattice = lattice;
    c.split_row_density = 1;
    const State s = make_cell(c);
    const Scalar dp = c.wall_diameter, ywall = c.cell_length()[1] / 2, Lx = c.cell_length()[0];
    const bool tri = c.wall_lattice == "triangular";
    const Scalar h = tri ? std::sqrt(Scalar(3)) / 2 * dp : dp;
    std::vector<Vec3> expected;
    for (int i = 0; i < 5; ++i) {
      for (int m = 0; m <= static_cast<int>(std::ceil(ywall / h)); ++m)
        for (int sign : {-1, 1}) {
          const int j = sign > 0 ? m : -(m + 1);
          const Scalar x = (i + (tri && (j & 1) ? 0.0 : 0.5)) * Lx / 5, y = (j + 0.5) * h;
          if (std::abs(y) < ywall - 0.25 * dp) expected.emplace_back(x, y, 0);
        }
      for (int k = 0; k < 20; ++k)
        for (int sign : {-1, 1}) expected.emplace_back((i + 0.5) * Lx / 5, sign * ywall, k * dp);
    }
    ASSERT_EQ(s.num_spheres(), expected.size()) << lattice;
    for (std::size_t k = 0; k < expected.size(); ++k)
      ASSERT_TRUE(s.spheres.x[k] == expected[k]) << lattice << " sphere " << k;
  }
}
