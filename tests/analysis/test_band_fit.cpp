// Tests for libcommon/band_fit: the erf fit recovers y_c and W from synthetic
// profiles (exact and noisy, wide and narrow bands, bands off-centre), rows
// with too little material are skipped, and the z-range average of W.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "libcommon/analysis/band_fit.hpp"

using namespace lsc;

namespace {

// The LSC column centres: 29 cells over y in [-Ly/2, Ly/2], Ly = 25 * 8.55 mm.
std::vector<Scalar> lsc_columns(int ny = 29) {
  const Scalar ly = 25 * 8.55e-3;
  std::vector<Scalar> y(ny);
  for (int i = 0; i < ny; ++i) y[i] = -0.5 * ly + (i + 0.5) * ly / ny;
  return y;
}

// u(y) = -1/2 erf((y - yc) / w) + noise.
std::vector<Scalar> profile(const std::vector<Scalar>& y, Scalar yc, Scalar w, Scalar noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<Scalar> g(0, noise);
  std::vector<Scalar> u(y.size());
  for (std::size_t i = 0; i < y.size(); ++i)
    u[i] = -0.5 * std::erf((y[i] - yc) / w) + (noise > 0 ? g(rng) : 0);
  return u;
}

}  // namespace

TEST(BandFit, ExactProfileIsRecoveredToRoundOff) {
  const auto y = lsc_columns();
  for (Scalar yc : {-0.03, 0.0, 0.011, 0.05})
    for (Scalar w : {0.004, 0.012, 0.03, 0.08}) {
      const BandFit f = fit_erf_profile(y, profile(y, yc, w, 0, 0));
      ASSERT_TRUE(f.fitted);
      EXPECT_TRUE(f.converged) << "yc " << yc << " w " << w;
      EXPECT_NEAR(f.y_c, yc, 1e-7 * w) << "w " << w;
      EXPECT_NEAR(f.width, w, 1e-7 * w) << "yc " << yc;
      EXPECT_GT(f.r2, 1 - 1e-12);
      EXPECT_LT(f.rms, 1e-8);
      EXPECT_EQ(f.status(), 0);
    }
}

TEST(BandFit, NoisyProfileIsRecoveredWithinNoise) {
  // Noise 0.02 V0 per cell (the scatter of a time-averaged DEM profile).
  const auto y = lsc_columns();
  const Scalar yc = 0.012, w = 0.018;
  Scalar mean_dyc = 0, mean_dw = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const BandFit f = fit_erf_profile(y, profile(y, yc, w, 0.02, 100 + t));
    ASSERT_TRUE(f.converged) << "trial " << t;
    // With 29 points and this noise the standard error is ~0.03 W; allow 5 sigma.
    EXPECT_NEAR(f.y_c, yc, 0.15 * w) << "trial " << t;
    EXPECT_NEAR(f.width, w, 0.2 * w) << "trial " << t;
    EXPECT_GT(f.r2, 0.97);
    EXPECT_NEAR(f.rms, 0.02, 0.01);
    mean_dyc += (f.y_c - yc) / trials;
    mean_dw += (f.width - w) / trials;
  }
  // The fit is unbiased to within the scatter of the mean of 40 trials.
  EXPECT_LT(std::abs(mean_dyc), 0.03 * w);
  EXPECT_LT(std::abs(mean_dw), 0.04 * w);
}

TEST(BandFit, NarrowBandNearTheSplitAndBandOffToOneSide) {
  const auto y = lsc_columns(49);
  // A band narrower than one cell (the bottom rows) and one near a wall.
  for (auto [yc, w] : {std::pair{0.0015, 0.002}, std::pair{0.07, 0.01}, std::pair{-0.08, 0.02}}) {
    const BandFit f = fit_erf_profile(y, profile(y, yc, w, 0.005, 7));
    ASSERT_TRUE(f.converged);
    EXPECT_NEAR(f.y_c, yc, 0.2 * w);
    EXPECT_NEAR(f.width, w, 0.3 * w);
  }
}

