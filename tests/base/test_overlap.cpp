// Tests for libcommon/overlap: ball-box volumes against an independent
// quadrature written here, partitions of the ball over grids of cells (also
// periodic), exact half-space fractions, and segment-box lengths against
// analytic cases, sampling and grids of cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "libcommon/base/overlap.hpp"

namespace {

using lsc::kPi;
using lsc::Scalar;
using lsc::Vec3;

Scalar ball_volume(Scalar r) { return 4.0 / 3.0 * kPi * r * r * r; }

// ---------------------------------------------------------------------------
// Reference quadrature.

// n-point Gauss-Legendre rule on [-1, 1] (Newton iteration on P_n).
class GaussLegendre {
 public:
  explicit GaussLegendre(int n) : x_(n), w_(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
      double dp = 0;
      for (int iter = 0; iter < 100; ++iter) {
        double p0 = 1, p1 = z;  // P_0, P_1
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);  // P_n'
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-17) break;
      }
      x_[i] = z;
      w_[i] = 2 / ((1 - z * z) * dp * dp);
    }
  }

  template <class F>
  double operator()(const F& f, double a, double b) const {
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double sum = 0;
    for (std::size_t i = 0; i < x_.size(); ++i) sum += w_[i] * f(m + h * x_[i]);
    return sum * h;
  }

 private:
  std::vector<double> x_, w_;
};

const GaussLegendre& rule() {
  static const GaussLegendre gl(20);
  return gl;
}

// Adaptive bisection with the Gauss-Legendre rule until halves agree.
template <class F>
double adaptive(const F& f, double a, double b, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b);
  const double left = rule()(f, a, m);
  const double right = rule()(f, m, b);
  if (depth == 0 || std::abs(left + right - whole) <= tol) return left + right;
  return adaptive(f, a, m, left, tol, depth - 1) + adaptive(f, m, b, right, tol, depth - 1);
}

// Volume of ball(c, r) ∩ [lo, hi] by quadrature, independent of the library:
// V = ∫ dx ∫ dy chord_z(x, y), chord_z the z-extent of the ball clipped to
// [lo.z, hi.z]. The y-integral uses y = rho sin(theta) (removes the square
// root at the disc edge) and is split where the clipping changes; the
// x-integral is split at every x where the y-integrand changes form and each
// piece is mapped by x = m + w (3t - t^3) / 2, which turns square-root branch
// points at the piece ends into smooth behaviour.
class ReferenceVolume {
 public:
  // Works relative to the centre, as the library does, so that tiny balls far
  // from the origin keep their precision.
  ReferenceVolume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi)
      : c_(Vec3::Zero()), r_(r), lo_(lo - c), hi_(hi - c) {}

  double operator()() const {
    if (!(r_ > 0) || !(lo_.array() < hi_.array()).all()) return 0;
    const double u0 = std::max(lo_.x() - c_.x(), -r_);
    const double u1 = std::min(hi_.x() - c_.x(), r_);
    if (u0 >= u1) return 0;
    // Kinks in x: rho(x)^2 = r^2 - x^2 equal to 0, Y^2, H^2 or H^2 + Y^2.
    const double ys[2] = {lo_.y() - c_.y(), hi_.y() - c_.y()};
    const double hs[2] = {lo_.z() - c_.z(), hi_.z() - c_.z()};
    std::vector<double> q = {0, ys[0] * ys[0], ys[1] * ys[1]};
    for (double h : hs) {
      q.push_back(h * h);
      for (double y : ys) q.push_back(h * h + y * y);
    }
    std::vector<double> cuts = {u0, u1};
    for (double qi : q) {
      if (qi >= r_ * r_) continue;
      const double s = std::sqrt(r_ * r_ - qi);
      for (double u : {-s, s}) {
        if (u > u0 && u < u1) cuts.push_back(u);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    const double tol = 1e-16 * r_ * r_ * r_;
    double total = 0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double m = 0.5 * (cuts[i] + cuts[i + 1]);
      const double w = 0.5 * (cuts[i + 1] - cuts[i]);
      auto f = [&](double t) { return slice(m + w * 0.5 * t * (3 - t * t)) * w * 1.5 * (1 - t * t); };
      total += adaptive(f, -1, 1, rule()(f, -1, 1), tol, 14);
    }
    return total;
  }

 private:
  // z-extent of the chord of half-length h through (x, y), clipped to the box.
  double chord(double h) const {
    const double top = std::min(hi_.z(), c_.z() + h);
    const double bottom = std::max(lo_.z(), c_.z() - h);
    return std::max(0.0, top - bottom);
  }

  // ∫ dy chord over the box's y-range at x = c.x + u.
  double slice(double u) const {
    const double rho2 = r_ * r_ - u * u;
    if (rho2 <= 0) return 0;
    const double rho = std::sqrt(rho2);
    const double y0 = std::max(lo_.y() - c_.y(), -rho);
    const double y1 = std::min(hi_.y() - c_.y(), rho);
    if (y0 >= y1) return 0;
    const double th0 = std::asin(std::clamp(y0 / rho, -1.0, 1.0));
    const double th1 = std::asin(std::clamp(y1 / rho, -1.0, 1.0));
    std::vector<double> cuts = {th0, th1};
    for (double h : {std::abs(hi_.z() - c_.z()), std::abs(lo_.z() - c_.z())}) {
      if (h >= rho) continue;
      const double th = std::acos(h / rho);  // where the half-chord rho cos(theta) equals h
      for (double t : {-th, th}) {
        if (t > th0 && t < th1) cuts.push_back(t);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    auto f = [&](double th) {
      const double h = rho * std::cos(th);
      return chord(h) * h;  // dy = rho cos(theta) dtheta
    };
    double sum = 0;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) sum += rule()(f, cuts[i], cuts[i + 1]);
    return sum;
  }

  Vec3 c_;
  double r_;
  Vec3 lo_, hi_;
};

double reference_volume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  return ReferenceVolume(c, r, lo, hi)();
}

