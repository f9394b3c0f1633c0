// Statistics of snapshot time series: window averages with standard errors
// that account for the correlation of successive snapshots, a spatial term
// for quantities measured at mirror positions, and detection of the steady
// state. (Seeds are combined in tools/lsc-summary.)
// Definitions and choices: docs/statistics.md.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "libcommon/base/types.hpp"

namespace lsc {

// A window average and its uncertainty. se_time: standard error of the
// time average, sqrt(2 tau_int s^2 / n) (s^2 the sample variance, tau_int
// the integrated autocorrelation time in samples); se_space: the spread
// between mirror positions, |m+ - m-| / 2 (NaN where there is none);
// se = sqrt(se_time^2 + se_space^2), leaving out a NaN term. NaN mean for
// n = 0 and NaN errors for n < 2.
struct Estimate {
  Scalar mean = kNaN, se = kNaN, se_time = kNaN, se_space = kNaN, tau_int = kNaN;
  int64_t n = 0;
};

// Integrated autocorrelation time tau_int = 1/2 + sum_{t=1}^{M} rho(t) of a
// series (in samples; 1/2 for uncorrelated samples), with Sokal's automatic
// window: the smallest M >= c tau_int(M), c = 5 (Madras & Sokal 1988, J.
// Stat. Phys. 50:109, eq. 2.20 ff.), searched up to M = n/4, clamped to
// [1/2, n/2]. NaN for n < 2, and NaN when no such window exists below n/4:
// the series holds less than a few correlation times (time_average then
// takes batch means).
Scalar integrated_autocorrelation_time(const std::vector<Scalar>& x);

// Standard error of the mean by non-overlapping batch means (Flegal & Jones
// 2010): the series cut into `batches` contiguous batches of equal length
// (the first n mod batches samples left out), se = sd(batch means) /
// sqrt(batches). NaN when a batch would hold fewer than 2 samples.
Scalar batch_means_se(const std::vector<Scalar>& x, int batches = 5);

// Mean and se_time of a series (non-finite entries left out, order kept):
// se_time = sqrt(2 tau_int s^2 / n) with Sokal's window, or, where the
// series is too short for one, by batch means (5 batches), never below the
// independent-samples error s / sqrt(n); tau_int then is the one that
// error implies, n se_time^2 / (2 s^2).
Estimate time_average(const std::vector<Scalar>& x);

// The spatial error of a quantity averaged over two mirror positions with
// series a and b: |mean(a) - mean(b)| / 2, the standard error of the mean
// of two samples (non-finite entries left out; NaN when a side has none).
Scalar mirror_spread(const std::vector<Scalar>& a, const std::vector<Scalar>& b);

// Adds a spatial term to an estimate (se recomputed).
Estimate with_space(Estimate e, Scalar se_space);

// Steady state by the marginal standard error rule (MSER, White 1997,
// Simulation 69:323): over batch means y_1..y_m of `batch` samples, the
// truncation d in [0, m/2] minimising sum_{i>d} (y_i - ybar_d)^2 / (m - d)^2.
// Non-finite samples are left out. Returns the index (into x) of the first
// sample of the steady part, or -1 when the minimum lies at m/2 (the series
// still drifts through its first half: not steady) or fewer than 4 batches
// of finite samples remain.
int64_t mser_truncation(const std::vector<Scalar>& x, int batch);

// Element-by-element mean and population standard deviation (1/n) of
// equally long arrays added one at a time (Welford 1962: mean += d / n,
// M2 += d (x - mean)); NaN entries are left out, and the result is NaN
// where no array had a value. The window statistics of fields.h5 and
// profiles.h5.
class ElementwiseStats {
 public:
  void add(const std::vector<Scalar>& a);  // throws lsc::Error for another length
  std::vector<Scalar> mean() const;
  std::vector<Scalar> stddev() const;

 private:
  std::vector<Scalar> mean_, m2_;
  std::vector<int64_t> n_;
};

}  // namespace lsc