TEST(BandFit, StartDoesNotNeedAZeroCrossing) {
  // The band centre lies beyond the last column: the profile never changes sign.
  std::vector<Scalar> y;
  for (int i = 0; i < 20; ++i) y.push_back(-0.1 + 0.005 * i);  // up to -0.005
  const BandFit f = fit_erf_profile(y, profile(y, 0.004, 0.02, 0, 0));
  ASSERT_TRUE(f.converged);
  EXPECT_EQ(f.status(), 0);  // y_c lies within W of the data
  EXPECT_NEAR(f.y_c, 0.004, 1e-6);
  EXPECT_NEAR(f.width, 0.02, 1e-6);
}

TEST(BandFit, FlatProfileIsMarkedUndetermined) {
  // Before shearing: u = 0 +- noise; W runs off to infinity or y_c out of range.
  const auto y = lsc_columns();
  std::mt19937_64 rng(3);
  std::normal_distribution<Scalar> g(0, 0.01);
  std::vector<Scalar> u(y.size());
  for (Scalar& v : u) v = g(rng);
  const BandFit f = fit_erf_profile(y, u);
  EXPECT_TRUE(f.fitted);
  EXPECT_FALSE(f.in_range) << "y_c " << f.y_c << " W " << f.width;
  EXPECT_NE(f.status(), 0);
  EXPECT_EQ(mean_band_width({f}, {0.0}, -1, 1).rows, 0);
}

TEST(BandFit, TooFewPointsAreNotFitted) {
  const BandFit f = fit_erf_profile({0.0, 0.01}, {0.1, -0.1});
  EXPECT_FALSE(f.fitted);
  EXPECT_EQ(f.status(), 1);
  EXPECT_TRUE(std::isnan(f.width));
}

TEST(BandFit, RowsWithLittleMaterialAreSkippedAndMarked) {
  const auto y = lsc_columns();
  const int ny = static_cast<int>(y.size()), nz = 4;
  const Scalar v0 = 0.038;
  std::vector<Scalar> phi(ny * nz), vx(ny * nz);
  const Scalar w[nz] = {0.005, 0.01, 0.02, 0.04};
  for (int iy = 0; iy < ny; ++iy)
    for (int iz = 0; iz < nz; ++iz) {
      const int c = iy * nz + iz;
      phi[c] = iz == 3 ? 0.05 : 0.58;  // the top row is (almost) empty
      vx[c] = -0.5 * v0 * std::erf(y[iy] / w[iz]);
    }
  // Row 2: only 4 cells hold material (fewer than min_points = 5).
  for (int iy = 0; iy < ny; ++iy)
    if (iy < 12 || iy > 15) phi[iy * nz + 2] = 0.1;
  // An empty cell (NaN velocity) in row 0 is simply left out.
  vx[5 * nz + 0] = std::nan("");
  const std::vector<BandFit> fits = fit_band(y, nz, phi, vx, v0);
  ASSERT_EQ(fits.size(), 4u);
  EXPECT_EQ(fits[0].status(), 0);
  EXPECT_EQ(fits[0].points, ny - 1);
  EXPECT_NEAR(fits[0].width, w[0], 1e-6);
  EXPECT_EQ(fits[1].status(), 0);
  EXPECT_NEAR(fits[1].width, w[1], 1e-6);
  EXPECT_NEAR(fits[1].y_c, 0, 1e-8);
  EXPECT_EQ(fits[2].status(), 1);
  EXPECT_EQ(fits[2].points, 4);
  EXPECT_EQ(fits[3].status(), 1);
  EXPECT_TRUE(std::isnan(fits[3].width));

  // Mean over z in [0.5, 1.5] (rows 1 and 2 by centre): row 2 is skipped.
  const std::vector<Scalar> z = {0, 1, 2, 3};
  const BandWidth b = mean_band_width(fits, z, 0.5, 2.5);
  EXPECT_EQ(b.rows, 1);
  EXPECT_NEAR(b.mean, w[1], 1e-6);
  const BandWidth b2 = mean_band_width(fits, z, 0, 1);
  EXPECT_EQ(b2.rows, 2);
  EXPECT_NEAR(b2.mean, 0.5 * (w[0] + w[1]), 1e-6);
  EXPECT_NEAR(b2.stddev, 0.5 * (w[1] - w[0]), 1e-6);
  EXPECT_EQ(mean_band_width(fits, z, 2.5, 4).rows, 0);
  EXPECT_TRUE(std::isnan(mean_band_width(fits, z, 2.5, 4).mean));
}