// Volumes below this fraction of the ball are judged by absolute error.
constexpr double kTinyFraction = 1e-3;

// Error statistics of the library against the reference.
struct ErrorStats {
  double max_rel = 0;  // over volumes >= kTinyFraction of the ball
  double max_abs = 0;  // absolute error / ball volume, over all cases
  int count = 0;

  void check(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
    const double v = lsc::sphere_box_volume(c, r, lo, hi);
    const double ref = reference_volume(c, r, lo, hi);
    const double vb = ball_volume(r);
    const double err = std::abs(v - ref);
    max_abs = std::max(max_abs, err / vb);
    if (ref >= kTinyFraction * vb) {
      max_rel = std::max(max_rel, err / ref);
      EXPECT_LE(err, 1e-12 * ref) << "c=" << c.transpose() << " r=" << r << " lo=" << lo.transpose()
                                  << " hi=" << hi.transpose() << " v=" << v << " ref=" << ref;
    } else {
      EXPECT_LE(err, 1e-12 * vb) << "c=" << c.transpose() << " r=" << r << " lo=" << lo.transpose()
                                 << " hi=" << hi.transpose() << " v=" << v << " ref=" << ref;
    }
    ++count;
  }

  void print(const char* name) const {
    std::printf(
        "[ %s ] %d cases: max rel err %.3g (volumes >= %.0e of the ball), "
        "max abs err %.3g of the ball volume\n",
        name, count, max_rel, kTinyFraction, max_abs);
  }
};

// ---------------------------------------------------------------------------
// sphere_box_volume against the reference.

TEST(SphereBoxVolume, ReferenceCheckOfKnownVolumes) {
  // The reference itself on closed forms: the ball, a cap and a box inside the ball.
  const Vec3 c(0.1, -0.2, 0.3);
  const double r = 0.7;
  const Vec3 big(5, 5, 5);
  EXPECT_NEAR(reference_volume(c, r, c - big, c + big), ball_volume(r), 1e-14);
  const double h = 0.25;  // cap of height r - h
  const double cap = kPi / 3 * (r - h) * (r - h) * (2 * r + h);
  EXPECT_NEAR(reference_volume(c, r, c - big + Vec3(big.x() + h, 0, 0), c + big), cap, 1e-14);
  const Vec3 d(0.2, 0.3, 0.1);
  EXPECT_NEAR(reference_volume(c, r, c - d, c + d), 8 * d.prod(), 1e-14);
}

