// Standard errors of correlated series against AR(1) processes of known
// correlation, the mirror term, and steady-state detection on series with a
// known transient or drift.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "libcommon/base/statistics.hpp"

using namespace lsc;

namespace {

// x_t = phi x_{t-1} + eps_t, eps ~ N(0, 1), started in its stationary law.
std::vector<Scalar> ar1(double phi, std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> eps(0, 1);
  std::vector<Scalar> x(n);
  x[0] = eps(rng) / std::sqrt(1 - phi * phi);
  for (std::size_t t = 1; t < n; ++t) x[t] = phi * x[t - 1] + eps(rng);
  return x;
}

// Exact for AR(1): tau_int = (1 + phi) / (2 (1 - phi)), Var(x) = 1 / (1 - phi^2).
double ar1_tau(double phi) { return (1 + phi) / (2 * (1 - phi)); }

}  // namespace

TEST(Statistics, AutocorrelationTimeOfAR1) {
  std::mt19937_64 rng(1);
  for (double phi : {0.0, 0.5, 0.8, 0.95}) {
    const auto x = ar1(phi, 200000, rng);
    EXPECT_NEAR(integrated_autocorrelation_time(x), ar1_tau(phi), 0.1 * ar1_tau(phi)) << phi;
  }
  EXPECT_DOUBLE_EQ(integrated_autocorrelation_time(std::vector<Scalar>(10, 3.0)), 0.5);
  EXPECT_TRUE(std::isnan(integrated_autocorrelation_time({1.0})));
  // A window shorter than a few correlation times (here 40 samples of a
  // process with tau = 19.5) has no Sokal window: NaN, and time_average
  // takes batch means (5 batches of 8, computed here by hand), which is not
  // below the independent-samples error.
  const auto short_series = ar1(0.95, 40, rng);
  EXPECT_TRUE(std::isnan(integrated_autocorrelation_time(short_series)));
  const Estimate e = time_average(short_series);
  double bm[5] = {0, 0, 0, 0, 0}, m = 0, ss = 0, sx = 0;
  for (int i = 0; i < 40; ++i) bm[i / 8] += short_series[i] / 8;
  for (double b : bm) m += b / 5;
  for (double b : bm) ss += (b - m) * (b - m);
  for (Scalar v : short_series) sx += (v - e.mean) * (v - e.mean);
  EXPECT_NEAR(e.se, std::max(std::sqrt(ss / 4 / 5), std::sqrt(sx / 39 / 40)), 1e-12);
  EXPECT_NEAR(e.tau_int, 40 * e.se * e.se / (2 * sx / 39), 1e-9);
}

// Batch means (the fallback of short windows) give a 95 % interval, with
// the t quantile of 4 degrees of freedom (2.776), that covers the true mean
// of an AR(1) series about 95 % of the time when a batch spans many
// correlation times (n = 200, tau = 4.5, batches of 40).
TEST(Statistics, BatchMeansIntervalCoversTheTrueMean) {
  std::mt19937_64 rng(7);
  int covered = 0;
  const int reps = 2000;
  for (int r = 0; r < reps; ++r) {
    const auto x = ar1(0.8, 200, rng);
    double m = 0;
    for (Scalar v : x) m += v / 200;
    covered += std::abs(m) < 2.776 * batch_means_se(x);
  }
  EXPECT_NEAR(covered / double(reps), 0.95, 0.03);
  EXPECT_TRUE(std::isnan(batch_means_se({1, 2, 3, 4, 5, 6, 7, 8, 9})));  // batches of 1
}

// The estimated standard error of one series matches the true spread of
// the means of many independent series, and the analytic value, within 20 %.
TEST(Statistics, StandardErrorOfCorrelatedSeriesIsRecovered) {
  std::mt19937_64 rng(2);
  for (double phi : {0.0, 0.7, 0.9}) {
    const std::size_t n = 4000;
    const int reps = 400;
    double sum = 0, sum2 = 0, se_sum = 0;
    for (int r = 0; r < reps; ++r) {
      const Estimate e = time_average(ar1(phi, n, rng));
      sum += e.mean;
      sum2 += e.mean * e.mean;
      se_sum += e.se;
      ASSERT_EQ(e.n, int64_t(n));
    }
    const double spread = std::sqrt(sum2 / reps - (sum / reps) * (sum / reps));
    const double analytic = std::sqrt(2 * ar1_tau(phi) / (1 - phi * phi) / n);
    EXPECT_NEAR(se_sum / reps, spread, 0.2 * spread) << phi;
    EXPECT_NEAR(se_sum / reps, analytic, 0.2 * analytic) << phi;
    // The plain standard error of the mean understates it by sqrt(2 tau).
    if (phi >= 0.7) {
      EXPECT_LT(std::sqrt(1 / (1 - phi * phi) / n), 0.5 * spread);
    }
  }
}

