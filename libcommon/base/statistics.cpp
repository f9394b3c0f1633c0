#include "libcommon/base/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace lsc {

namespace {

std::vector<Scalar> finite(const std::vector<Scalar>& x) {
  std::vector<Scalar> out;
  for (Scalar v : x)
    if (std::isfinite(v)) out.push_back(v);
  return out;
}

Scalar mean_of(const std::vector<Scalar>& x) {
  Scalar s = 0;
  for (Scalar v : x) s += v;
  return x.empty() ? kNaN : s / Scalar(x.size());
}

Scalar quadrature(Scalar a, Scalar b) {
  if (!std::isfinite(a)) return b;
  if (!std::isfinite(b)) return a;
  return std::sqrt(a * a + b * b);
}

}  // namespace

Scalar integrated_autocorrelation_time(const std::vector<Scalar>& x) {
  const std::size_t n = x.size();
  if (n < 2) return kNaN;
  const Scalar m = mean_of(x);
  auto autocov = [&](std::size_t t) {
    Scalar s = 0;
    for (std::size_t i = 0; i + t < n; ++i) s += (x[i] - m) * (x[i + t] - m);
    return s / Scalar(n);
  };
  const Scalar c0 = autocov(0);
  if (!(c0 > 0)) return 0.5;  // a constant series: no fluctuation to correlate
  // Sokal's window: sum rho(t) up to the first M with M >= 5 tau(M),
  // searched up to n/4 (beyond, the estimated rho(t) are dominated by the
  // subtracted mean and sum to -1/2). No such M: the window is shorter than
  // a few correlation times (NaN: the caller takes batch means).
  constexpr Scalar kWindow = 5;
  Scalar tau = 0.5;
  for (std::size_t t = 1; t <= n / 4; ++t) {
    tau += autocov(t) / c0;
    if (Scalar(t) >= kWindow * tau) return std::clamp(tau, Scalar(0.5), Scalar(n) / 2);
  }
  return kNaN;
}

Scalar batch_means_se(const std::vector<Scalar>& x, int batches) {
  const std::size_t len = batches > 1 ? x.size() / std::size_t(batches) : 0;
  if (len < 2) return kNaN;
  const std::size_t skip = x.size() - len * std::size_t(batches);  // the oldest samples
  std::vector<Scalar> means(std::size_t(batches), 0);
  for (std::size_t b = 0; b < means.size(); ++b) {
    for (std::size_t i = 0; i < len; ++i) means[b] += x[skip + b * len + i];
    means[b] /= Scalar(len);
  }
  const Scalar m = mean_of(means);
  Scalar ss = 0;
  for (Scalar v : means) ss += (v - m) * (v - m);
  return std::sqrt(ss / Scalar(batches - 1) / Scalar(batches));
}

Estimate time_average(const std::vector<Scalar>& series) {
  const std::vector<Scalar> x = finite(series);
  Estimate e;
  e.n = int64_t(x.size());
  e.mean = mean_of(x);
  if (e.n < 2) return e;
  Scalar ss = 0;
  for (Scalar v : x) ss += (v - e.mean) * (v - e.mean);
  const Scalar var = ss / Scalar(e.n - 1);
  e.tau_int = integrated_autocorrelation_time(x);
  if (std::isfinite(e.tau_int)) {
    // Var(mean) = 2 tau_int sigma^2 / n (Sokal 1997, eq. 3.20).
    e.se_time = std::sqrt(2 * e.tau_int * var / Scalar(e.n));
  } else {
    // Too short for Sokal's window: batch means, at least independent samples.
    const Scalar independent = std::sqrt(var / Scalar(e.n));
    const Scalar batch = batch_means_se(x);
    e.se_time = std::isfinite(batch) ? std::max(batch, independent) : std::sqrt(var);
    e.tau_int = var > 0 ? Scalar(e.n) * e.se_time * e.se_time / (2 * var) : Scalar(0.5);
  }
  e.se = e.se_time;
  return e;
}

Scalar mirror_spread(const std::vector<Scalar>& a, const std::vector<Scalar>& b) {
  return 0.5 * std::abs(mean_of(finite(a)) - mean_of(finite(b)));
}

Estimate with_space(Estimate e, Scalar se_space) {
  e.se_space = se_space;
  e.se = quadrature(e.se_time, se_space);
  return e;
}

int64_t mser_truncation(const std::vector<Scalar>& series, int batch) {
  // Non-finite samples (a column without rods) are left out; the result is
  // an index into `series`.
  std::vector<Scalar> x;
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < series.size(); ++i)
    if (std::isfinite(series[i])) {
      x.push_back(series[i]);
      at.push_back(i);
    }
  if (batch < 1) batch = 1;
  const std::size_t m = x.size() / std::size_t(batch);
  if (m < 4) return -1;
  std::vector<Scalar> y(m, 0);
  for (std::size_t i = 0; i < m; ++i) {
    for (int k = 0; k < batch; ++k) y[i] += x[i * batch + k];
    y[i] /= batch;
  }
  // Suffix sums give each truncation's statistic in O(1).
  std::vector<Scalar> s1(m + 1, 0), s2(m + 1, 0);
  for (std::size_t i = m; i-- > 0;) {
    s1[i] = s1[i + 1] + y[i];
    s2[i] = s2[i + 1] + y[i] * y[i];
  }
  const std::size_t dmax = m / 2;
  std::size_t best = 0;
  Scalar best_stat = std::numeric_limits<Scalar>::infinity();
  for (std::size_t d = 0; d <= dmax; ++d) {
    const Scalar k = Scalar(m - d);
    const Scalar ss = std::max(Scalar(0), s2[d] - s1[d] * s1[d] / k);
    const Scalar stat = ss / (k * k);
    if (stat < best_stat) {
      best_stat = stat;
      best = d;
    }
  }
  if (best == dmax) return -1;
  return int64_t(at[best * std::size_t(batch)]);
}

void ElementwiseStats::add(const std::vector<Scalar>& a) {
  if (mean_.empty() && n_.empty()) {
    mean_.assign(a.size(), 0);
    m2_.assign(a.size(), 0);
    n_.assign(a.size(), 0);
  }
  if (a.size() != mean_.size()) throw Error("element-wise statistics: arrays of different lengths");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i])) continue;
    const Scalar d = a[i] - mean_[i];
    mean_[i] += d / Scalar(++n_[i]);
    m2_[i] += d * (a[i] - mean_[i]);
  }
}

std::vector<Scalar> ElementwiseStats::mean() const {
  std::vector<Scalar> r(mean_.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = n_[i] > 0 ? mean_[i] : kNaN;
  return r;
}

std::vector<Scalar> ElementwiseStats::stddev() const {
  std::vector<Scalar> r(mean_.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = n_[i] > 0 ? std::sqrt(m2_[i] / n_[i]) : kNaN;
  return r;
}

}  // namespace lsc