TEST(SphereBoxVolume, MatchesQuadratureOnRandomPlacements) {
  std::mt19937_64 rng(20160311);
  std::uniform_real_distribution<double> unit(0, 1);
  ErrorStats stats;
  int nonzero = 0;
  for (int n = 0; n < 200; ++n) {
    const double r = 0.1 + 1.9 * unit(rng);
    const Vec3 c(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1);
    // A point p of the box: in the ball for 3/4 of the cases, else in [-1.2 r, 1.2 r]^3.
    Vec3 p;
    do {
      p = Vec3(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1) * 1.2 * r;
    } while (n % 4 != 0 && p.norm() >= r);
    Vec3 lo, hi;
    for (int i = 0; i < 3; ++i) {
      const double side = r * std::exp(std::log(1e-3) + unit(rng) * std::log(3e3));
      lo[i] = c[i] + p[i] - side * unit(rng);
      hi[i] = lo[i] + side;
    }
    stats.check(c, r, lo, hi);
    nonzero += reference_volume(c, r, lo, hi) > 0;
  }
  stats.print("random");
  EXPECT_GT(nonzero, 150);  // the placements do exercise the intersection
}

TEST(SphereBoxVolume, MatchesQuadratureOnDegeneratePlacements) {
  ErrorStats stats;
  const Vec3 c(0.3, -0.4, 0.2);
  const double r = 1.1;
  auto box = [&](Vec3 lo, Vec3 hi) { stats.check(c, r, c + r * lo, c + r * hi); };
  // Ball inside the box, tangent from inside, box inside the ball.
  box(Vec3(-2, -2, -2), Vec3(2, 2, 2));
  box(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  box(Vec3(-1, -3, -2), Vec3(2, 1, 1));
  box(Vec3(-0.3, -0.2, 0), Vec3(0.4, 0.1, 0.5));
  box(Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5));  // corners at distance 0.866 r
  box(Vec3(-0.5, -0.5, -0.7), Vec3(0.5, 0.5, 0.7));  // corners just outside (0.99 r^2)
  box(Vec3(-0.5, -0.5, -0.71), Vec3(0.5, 0.5, 0.71));
  // Centre on a face, an edge, a corner, with boxes of all sizes.
  for (double s : {0.05, 0.4, 0.9, 1.0, 1.7}) {
    box(Vec3(0, -s, -0.6 * s), Vec3(s, 0.8 * s, 0.6 * s));
    box(Vec3(-s, 0, 0), Vec3(0.7 * s, 0.9 * s, s));
    box(Vec3(0, 0, 0), Vec3(s, 0.8 * s, 1.2 * s));
    box(Vec3(-0.9 * s, -s, -0.8 * s), Vec3(0, 0, 0));
  }
  // Tangent from outside: on a face, an edge (0.6^2 + 0.8^2 = 1) and in general position.
  box(Vec3(1, -1, -1), Vec3(2, 1, 1));
  box(Vec3(-3, -3, -3), Vec3(3, 3, -1));
  box(Vec3(0.6, 0.8, -1), Vec3(1, 1, 1));
  box(Vec3(0.8, 0.8, 0.8), Vec3(1, 1, 1));
  box(Vec3(0.6, 0.6, 0.6), Vec3(1, 1, 1));  // corner region reaching into the ball
  // Very thin boxes, in the middle, off-centre and at the surface, in all three directions.
  for (double t : {1e-9, 1e-6, 1e-3}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double at : {0.0, -0.5 * t, 0.3, -0.8, 0.999, 1 - t}) {
        Vec3 lo(-2, -2, -2), hi(2, 2, 2);
        lo[axis] = at;
        hi[axis] = at + t;
        box(lo, hi);
        Vec3 lo2(-0.4, 0.1, -0.3), hi2(0.5, 0.9, 0.2);  // thin and narrow
        lo2[axis] = at;
        hi2[axis] = at + t;
        box(lo2, hi2);
      }
    }
  }
  // Very thin in two and in three directions.
  box(Vec3(0.2, -0.3, -2), Vec3(0.2 + 1e-6, -0.3 + 1e-6, 2));
  box(Vec3(0.5, 0.5, 0.5), Vec3(0.5 + 1e-5, 0.5 + 1e-5, 0.5 + 1e-5));
  box(Vec3(0.577, 0.577, 0.577), Vec3(0.578, 0.578, 0.578));  // straddles the surface
  // Not intersecting, empty and degenerate boxes.
  box(Vec3(1.5, 0, 0), Vec3(2, 1, 1));
  box(Vec3(0.75, 0.75, 0.75), Vec3(2, 2, 2));
  box(Vec3(0, 0, 0), Vec3(0, 0, 0));
  box(Vec3(-1, -1, 0.2), Vec3(1, 1, 0.2));
  box(Vec3(0.5, 0, 0), Vec3(0.2, 1, 1));
  stats.print("degenerate");

  // Tiny spheres, at the origin and far from it.
  ErrorStats tiny;
  for (double rt : {1e-8, 1e-4}) {
    for (const Vec3& ct : {Vec3(0, 0, 0), Vec3(1e-8, 2e-8, -1e-8), Vec3(3.25, -1.5, 7.0)}) {
      tiny.check(ct, rt, ct + rt * Vec3(-0.3, -2, -0.1), ct + rt * Vec3(0.6, 0.2, 2));
      tiny.check(ct, rt, ct + rt * Vec3(0.1, 0.2, 0.3), ct + rt * Vec3(3, 3, 3));
      tiny.check(ct, rt, ct - Vec3(1, 1, 1), ct + Vec3(1, 1, 1));
    }
  }
  tiny.print("tiny spheres");
}

