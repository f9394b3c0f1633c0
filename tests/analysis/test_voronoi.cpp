// Laguerre (radical Voronoi) cell volumes: crystals, random packings, two spheres.
#include <gtest/gtest.h>

#ifdef LSC_NO_CGAL
TEST(Voronoi, SkippedWithoutCgal) { GTEST_SKIP() << "built with LSC_WITH_CGAL=OFF"; }
#else
#include <cmath>
#include <numeric>
#include <random>

#include "libcommon/analysis/voronoi.hpp"

using lsc::Scalar;
using lsc::Vec3;

namespace {

// n^3 cubic unit cells of side a with the given basis (fractions of a), shifted by off.
std::vector<Vec3> lattice(int n, Scalar a, const std::vector<Vec3>& basis, const Vec3& off) {
  std::vector<Vec3> c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const Vec3& b : basis) c.push_back(a * (Vec3(i, j, k) + b) + off);
  return c;
}
const std::vector<Vec3> kFcc{{0, 0, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}};
const std::vector<Vec3> kSc{{0, 0, 0}};

Scalar sum(const std::vector<Scalar>& v) { return std::accumulate(v.begin(), v.end(), Scalar(0)); }

}  // namespace

TEST(Voronoi, PeriodicCrystalsHaveTheCrystalCell) {
  const Scalar a = 1.3;
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(3 * a);
  // FCC: four spheres of radius a/(2 sqrt 2) per cube a^3.
  const auto fcc = lattice(3, a, kFcc, a * Vec3(0.11, 0.23, 0.37));
  const Scalar r = a / (2 * std::sqrt(2.0));
  const auto v =
      lsc::laguerre_cell_volumes(fcc, std::vector<Scalar>(fcc.size(), r), lo, hi, {true, true, true});
  ASSERT_EQ(v.size(), 108u);
  for (Scalar x : v) {
    EXPECT_NEAR(x, a * a * a / 4, 1e-12);
    EXPECT_NEAR(4.0 / 3 * lsc::kPi * r * r * r / x, lsc::kPi / (3 * std::sqrt(2.0)), 1e-12);
  }
  // Simple cubic: one sphere of radius a/2 per cube a^3.
  const auto sc = lattice(3, a, kSc, a * Vec3(0.5, 0.2, 0.9));
  const auto w =
      lsc::laguerre_cell_volumes(sc, std::vector<Scalar>(sc.size(), a / 2), lo, hi, {true, true, true});
  for (Scalar x : w) EXPECT_NEAR(x, a * a * a, 1e-12);
}

TEST(Voronoi, CrystalsPeriodicInXOnly) {
  const Scalar a = 1.0;
  const int n = 4;
  const Scalar L = n * a;
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(L);
  const auto fcc = lattice(n, a, kFcc, Vec3::Constant(a / 4));
  const auto v =
      lsc::laguerre_cell_volumes(fcc, std::vector<Scalar>(fcc.size(), 0.3), lo, hi, {true, false, false});
  EXPECT_NEAR(sum(v), L * L * L, 1e-12 * L * L * L);
  // A rhombic dodecahedron reaches a/2 along each axis: cells that far from
  // the y and z faces are whole crystal cells.
  int interior = 0;
  for (std::size_t i = 0; i < fcc.size(); ++i) {
    const Vec3& c = fcc[i];
    if (std::min({c.y(), c.z(), L - c.y(), L - c.z()}) < a / 2 - 1e-9) continue;
    ++interior;
    EXPECT_NEAR(v[i], a * a * a / 4, 1e-12);
  }
  EXPECT_GT(interior, 100);
  // Simple cubic centred in its cubes: the box faces are cell faces, every cell is a^3.
  const auto sc = lattice(n, a, kSc, Vec3::Constant(a / 2));
  const auto w =
      lsc::laguerre_cell_volumes(sc, std::vector<Scalar>(sc.size(), 0.5), lo, hi, {true, false, false});
  for (Scalar x : w) EXPECT_NEAR(x, a * a * a, 1e-12);
}