TEST(Statistics, NaNEntriesAreLeftOutAndTinySamplesHaveNoError) {
  const Estimate e = time_average({1, std::nan(""), 3});
  EXPECT_EQ(e.n, 2);
  EXPECT_DOUBLE_EQ(e.mean, 2);
  EXPECT_TRUE(std::isfinite(e.se));
  const Estimate one = time_average({5});
  EXPECT_DOUBLE_EQ(one.mean, 5);
  EXPECT_TRUE(std::isnan(one.se));
  EXPECT_TRUE(std::isnan(time_average({}).mean));
}

TEST(Statistics, MirrorSpreadAddsInQuadrature) {
  EXPECT_DOUBLE_EQ(mirror_spread({1, 3}, {5, 7, std::nan("")}), 2.0);  // means 2 and 6
  Estimate e;
  e.mean = 1;
  e.se_time = 3;
  const Estimate s = with_space(e, 4);
  EXPECT_DOUBLE_EQ(s.se, 5);
  EXPECT_DOUBLE_EQ(s.se_space, 4);
  EXPECT_DOUBLE_EQ(with_space(e, std::nan("")).se, 3);  // no spatial term
  EXPECT_TRUE(std::isnan(mirror_spread({1}, {})));
}

TEST(Statistics, MserFindsTheEndOfAKnownTransient) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 1);
  // A relaxation 20 exp(-t / 100) on unit noise: the bias falls below the
  // noise's standard error near t ~ 100 ln(20) ~ 300..500.
  std::vector<Scalar> x(5000);
  for (std::size_t t = 0; t < x.size(); ++t) x[t] = 20 * std::exp(-double(t) / 100) + noise(rng);
  const int64_t d = mser_truncation(x, 5);
  EXPECT_GT(d, 150);
  EXPECT_LT(d, 900);
  // A stationary series is steady from (nearly) the start.
  std::vector<Scalar> flat(5000);
  for (Scalar& v : flat) v = noise(rng);
  EXPECT_GE(mser_truncation(flat, 5), 0);
  EXPECT_LT(mser_truncation(flat, 5), 500);
  // A series that drifts throughout never becomes steady.
  std::vector<Scalar> drift(5000);
  for (std::size_t t = 0; t < drift.size(); ++t) drift[t] = 0.01 * double(t) + noise(rng);
  EXPECT_EQ(mser_truncation(drift, 5), -1);
  EXPECT_EQ(mser_truncation({1, 2, 3}, 1), -1);  // too short to tell
  // Non-finite samples are left out; the index refers to the series given.
  std::vector<Scalar> gaps = x;
  for (std::size_t t = 2000; t < 5000; t += 7) gaps[t] = std::nan("");
  const int64_t dg = mser_truncation(gaps, 5);
  EXPECT_GT(dg, 150);
  EXPECT_LT(dg, 900);
  EXPECT_TRUE(std::isfinite(gaps[std::size_t(dg)]));
}

// The element-wise window statistics against a two-pass calculation written
// here, NaN entries left out; NaN where no array had a value.
TEST(Statistics, ElementwiseStatsEqualTwoPassMeanAndPopulationStd) {
  const std::vector<std::vector<Scalar>> rows = {
      {1.0, 5.0, kNaN}, {2.0, kNaN, kNaN}, {4.0, 7.0, kNaN}, {8.0, 6.5, kNaN}};
  ElementwiseStats st;
  for (const auto& r : rows) st.add(r);
  const std::vector<Scalar> mean = st.mean(), sd = st.stddev();
  for (std::size_t i = 0; i < 2; ++i) {
    Scalar sum = 0, n = 0;
    for (const auto& r : rows)
      if (!std::isnan(r[i])) sum += r[i], n += 1;
    const Scalar m = sum / n;
    Scalar ss = 0;
    for (const auto& r : rows)
      if (!std::isnan(r[i])) ss += (r[i] - m) * (r[i] - m);
    EXPECT_NEAR(mean[i], m, 1e-12);
    EXPECT_NEAR(sd[i], std::sqrt(ss / n), 1e-12);
  }
  EXPECT_TRUE(std::isnan(mean[2]));
  EXPECT_TRUE(std::isnan(sd[2]));
  EXPECT_THROW(st.add({1.0}), Error);
}