TEST(SphereBoxVolume, ExactValues) {
  const Vec3 c(0.25, 1.5, -0.75);
  const double r = 0.4;
  const double vb = ball_volume(r);
  EXPECT_EQ(lsc::sphere_box_volume(c, r, c, c), 0);
  EXPECT_EQ(lsc::sphere_box_volume(c, 0, c - Vec3(1, 1, 1), c + Vec3(1, 1, 1)), 0);
  EXPECT_EQ(lsc::sphere_box_volume(c, r, c + Vec3(0.1, 0, 0), c - Vec3(0.1, 0.1, 0.1)), 0);
  EXPECT_EQ(lsc::sphere_box_volume(c, r, c + Vec3(r, -1, -1), c + Vec3(1, 1, 1)), 0);
  EXPECT_NEAR(lsc::sphere_box_volume(c, r, c - Vec3(r, r, r), c + Vec3(r, r, r)), vb, 1e-15 * vb);
  const Vec3 d(0.05, 0.08, 0.03);  // farthest corner 2 d, inside the ball
  EXPECT_NEAR(lsc::sphere_box_volume(c, r, c - d, c + 2 * d), 3 * d.x() * 3 * d.y() * 3 * d.z(), 1e-15 * vb);
}

TEST(SphereBoxVolume, HalfQuarterEighthThroughTheCentre) {
  const Vec3 c(-0.3, 0.45, 1.2);
  const double r = 0.8;
  const double vb = ball_volume(r);
  const double big = 3 * r;
  // Boxes spanning [-big, big] about the centre, cut at the centre on 0 to 3 axes.
  for (int mask = 0; mask < 27; ++mask) {
    int cuts = 0;
    Vec3 lo = c - Vec3::Constant(big), hi = c + Vec3::Constant(big);
    int m = mask;
    for (int i = 0; i < 3; ++i, m /= 3) {
      if (m % 3 == 1) {  // keep x_i >= c_i
        lo[i] = c[i];
        ++cuts;
      } else if (m % 3 == 2) {  // keep x_i <= c_i
        hi[i] = c[i];
        ++cuts;
      }
    }
    const double expect = vb / (1 << cuts);
    EXPECT_NEAR(lsc::sphere_box_volume(c, r, lo, hi), expect, 4e-16 * vb) << "mask " << mask;
  }
}