TEST(Voronoi, RandomPolydisperseFillsTheBoxAndIsTranslationInvariant) {
  const Vec3 lo(-1, 0, 0.5), hi(5, 4, 4.5);
  const Vec3 L = hi - lo;
  // Non-overlapping spheres by random sequential addition (minimum image in x).
  std::mt19937 rng(7);
  std::uniform_real_distribution<Scalar> u(0, 1);
  std::vector<Vec3> c;
  std::vector<Scalar> r;
  for (int t = 0; t < 4000 && c.size() < 400; ++t) {
    const Vec3 p = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(L);
    const Scalar rp = 0.15 + 0.25 * u(rng);
    bool ok = true;
    for (std::size_t j = 0; j < c.size() && ok; ++j) {
      Vec3 d = p - c[j];
      d.x() -= L.x() * std::round(d.x() / L.x());
      ok = d.norm() > rp + r[j];
    }
    if (ok) c.push_back(p), r.push_back(rp);
  }
  ASSERT_GT(c.size(), 200u);
  const Scalar box = L.prod();

  const auto v = lsc::laguerre_cell_volumes(c, r, lo, hi, {true, false, false});
  EXPECT_NEAR(sum(v), box, 1e-9 * box);
  for (Scalar x : v) EXPECT_GT(x, 0);

  // Shift by a fraction of L along x, wrapping back into the box.
  std::vector<Vec3> s(c);
  for (Vec3& p : s) p.x() = lo.x() + std::fmod(p.x() - lo.x() + 0.37 * L.x(), L.x());
  const auto w = lsc::laguerre_cell_volumes(s, r, lo, hi, {true, false, false});
  ASSERT_EQ(w.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(w[i], v[i], 1e-9 * v[i]);

  // Other sets of periodic axes partition the box too.
  for (const std::array<bool, 3> per :
       {std::array<bool, 3>{false, false, false}, {true, true, true}, {false, true, true}}) {
    const auto x = lsc::laguerre_cell_volumes(c, r, lo, hi, per);
    EXPECT_NEAR(sum(x), box, 1e-9 * box);
  }
}

TEST(Voronoi, TwoSpheresSplitAtTheRadicalPlane) {
  const Vec3 lo = Vec3::Zero(), hi(4, 1, 1);
  const Vec3 A(1, 0.5, 0.5), B(3, 0.5, 0.5);
  const Scalar ra = 0.4, rb = 0.2;
  // Equal power |x - xa|^2 - ra^2 = |x - xb|^2 - rb^2 along the axis.
  auto plane = [](Scalar xa, Scalar a, Scalar xb, Scalar b) {
    return (xb * xb - xa * xa + a * a - b * b) / (2 * (xb - xa));
  };
  const Scalar x1 = plane(A.x(), ra, B.x(), rb);
  EXPECT_NEAR(x1, 2.03, 1e-12);
  const auto v = lsc::laguerre_cell_volumes({A, B}, {ra, rb}, lo, hi, {false, false, false});
  EXPECT_NEAR(v[0], x1 * 1 * 1, 1e-12);
  EXPECT_NEAR(v[1], (4 - x1) * 1 * 1, 1e-12);
  // Periodic in x: B's cell is also bounded by A's image at x = 5.
  const Scalar x2 = plane(B.x(), rb, A.x() + 4, ra);
  const auto w = lsc::laguerre_cell_volumes({A, B}, {ra, rb}, lo, hi, {true, false, false});
  EXPECT_NEAR(w[1], x2 - x1, 1e-12);
  EXPECT_NEAR(w[0], 4 - (x2 - x1), 1e-12);
}

TEST(Voronoi, HiddenSphereHasNoCell) {
  // A sphere concentric with a larger one has higher power everywhere.
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(4);
  const auto v = lsc::laguerre_cell_volumes({{1, 2, 2}, {1, 2, 2}, {3, 2, 2}}, {1.0, 0.5, 0.5}, lo, hi,
                                            {false, false, false});
  EXPECT_EQ(v[1], 0);
  EXPECT_NEAR(v[0] + v[2], 64, 1e-12);
  EXPECT_GT(v[0], v[2]);
}

TEST(Voronoi, PeriodicCentresAreWrapped) {
  const Vec3 lo = Vec3::Zero(), hi(4, 1, 1);
  const auto v =
      lsc::laguerre_cell_volumes({{-0.5, 0.5, 0.5}, {2, 0.5, 0.5}}, {0.3, 0.1}, lo, hi, {true, false, false});
  const auto w =
      lsc::laguerre_cell_volumes({{3.5, 0.5, 0.5}, {2, 0.5, 0.5}}, {0.3, 0.1}, lo, hi, {true, false, false});
  EXPECT_NEAR(v[0], w[0], 1e-12);
  EXPECT_NEAR(v[1], w[1], 1e-12);
}

TEST(Voronoi, BadInputThrows) {
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  const std::array<bool, 3> px{true, false, false};
  const Vec3 ok(0.5, 0.5, 0.5);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok, Vec3(NAN, 0.5, 0.5)}, {0.1, 0.1}, lo, hi, px), lsc::Error);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok}, {NAN}, lo, hi, px), lsc::Error);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok}, {-0.1}, lo, hi, px), lsc::Error);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok, Vec3(0.5, 1.5, 0.5)}, {0.1, 0.1}, lo, hi, px), lsc::Error);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok}, {0.1, 0.1}, lo, hi, px), lsc::Error);
  EXPECT_THROW(lsc::laguerre_cell_volumes({ok}, {0.1}, hi, lo, px), lsc::Error);
  EXPECT_NO_THROW(lsc::laguerre_cell_volumes({Vec3(1.5, 0.5, 0.5)}, {0.1}, lo, hi, px));  // wrapped in x
}
#endif
