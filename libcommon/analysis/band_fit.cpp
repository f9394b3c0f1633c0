#include "libcommon/analysis/band_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace lsc {

namespace {

// Sum of squared residuals r_i = u_i + 1/2 erf((y_i - yc) / W).
Scalar cost(const std::vector<Scalar>& y, const std::vector<Scalar>& u, Scalar yc, Scalar w) {
  Scalar s = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const Scalar r = u[i] + 0.5 * std::erf((y[i] - yc) / w);
    s += r * r;
  }
  return s;
}

// The finite points (y_i, u_i), sorted by y.
struct Points {
  std::vector<Scalar> y, u;
};
Points sorted_points(const std::vector<Scalar>& y_in, const std::vector<Scalar>& u_in) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < std::min(y_in.size(), u_in.size()); ++i)
    if (std::isfinite(y_in[i]) && std::isfinite(u_in[i])) idx.push_back(i);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return y_in[a] < y_in[b]; });
  Points p;
  for (std::size_t k : idx) {
    p.y.push_back(y_in[k]);
    p.u.push_back(u_in[k]);
  }
  return p;
}

// Start of the fit: y_c at the crossing u = 0 nearest the middle (or at the
// smallest |u|), W from the area under 1/2 - |u|, then the best of a coarse
// scan of W around it (guards against a poor area estimate).
std::pair<Scalar, Scalar> start_guess(const Points& p) {
  const std::vector<Scalar>&y = p.y, &u = p.u;
  const std::size_t n = y.size();
  const Scalar span = y.back() - y.front(), dy = span / Scalar(n - 1);
  Scalar yc = y[0], best = std::abs(u[0]);
  for (std::size_t k = 1; k < n; ++k)
    if (std::abs(u[k]) < best) {
      best = std::abs(u[k]);
      yc = y[k];
    }
  const Scalar mid = 0.5 * (y.front() + y.back());
  Scalar best_dist = std::numeric_limits<Scalar>::infinity();
  for (std::size_t k = 0; k + 1 < n; ++k)
    if ((u[k] > 0) != (u[k + 1] > 0) && u[k] != u[k + 1]) {
      const Scalar yk = y[k] + (y[k + 1] - y[k]) * u[k] / (u[k] - u[k + 1]);  // linear zero
      if (std::abs(yk - mid) < best_dist) {
        best_dist = std::abs(yk - mid);
        yc = yk;
      }
    }
  // W0 = sqrt(pi) * integral (1/2 - |u|) dy (trapezoid), since that integral is W / sqrt(pi).
  Scalar area = 0;
  for (std::size_t k = 0; k + 1 < n; ++k)
    area += 0.5 * (y[k + 1] - y[k]) *
            (std::max(Scalar(0), 0.5 - std::abs(u[k])) + std::max(Scalar(0), 0.5 - std::abs(u[k + 1])));
  const Scalar w = std::clamp(std::sqrt(kPi) * area, 0.25 * dy, span);
  Scalar w_best = w, c_best = cost(y, u, yc, w);
  for (int e = -8; e <= 8; ++e) {
    const Scalar wt = w * std::pow(2.0, 0.5 * e);
    const Scalar ct = cost(y, u, yc, wt);
    if (ct < c_best) {
      c_best = ct;
      w_best = wt;
    }
  }
  return {yc, w_best};
}

// The state of the Levenberg-Marquardt iteration on p = (y_c, s = ln W):
// cost c, damping lambda.
struct Fit {
  Scalar yc, s, c, lambda = 1e-3;
  int iterations = 0;
  bool converged = false;
};

// Normal equations A dp = b of the step, A = J^T J, b = -J^T r, with
// r_i = u_i + 1/2 erf(t_i), t_i = (y_i - y_c) / W:
// dr/dy_c = -exp(-t^2) / (sqrt(pi) W), dr/ds = -t exp(-t^2) / sqrt(pi).
void normal_equations(const Points& p, const Fit& f, Eigen::Matrix2d& A, Eigen::Vector2d& b) {
  const Scalar isp = 1 / std::sqrt(kPi), wc = std::exp(f.s);
  A.setZero();
  b.setZero();
  for (std::size_t k = 0; k < p.y.size(); ++k) {
    const Scalar t = (p.y[k] - f.yc) / wc, g = std::exp(-t * t) * isp;
    const Scalar rk = p.u[k] + 0.5 * std::erf(t);
    const Eigen::Vector2d jk(-g / wc, -t * g);
    A += jk * jk.transpose();
    b -= jk * rk;
  }
}