// ---------------------------------------------------------------------------
// Partitions over grids of cells.

// Sum of the volumes over the cells origin + h [i, i+1) x ... covering the ball.
double grid_sum(const Vec3& c, double r, const Vec3& origin, double h) {
  int first[3], last[3];
  for (int i = 0; i < 3; ++i) {
    first[i] = static_cast<int>(std::floor((c[i] - r - origin[i]) / h)) - 1;
    last[i] = static_cast<int>(std::floor((c[i] + r - origin[i]) / h)) + 1;
  }
  double sum = 0;
  for (int i = first[0]; i <= last[0]; ++i) {
    for (int j = first[1]; j <= last[1]; ++j) {
      for (int k = first[2]; k <= last[2]; ++k) {
        const Vec3 lo = origin + h * Vec3(i, j, k);
        sum += lsc::sphere_box_volume(c, r, lo, lo + Vec3::Constant(h));
      }
    }
  }
  return sum;
}

TEST(SphereBoxVolume, GridCellsSumToTheBall) {
  const Vec3 origin(-0.35, 0.2, 0.15);
  const double h = 0.5;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  double max_rel = 0;
  for (double r : {0.05, 0.2, 0.5, 0.65, 1.85}) {
    std::vector<Vec3> centres = {
        origin + h * Vec3(2, -1, 3),        // grid node
        origin + h * Vec3(2, -1, 3.37),     // grid edge
        origin + h * Vec3(2, -0.81, 3.37),  // cell face
        origin + h * Vec3(2.5, -0.5, 3.5),  // cell centre
    };
    for (int n = 0; n < 8; ++n) {
      centres.push_back(origin + h * Vec3(4 * unit(rng), 4 * unit(rng), 4 * unit(rng)));
    }
    for (const Vec3& c : centres) {
      const double vb = ball_volume(r);
      const double rel = std::abs(grid_sum(c, r, origin, h) - vb) / vb;
      max_rel = std::max(max_rel, rel);
      EXPECT_LE(rel, 1e-12) << "r=" << r << " c=" << c.transpose();
    }
  }
  std::printf("[ grid ] max rel err of the cell sums %.3g\n", max_rel);
}

TEST(SphereBoxVolumePeriodic, CellsOfOnePeriodSumToTheBall) {
  const int n = 4;
  const double h = 0.5;
  const Vec3 lo(0, -1, 2);
  const Vec3 period = Vec3::Constant(n * h);
  double max_rel = 0;
  const std::array<std::array<bool, 3>, 4> flags = {
      {{true, false, false}, {false, true, false}, {true, true, false}, {true, true, true}}};
  for (const auto& periodic : flags) {
    for (double r : {0.3, 0.7, 1.6}) {  // 1.6 > period / 2: images overlap one another
      for (const Vec3& rel_c :
           {Vec3(0.1, 0.05, 0.02), Vec3(1.97, 1.0, 1.99), Vec3(0, 0, 0), Vec3(2.0, 1.3, 0.75)}) {
        const Vec3 c = lo + rel_c;
        // One period of cells on periodic axes; enough cells to hold the ball elsewhere.
        int first[3], last[3];
        for (int i = 0; i < 3; ++i) {
          first[i] = periodic[i] ? 0 : static_cast<int>(std::floor((c[i] - r - lo[i]) / h)) - 1;
          last[i] = periodic[i] ? n - 1 : static_cast<int>(std::floor((c[i] + r - lo[i]) / h)) + 1;
        }
        double sum = 0;
        for (int i = first[0]; i <= last[0]; ++i) {
          for (int j = first[1]; j <= last[1]; ++j) {
            for (int k = first[2]; k <= last[2]; ++k) {
              const Vec3 cell = lo + h * Vec3(i, j, k);
              sum += lsc::sphere_box_volume_periodic(c, r, cell, cell + Vec3::Constant(h), period, periodic);
            }
          }
        }
        const double vb = ball_volume(r);
        const double rel = std::abs(sum - vb) / vb;
        max_rel = std::max(max_rel, rel);
        EXPECT_LE(rel, 1e-12) << "r=" << r << " c=" << c.transpose() << " periodic " << periodic[0]
                              << periodic[1] << periodic[2];
      }
    }
  }
  std::printf("[ periodic grid ] max rel err of the cell sums %.3g\n", max_rel);
}

TEST(SphereBoxVolumePeriodic, ImagesAndErrors) {
  const Vec3 c(0.1, 0.5, 0.5);
  const double r = 0.3;
  const Vec3 period(1, 1, 1);
  const Vec3 lo(0.7, 0.2, 0.3), hi(1.0, 0.9, 0.8);
  // Only the image shifted by -1 along x reaches [0.7, 1.0] from the far side.
  const double direct = lsc::sphere_box_volume(c, r, lo, hi);
  const double image = lsc::sphere_box_volume(c + Vec3(1, 0, 0), r, lo, hi);
  EXPECT_EQ(direct, 0);
  EXPECT_GT(image, 0);
  EXPECT_NEAR(lsc::sphere_box_volume_periodic(c, r, lo, hi, period, {true, false, false}), image, 1e-16);
  EXPECT_EQ(lsc::sphere_box_volume_periodic(c, r, lo, hi, period, {false, true, true}), 0);
  // No periodic axis: the plain volume; the period is then not used at all.
  const Vec3 lo2(0, 0.3, 0.2), hi2(0.3, 0.6, 0.9);
  EXPECT_EQ(lsc::sphere_box_volume_periodic(c, r, lo2, hi2, Vec3::Constant(NAN), {false, false, false}),
            lsc::sphere_box_volume(c, r, lo2, hi2));
  EXPECT_THROW(lsc::sphere_box_volume_periodic(c, r, lo, hi, Vec3(0, 1, 1), {true, false, false}),
               lsc::Error);
  EXPECT_THROW(lsc::sphere_box_volume_periodic(c, r, lo, hi, Vec3(1, -1, 1), {false, true, false}),
               lsc::Error);
}

// ---------------------------------------------------------------------------
// segment_box_length.