// One Levenberg-Marquardt iteration: raises the damping until a step goes
// downhill (at most 40 times). False when none does: a minimum to working
// precision.
bool lm_iteration(const Points& p, const BandFitOptions& opt, Fit& f) {
  Eigen::Matrix2d A;
  Eigen::Vector2d b;
  normal_equations(p, f, A, b);
  if (b.cwiseAbs().maxCoeff() == 0) return false;  // exact fit or flat cost: nothing to improve
  const Scalar wc = std::exp(f.s);
  for (int tries = 0; tries < 40; ++tries) {
    Eigen::Matrix2d Ad = A;
    Ad(0, 0) += f.lambda * A(0, 0);  // Marquardt scaling: (A + lambda diag A) dp = b
    Ad(1, 1) += f.lambda * A(1, 1);
    const Eigen::Vector2d dp = Ad.ldlt().solve(b);
    if (!dp.allFinite()) {
      f.lambda *= 10;
      continue;
    }
    const Scalar yn = f.yc + dp[0], sn = f.s + std::clamp(dp[1], -2.0, 2.0);
    const Scalar cn = cost(p.y, p.u, yn, std::exp(sn));
    if (cn > f.c) {
      f.lambda *= 10;
      continue;
    }
    const bool small_step =
        std::abs(dp[0]) <= opt.tolerance * (std::abs(f.yc) + wc) && std::abs(dp[1]) <= opt.tolerance;
    // A tiny gain counts only for a first-try (lightly damped) step.
    const bool small_gain = tries == 0 && f.c - cn <= opt.tolerance * f.c;
    f.yc = yn;
    f.s = sn;
    if (small_step || small_gain) f.converged = true;
    f.c = cn;
    f.lambda = std::max(f.lambda * 0.3, 1e-12);
    return true;
  }
  return false;
}

}  // namespace

BandFit fit_erf_profile(const std::vector<Scalar>& y_in, const std::vector<Scalar>& u_in,
                        const BandFitOptions& opt) {
  BandFit fit;
  fit.y_c = fit.width = fit.r2 = fit.rms = kNaN;
  const Points pts = sorted_points(y_in, u_in);
  const std::vector<Scalar>&y = pts.y, &u = pts.u;
  const std::size_t n = y.size();
  fit.points = static_cast<int>(n);
  if (n < 3) return fit;
  const Scalar span = y.back() - y.front();
  if (!(span > 0)) return fit;
  const auto [yc0, w0] = start_guess(pts);
  Fit f{yc0, std::log(w0), cost(y, u, yc0, w0)};
  for (; f.iterations < opt.max_iterations && !f.converged; ++f.iterations)
    if (!lm_iteration(pts, opt, f)) {
      f.converged = true;
      break;
    }
  fit.iterations = f.iterations;
  fit.y_c = f.yc;
  fit.width = std::exp(f.s);
  const Scalar mean_u = std::accumulate(u.begin(), u.end(), Scalar(0)) / Scalar(n);
  Scalar ss_tot = 0;
  for (Scalar v : u) ss_tot += (v - mean_u) * (v - mean_u);
  fit.rms = std::sqrt(f.c / Scalar(n));
  fit.r2 = ss_tot > 0 ? 1 - f.c / ss_tot : kNaN;
  fit.fitted = true;
  fit.converged = f.converged && std::isfinite(fit.y_c) && std::isfinite(fit.width);
  fit.in_range = fit.width <= 2 * span && fit.y_c >= y.front() - fit.width && fit.y_c <= y.back() + fit.width;
  return fit;
}

std::vector<BandFit> fit_band(const std::vector<Scalar>& y, int nz, const std::vector<Scalar>& phi,
                              const std::vector<Scalar>& vx, Scalar v0, const BandFitOptions& opt) {
  const std::size_t ny = y.size();
  std::vector<BandFit> out(std::max(0, nz));
  std::vector<Scalar> yy, uu;
  for (int iz = 0; iz < nz; ++iz) {
    yy.clear();
    uu.clear();
    for (std::size_t iy = 0; iy < ny; ++iy) {
      const std::size_t c = iy * std::size_t(nz) + iz;
      if (!(phi[c] >= opt.phi_min) || !std::isfinite(vx[c])) continue;
      yy.push_back(y[iy]);
      uu.push_back(vx[c] / v0);  // u = v_x / V0
    }
    if (static_cast<int>(yy.size()) < std::max(3, opt.min_points)) {
      out[iz].y_c = out[iz].width = out[iz].r2 = out[iz].rms = kNaN;
      out[iz].points = static_cast<int>(yy.size());
      continue;
    }
    out[iz] = fit_erf_profile(yy, uu, opt);
  }
  return out;
}

BandWidth mean_band_width(const std::vector<BandFit>& fits, const std::vector<Scalar>& z, Scalar z_lo,
                          Scalar z_hi) {
  BandWidth b;
  Scalar s = 0, s2 = 0;
  for (std::size_t i = 0; i < std::min(fits.size(), z.size()); ++i) {
    if (!(z[i] >= z_lo && z[i] <= z_hi) || fits[i].status() != 0) continue;
    s += fits[i].width;
    s2 += fits[i].width * fits[i].width;
    ++b.rows;
  }
  if (b.rows == 0) {
    b.mean = b.stddev = kNaN;
    return b;
  }
  b.mean = s / b.rows;
  b.stddev = std::sqrt(std::max(Scalar(0), s2 / b.rows - b.mean * b.mean));
  return b;
}

}  // namespace lsc