TEST(SegmentBoxLength, AnalyticCases) {
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  auto len = [&](Vec3 a, Vec3 b) { return lsc::segment_box_length(a, b, lo, hi); };
  const Vec3 in_a(0.2, 0.3, 0.4), in_b(0.7, 0.6, 0.5);
  EXPECT_DOUBLE_EQ(len(in_a, in_b), (in_b - in_a).norm());                 // inside
  EXPECT_DOUBLE_EQ(len(Vec3(-1, 0.5, 0.5), Vec3(2, 0.5, 0.5)), 1);         // through, along x
  EXPECT_DOUBLE_EQ(len(Vec3(2, 0.5, 0.5), Vec3(-1, 0.5, 0.5)), 1);         // reversed
  EXPECT_DOUBLE_EQ(len(Vec3(-1, -1, -1), Vec3(2, 2, 2)), std::sqrt(3.0));  // main diagonal
  EXPECT_DOUBLE_EQ(len(Vec3(0.5, 0.5, 0.5), Vec3(1.5, 0.5, 0.5)), 0.5);    // leaves
  EXPECT_DOUBLE_EQ(len(Vec3(0.25, -0.5, 0.5), Vec3(1.25, 0.5, 0.5)), 0.25 * std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(len(Vec3(0.5, 0.5, -3), Vec3(0.5, 0.5, 0.25)), 0.25);  // enters
  EXPECT_DOUBLE_EQ(len(Vec3(-1, 0.5, 1), Vec3(2, 0.5, 1)), 1);            // in a face (closed box)
  EXPECT_DOUBLE_EQ(len(Vec3(-1, 1, 1), Vec3(3, 1, 1)), 1);                // along an edge
  EXPECT_DOUBLE_EQ(len(Vec3(0, 0, 0), Vec3(1, 1, 1)), std::sqrt(3.0));    // corner to corner
  EXPECT_EQ(len(Vec3(-1, 2, 0.5), Vec3(2, 2, 0.5)), 0);                   // parallel, outside
  EXPECT_EQ(len(Vec3(-1, 0.5, 0), Vec3(0.5, 2, 0)), 0);                   // misses the corner region
  EXPECT_EQ(len(Vec3(2, 0, 1), Vec3(0, 2, 1)), 0);                        // touches the edge only
  EXPECT_EQ(len(Vec3(-2, -1, 0.5), Vec3(-0.5, 0.5, 0.5)), 0);             // stops short
  EXPECT_EQ(len(in_a, in_a), 0);                                          // point
  EXPECT_EQ(lsc::segment_box_length(in_a, in_b, hi, lo), 0);              // empty box
  EXPECT_EQ(lsc::segment_box_length(in_a, in_b, Vec3(0, 0, 0.45), Vec3(1, 1, 0.45)), 0);
}

TEST(SegmentBoxLength, MatchesSampling) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0, 1);
  const Vec3 lo(-0.3, 0.1, 0.4), hi(0.6, 0.5, 1.9);
  const int samples = 200000;
  double max_err = 0;
  for (int n = 0; n < 100; ++n) {
    Vec3 a, b;
    for (int i = 0; i < 3; ++i) {
      a[i] = lo[i] - 0.6 + (hi[i] - lo[i] + 1.2) * unit(rng);
      b[i] = lo[i] - 0.6 + (hi[i] - lo[i] + 1.2) * unit(rng);
    }
    int inside = 0;
    for (int s = 0; s < samples; ++s) {
      const Vec3 p = a + (s + 0.5) / samples * (b - a);
      inside += (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    }
    const double length = (b - a).norm();
    const double estimate = length * inside / samples;
    const double err = std::abs(lsc::segment_box_length(a, b, lo, hi) - estimate);
    max_err = std::max(max_err, err / length * samples);
    // Each of the at most two boundary crossings misplaces at most one sample.
    EXPECT_LE(err, 2.0 * length / samples + 1e-15);
  }
  std::printf("[ segment sampling ] max error %.3g sample spacings\n", max_err);
}

TEST(SegmentBoxLength, GridCellsSumToTheSegment) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  const Vec3 origin(-1, 0.5, 2);
  const Vec3 h(0.7, 0.45, 0.6);
  const int n = 6;
  const Vec3 grid_lo = origin, grid_hi = origin + n * h;
  double max_rel = 0;
  for (int m = 0; m < 100; ++m) {
    Vec3 a, b;
    // Half the segments inside the grid, half reaching beyond it.
    const double margin = m % 2 ? 0.0 : 0.3;
    for (int i = 0; i < 3; ++i) {
      const double span = n * h[i] * (1 + 2 * margin);
      a[i] = origin[i] - margin * n * h[i] + span * unit(rng);
      b[i] = origin[i] - margin * n * h[i] + span * unit(rng);
    }
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          const Vec3 cell = origin + Vec3(i * h.x(), j * h.y(), k * h.z());
          sum += lsc::segment_box_length(a, b, cell, cell + h);
        }
      }
    }
    const double expect = margin == 0 ? (b - a).norm() : lsc::segment_box_length(a, b, grid_lo, grid_hi);
    if (margin > 0) {  // the clipped length itself, by sampling along the segment
      int inside = 0;
      const int samples = 100000;
      for (int s = 0; s < samples; ++s) {
        const Vec3 p = a + (s + 0.5) / samples * (b - a);
        inside += (p.array() >= grid_lo.array()).all() && (p.array() <= grid_hi.array()).all();
      }
      EXPECT_NEAR(expect, (b - a).norm() * inside / samples, 2.0 * (b - a).norm() / samples);
    }
    const double rel = std::abs(sum - expect) / std::max(expect, 1e-300);
    if (expect > 0) max_rel = std::max(max_rel, rel);
    EXPECT_LE(std::abs(sum - expect), 1e-13 * (b - a).norm()) << "segment " << m;
  }
  std::printf("[ segment grid ] max rel err of the cell sums %.3g\n", max_rel);
}

}  // namespace
