#include "libcommon/analysis/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/scene/shear_cell.hpp"

namespace lsc {

MeanSpread mean_spread(const std::vector<Scalar>& v) {
  MeanSpread m;
  Scalar sum = 0;
  for (Scalar x : v)
    if (std::isfinite(x)) {
      sum += x;
      ++m.n;
    }
  if (m.n == 0) return m;
  m.mean = sum / Scalar(m.n);
  Scalar ss = 0;
  for (Scalar x : v)
    if (std::isfinite(x)) ss += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(ss / Scalar(m.n));                                  // population (1/n), as fields.h5
  if (m.n >= 2) m.sem = std::sqrt(ss / Scalar(m.n - 1) / Scalar(m.n));  // s / sqrt(n)
  return m;
}

Layers make_layers(Scalar H) {
  Layers l;
  l.H = H;
  for (int i = 0; i < 4; ++i) {
    l.layer_edges[i] = H * i / 3.0;
    l.slice_edges[i] = H / 3.0 + H * i / 9.0;
  }
  return l;
}

RowRange rows_between(const std::vector<Scalar>& z_edges, Scalar lo, Scalar hi) {
  const int nz = int(z_edges.size()) - 1;
  RowRange r{0, 0};
  for (int i = 0; i < nz; ++i) {
    const Scalar c = 0.5 * (z_edges[i] + z_edges[i + 1]);
    if (c >= lo && c < hi) {
      if (r.count == 0) r.first = i;
      r.count = i - r.first + 1;
    }
  }
  if (r.count > 0) return r;
  const Scalar mid = 0.5 * (lo + hi);
  for (int i = 0; i < nz; ++i)
    if (mid >= z_edges[i] && mid < z_edges[i + 1]) return {i, 1};
  return {0, 0};
}

Scalar column_mean(const std::vector<Scalar>& f, int nz, int iy, RowRange rows, int stride, int comp) {
  Scalar sum = 0;
  int n = 0;
  for (int iz = rows.first; iz < rows.first + rows.count; ++iz) {
    const Scalar v = f[(std::size_t(iy) * std::size_t(nz) + std::size_t(iz)) * stride + comp];
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  }
  return n > 0 ? sum / n : kProfilesNaN;
}

std::vector<Scalar> layer_profile(const std::vector<Scalar>& f, int ny, int nz, RowRange rows, int stride,
                                  int comp) {
  std::vector<Scalar> p(ny);
  for (int iy = 0; iy < ny; ++iy) p[iy] = column_mean(f, nz, iy, rows, stride, comp);
  return p;
}

std::vector<Scalar> surface_profile(const std::vector<Scalar>& z_centres, int ny,
                                    const std::vector<Scalar>& phi) {
  const std::size_t nz = z_centres.size();
  std::vector<Scalar> h(ny);
  std::vector<Scalar> col(nz);
  for (int iy = 0; iy < ny; ++iy) {
    for (std::size_t iz = 0; iz < nz; ++iz) col[iz] = phi[std::size_t(iy) * nz + iz];
    h[iy] = bed_height(z_centres, col);
  }
  return h;
}

Scalar theta_x(const Quat& q) {
  const Vec3 p = body_axis(q).normalized();
  return std::acos(std::min(Scalar(1), std::abs(p.x())));  // SPEC §4: arccos |p . x|
}

MeanSpread mean_theta_x(const std::vector<Vec3>& x, const std::vector<Quat>& q,
                        const std::vector<int32_t>& count, const std::vector<uint8_t>& kinematic,
                        const Selection& sel) {
  std::vector<Scalar> t;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (!kinematic[b] && count[b] > 1 && sel.contains(x[b])) t.push_back(theta_x(q[b]));
  return mean_spread(t);
}

VoronoiInput voronoi_input(const State& s, Scalar z_top) {
  VoronoiInput in;
  in.periodic = {true, false, false};
  Scalar rmax = 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<Scalar>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < s.spheres.size(); ++i) {
    const Vec3& c = s.spheres.x[i];
    if (!(c.z() < z_top)) continue;
    in.centres.push_back(c);
    in.radii.push_back(s.spheres.r[i]);
    in.sphere.push_back(int32_t(i));
    rmax = std::max(rmax, s.spheres.r[i]);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  in.lo = Vec3(s.domain.lo.x(), lo.y() - rmax, lo.z() - rmax);
  in.hi = Vec3(s.domain.hi.x(), hi.y() + rmax, z_top);
  if (in.centres.empty()) in.lo = in.hi = Vec3::Zero();
  return in;
}

std::vector<Scalar> body_packing_fractions(const State& s, const VoronoiInput& in,
                                           const std::vector<Scalar>& cell_volumes) {
  const std::size_t nb = s.bodies.size();
  std::vector<Scalar> vcell(nb, 0), vbody(nb, 0);
  std::vector<int32_t> seen(nb, 0);
  for (std::size_t i = 0; i < in.sphere.size() && i < cell_volumes.size(); ++i) {
    const int32_t sp = in.sphere[i];
    const int32_t b = s.spheres.body[sp];
    const Scalar r = s.spheres.r[sp];
    vcell[b] += cell_volumes[i];
    vbody[b] += 4.0 / 3.0 * kPi * r * r * r;
    ++seen[b];
  }
  std::vector<Scalar> phi(nb, kProfilesNaN);
  for (std::size_t b = 0; b < nb; ++b)
    if (!s.bodies.kinematic[b] && seen[b] == s.bodies.count[b] && vcell[b] > 0) phi[b] = vbody[b] / vcell[b];
  return phi;
}

MeanSpread mean_over_bodies(const std::vector<Scalar>& value, const std::vector<Vec3>& x,
                            const std::vector<uint8_t>& kinematic, const Selection& sel) {
  std::vector<Scalar> v;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (!kinematic[b] && sel.contains(x[b])) v.push_back(value[b]);
  return mean_spread(v);
}

Column make_column(const std::vector<Scalar>& y_edges, Scalar centre, Scalar width) {
  require_positive("profiles.column_width", width);
  Column c{centre - width / 2, centre + width / 2, {}, {}};
  const int ny = int(y_edges.size()) - 1;
  if (ny < 1 || c.lo < y_edges.front() - 1e-12 || c.hi > y_edges.back() + 1e-12)
    throw Error("column y = " + std::to_string(c.lo) + " .. " + std::to_string(c.hi) +
                " m leaves the grid [" + std::to_string(ny < 1 ? 0.0 : y_edges.front()) + ", " +
                std::to_string(ny < 1 ? 0.0 : y_edges.back()) + "] m");
  for (int i = 0; i < ny; ++i) {
    const Scalar inside = std::min(c.hi, y_edges[i + 1]) - std::max(c.lo, y_edges[i]);
    if (inside > 1e-9 * width) {  // not a rounding sliver at a shared edge
      c.iy.push_back(i);
      c.w.push_back(inside / (y_edges[i + 1] - y_edges[i]));
    }
  }
  return c;
}

Scalar column_mean(const std::vector<Scalar>& f, int nz, const Column& col, RowRange rows, int stride,
                   int comp) {
  Scalar sum = 0, weight = 0;
  for (std::size_t c = 0; c < col.iy.size(); ++c)
    for (int iz = rows.first; iz < rows.first + rows.count; ++iz) {
      const Scalar v = f[(std::size_t(col.iy[c]) * std::size_t(nz) + std::size_t(iz)) * stride + comp];
      if (std::isfinite(v)) {
        sum += col.w[c] * v;
        weight += col.w[c];
      }
    }
  return weight > 0 ? sum / weight : kProfilesNaN;
}

MeanSpread tile_spread(const std::vector<Scalar>& y_edges, const std::vector<Scalar>& profile,
                       const SceneConfig& cfg) {
  if (profile.empty() || profile.size() + 1 != y_edges.size()) return {};
  const Scalar width = cfg.column_width, a = cfg.position_a, b = cfg.position_b;
  // Centres a + k width, each tile clear of B's columns at -b and +b.
  const int k_lo = -int(std::floor((b + a - width) / width + 1e-9)),
            k_hi = int(std::floor((b - a - width) / width + 1e-9));
  std::vector<Scalar> tiles;
  for (int k = k_lo; k <= k_hi; ++k)
    tiles.push_back(column_mean(profile, 1, make_column(y_edges, cfg.position_a + k * width, width), {0, 1}));
  return mean_spread(tiles);
}

void PositionSeries::push(const PositionSample& s) {
  pressure.push_back(s.pressure);
  phi.push_back(s.phi);
  theta_x.push_back(s.theta_x);
  stress.push_back(s.stress);
  rods.push_back(s.rods);
  for (int j = 0; j < 3; ++j) slice_pressure[j].push_back(s.slice_pressure[j]);
}

std::vector<Scalar> PositionSeries::stress_component(int a) const {
  std::vector<Scalar> r;
  for (const Vec3& v : stress) r.push_back(v[a]);
  return r;
}

namespace {
constexpr Scalar kDeg = 180.0 / kPi;
}  // namespace

BedGeometry bed_geometry(Scalar H, const std::vector<Scalar>& z_edges) {
  BedGeometry g;
  g.layers = make_layers(H);
  g.middle = rows_between(z_edges, g.layers.layer_edges[1], g.layers.layer_edges[2]);
  for (int j = 0; j < 3; ++j)
    g.slices[j] = rows_between(z_edges, g.layers.slice_edges[j], g.layers.slice_edges[j + 1]);
  return g;
}

PositionSample sample_position(const FieldsFrame& f, int nz, const Column& col, const BedGeometry& bed,
                               const State& st) {
  PositionSample s;
  s.pressure = column_mean(f.P, nz, col, bed.middle);
  s.phi = column_mean(f.phi, nz, col, bed.middle);
  for (int a = 0; a < 3; ++a) s.stress[a] = column_mean(f.S, nz, col, bed.middle, 9, 4 * a);  // sigma_aa
  for (int j = 0; j < 3; ++j) s.slice_pressure[j] = column_mean(f.P, nz, col, bed.slices[j]);
  const Selection sel{col.lo, col.hi, bed.layers.layer_edges[1], bed.layers.layer_edges[2]};
  const MeanSpread t = mean_theta_x(f.x, f.q, st.bodies.count, st.bodies.kinematic, sel);
  s.theta_x = t.mean * kDeg;
  s.rods = t.n;
  return s;
}

PositionSample union_of(const PositionSample& a, const PositionSample& b) {
  auto avg = [](Scalar x, Scalar y) {
    if (!std::isfinite(x)) return y;
    if (!std::isfinite(y)) return x;
    return 0.5 * (x + y);
  };
  PositionSample u;
  u.pressure = avg(a.pressure, b.pressure);
  u.phi = avg(a.phi, b.phi);
  for (int k = 0; k < 3; ++k) u.stress[k] = avg(a.stress[k], b.stress[k]);
  for (int j = 0; j < 3; ++j) u.slice_pressure[j] = avg(a.slice_pressure[j], b.slice_pressure[j]);
  u.rods = a.rods + b.rods;
  if (u.rods > 0)
    u.theta_x = ((a.rods ? a.rods * a.theta_x : 0) + (b.rods ? b.rods * b.theta_x : 0)) / Scalar(u.rods);
  return u;
}

namespace {

std::vector<Scalar> pick(const std::vector<Scalar>& v, const std::vector<int64_t>& idx) {
  std::vector<Scalar> r;
  for (int64_t k : idx) r.push_back(v[std::size_t(k)]);
  return r;
}

std::vector<Scalar> minus(const std::vector<Scalar>& a, const std::vector<Scalar>& b) {
  std::vector<Scalar> r(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) r[k] = a[k] - b[k];
  return r;
}

std::vector<Scalar> as_scalar(const std::vector<int64_t>& v) { return {v.begin(), v.end()}; }

// Window estimate of a one-sided series (A), or of a two-sided one (B) with
// the spread between its sides.
Estimate window_of(const std::vector<Scalar>& v, const std::vector<int64_t>& w) {
  return time_average(pick(v, w));
}
Estimate window_of(const std::vector<Scalar>& v, const std::vector<Scalar>& minus_side,
                   const std::vector<Scalar>& plus_side, const std::vector<int64_t>& w) {
  return with_space(time_average(pick(v, w)), mirror_spread(pick(minus_side, w), pick(plus_side, w)));
}

PositionWindow position_window(const PositionSeries& s, const PositionSeries* m, const PositionSeries* pl,
                               const std::vector<int64_t>& w) {
  auto est = [&](const std::vector<Scalar>& v, auto get) {
    return m ? window_of(v, get(*m), get(*pl), w) : window_of(v, w);
  };
  PositionWindow r;
  r.pressure = est(s.pressure, [](const PositionSeries& x) { return x.pressure; });
  r.phi = est(s.phi, [](const PositionSeries& x) { return x.phi; });
  r.theta_x = est(s.theta_x, [](const PositionSeries& x) { return x.theta_x; });
  r.rods = window_of(as_scalar(s.rods), w);
  for (int a = 0; a < 3; ++a)
    r.stress[a] = est(s.stress_component(a), [a](const PositionSeries& x) { return x.stress_component(a); });
  for (int j = 0; j < 3; ++j)
    r.slice_pressure[j] =
        est(s.slice_pressure[j], [j](const PositionSeries& x) { return x.slice_pressure[j]; });
  return r;
}

// Layers, slices and the columns of A and B (B at -+position_b).
void set_geometry(const std::string& fields_path, const SceneConfig& cfg, Profiles& p) {
  const Scalar H = p.bed_height[0];  // the filling height: bed height of the filled state
  if (!(std::isfinite(H) && H > 0))
    throw Error(fields_path + ": /snapshots/bed_height: snapshot 0 has no bed height");
  p.bed = bed_geometry(H, p.z_edges);
  if (p.bed.middle.count == 0) throw Error(fields_path + ": /grid: the middle layer lies outside the grid");
  try {
    p.col_A = make_column(p.y_edges, cfg.position_a, cfg.column_width);
    p.col_Bm = make_column(p.y_edges, -cfg.position_b, cfg.column_width);
    p.col_Bp = make_column(p.y_edges, cfg.position_b, cfg.column_width);
    const Scalar wc = 0.5 * (cfg.wide_b_inner + cfg.wide_b_outer), ww = cfg.wide_b_outer - cfg.wide_b_inner;
    p.col_Wm = make_column(p.y_edges, -wc, ww);
    p.col_Wp = make_column(p.y_edges, wc, ww);
  } catch (const Error& e) {
    throw Error(fields_path +
                ": positions A, B, wide B (profiles.position_a/_b, column_width, wide_b): " + e.what());
  }
}

// Per-y window estimates of middle-layer profiles, with the spread between
// the mirror positions -y and y where the grid is symmetric.
std::vector<Estimate> profile_estimates(const std::vector<std::vector<Scalar>>& rows,
                                        const std::vector<Scalar>& y) {
  const std::size_t ny = y.size();
  std::vector<std::vector<Scalar>> col(ny);
  for (const auto& r : rows)
    for (std::size_t i = 0; i < ny; ++i) col[i].push_back(r[i]);
  std::vector<Estimate> out(ny);
  const Scalar tol = 1e-9 * std::max(std::abs(y.front()), std::abs(y.back()));
  for (std::size_t i = 0; i < ny; ++i) {
    const std::size_t m = ny - 1 - i;
    const bool mirrored = std::abs(y[m] + y[i]) <= tol;
    out[i] = with_space(time_average(col[i]), mirrored ? mirror_spread(col[i], col[m]) : kProfilesNaN);
  }
  return out;
}

std::vector<Estimate> scaled(std::vector<Estimate> v, Scalar f) {
  for (Estimate& e : v) {
    e.mean *= f;
    e.se *= f;
    e.se_time *= f;
    e.se_space *= f;
  }
  return v;
}

// The window's a/b - 1 with the error of its linearised series
// a_k / b - a b_k / b^2 (bars: window means), which keeps the covariance of
// a and b; the mirror term from the ratios to either side of b.
Estimate ratio_window(const std::vector<Scalar>& a, const std::vector<Scalar>& b,
                      const std::vector<Scalar>& bm, const std::vector<Scalar>& bp,
                      const std::vector<int64_t>& w) {
  const Scalar ma = time_average(pick(a, w)).mean, mb = time_average(pick(b, w)).mean;
  std::vector<Scalar> u(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) u[k] = a[k] / mb - ma * b[k] / (mb * mb);
  Estimate e = time_average(pick(u, w));
  e.mean = ma / mb - 1;
  const Scalar rm = ma / time_average(pick(bm, w)).mean, rp = ma / time_average(pick(bp, w)).mean;
  return with_space(e, 0.5 * std::abs(rm - rp));
}

// K = (sigma_xx + sigma_yy) / (2 sigma_zz) per snapshot.
std::vector<Scalar> lateral_ratio(const PositionSeries& s) {
  std::vector<Scalar> k;
  for (const Vec3& v : s.stress) k.push_back((v[0] + v[1]) / (2 * v[2]));
  return k;
}

// Window statistics of the paired series of one run (Profiles' comment).
void paired_statistics(Profiles& p) {
  const std::vector<int64_t>& w = p.window;
  p.p_excess_mid = window_of(minus(p.A.pressure, p.B.pressure), p.Bm.pressure, p.Bp.pressure, w);
  p.p_ratio_excess = ratio_window(p.A.pressure, p.B.pressure, p.Bm.pressure, p.Bp.pressure, w);
  const std::vector<Scalar> kA = lateral_ratio(p.A), kB = lateral_ratio(p.B), kBm = lateral_ratio(p.Bm),
                            kBp = lateral_ratio(p.Bp);
  p.k_A = window_of(kA, w);
  p.k_B = window_of(kB, kBm, kBp, w);
  p.k_A_minus_B = window_of(minus(kA, kB), kBm, kBp, w);
  p.p_excess_mid_start = window_of(minus(p.A.pressure, p.B.pressure), p.Bm.pressure, p.Bp.pressure, {0});
  p.k_A_minus_B_start = window_of(minus(kA, kB), kBm, kBp, {0});
  p.delta_phi_start = window_of(minus(p.A.phi, p.B.phi), p.Bm.phi, p.Bp.phi, {0});
  for (int j = 0; j < 2; ++j) {
    p.slice_drop_A[j] = window_of(minus(p.A.slice_pressure[j], p.A.slice_pressure[j + 1]), w);
    p.slice_drop_B[j] = window_of(minus(p.B.slice_pressure[j], p.B.slice_pressure[j + 1]),
                                  minus(p.Bm.slice_pressure[j], p.Bm.slice_pressure[j + 1]),
                                  minus(p.Bp.slice_pressure[j], p.Bp.slice_pressure[j + 1]), w);
  }
  if (!p.W.pressure.empty()) {  // (absent from profiles files written before it)
    p.p_W = window_of(p.W.pressure, p.Wm.pressure, p.Wp.pressure, w);
    p.p_excess_mid_wide = window_of(minus(p.A.pressure, p.W.pressure), p.Wm.pressure, p.Wp.pressure, w);
    p.p_ratio_excess_wide = ratio_window(p.A.pressure, p.W.pressure, p.Wm.pressure, p.Wp.pressure, w);
    for (int j = 0; j < 3; ++j)
      p.delta_P_wide[j] = window_of(minus(p.A.slice_pressure[j], p.W.slice_pressure[j]),
                                    p.Wm.slice_pressure[j], p.Wp.slice_pressure[j], w);
  }
  // sigma_zz at A in the filled bed (one snapshot: the tiles' spread is
  // its error) and the window's change from it.
  const MeanSpread tiles = tile_spread(p.y_edges, p.sigma_zz_start, p.cfg);
  const Scalar start_sd = tiles.sem * std::sqrt(Scalar(tiles.n));  // NaN without the profile
  if (p.A.stress.empty()) return;                                  // no snapshot: nothing to compare with
  p.sigma_zz_A_start = Estimate{p.A.stress[0][2], start_sd, 0, start_sd, kNaN, tiles.n};
  std::vector<Scalar> zz = p.A.stress_component(2);
  for (Scalar& v : zz) v -= p.A.stress[0][2];
  p.sigma_zz_A_change = window_of(zz, w);
  if (std::isfinite(start_sd)) p.sigma_zz_A_change = with_space(p.sigma_zz_A_change, start_sd);
}

// The end surface at A minus the mean of B's two sides (nearest grid y).
Estimate surface_drop(const Profiles& p) {
  auto at = [&](Scalar y) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < p.y_centres.size(); ++i)
      if (std::abs(p.y_centres[i] - y) < std::abs(p.y_centres[best] - y)) best = i;
    return p.surface_end[best];
  };
  const Estimate a = at(p.cfg.position_a), bm = at(-p.cfg.position_b), bp = at(p.cfg.position_b);
  Estimate e;
  e.n = a.n;
  e.mean = a.mean - 0.5 * (bm.mean + bp.mean);
  // The time terms of the three (their per-y mirror terms would count B's
  // two sides twice); B's side difference once, as the space term.
  e.se_time = std::sqrt(a.se_time * a.se_time + 0.25 * (bm.se_time * bm.se_time + bp.se_time * bp.se_time));
  return with_space(e, 0.5 * std::abs(bm.mean - bp.mean));
}

// Window statistics of the time series: A, B, their differences.
void window_statistics(Profiles& p) {
  const std::vector<int64_t>& w = p.window;
  p.wA = position_window(p.A, nullptr, nullptr, w);
  p.wB = position_window(p.B, &p.Bm, &p.Bp, w);
  for (int j = 0; j < 3; ++j) {
    p.delta_P[j] = window_of(minus(p.A.slice_pressure[j], p.B.slice_pressure[j]), p.Bm.slice_pressure[j],
                             p.Bp.slice_pressure[j], w);
    p.delta_P_start[j] = window_of(minus(p.A.slice_pressure[j], p.B.slice_pressure[j]),
                                   p.Bm.slice_pressure[j], p.Bp.slice_pressure[j], {0});
  }
  p.delta_phi = window_of(minus(p.A.phi, p.B.phi), p.Bm.phi, p.Bp.phi, w);
  p.sigma_yy_minus_xx_A = window_of(minus(p.A.stress_component(1), p.A.stress_component(0)), w);
  p.sigma_zz_minus_xx_A = window_of(minus(p.A.stress_component(2), p.A.stress_component(0)), w);
  p.band_width_w = window_of(p.band_width, w);
  std::vector<Scalar> change(p.B.theta_x.size());
  for (std::size_t k = 0; k < change.size(); ++k) change[k] = p.B.theta_x[k] - p.B.theta_x[0];
  std::vector<Scalar> cm(change.size()), cp(change.size());
  for (std::size_t k = 0; k < change.size(); ++k) {
    cm[k] = p.Bm.theta_x[k] - p.Bm.theta_x[0];
    cp[k] = p.Bp.theta_x[k] - p.Bp.theta_x[0];
  }
  p.theta_x_B_change = window_of(change, cm, cp, w);
  p.bed_height_window = mean_spread(pick(p.bed_height, w));
}

// The per-step series, then the A/B series of the snapshots.
SteadyState detect_steady(const Series& se, const Profiles& p, bool rods) {
  SteadyState s = steady_state_of(se);
  s.add("pressure_A", p.time, p.A.pressure);
  s.add("pressure_B", p.time, p.B.pressure);
  add_differences(s, p.time, p.A.pressure, p.B.pressure, p.A.slice_pressure, p.B.slice_pressure);
  s.add("band_width", p.time, p.band_width);  // the band forms over ~280 d_p (paper)
  if (rods) {
    s.add("theta_x_A", p.time, p.A.theta_x);
    s.add("theta_x_B", p.time, p.B.theta_x);
  }
  return s;
}

struct WindowRows {
  std::vector<std::vector<Scalar>> pressure, phi, surface, field_p, field_phi;
};

// Every snapshot: the positions' samples, the y profiles and the fields of
// the window.
void scan_snapshots(const ProfilesData& d, Profiles& p, WindowRows& rows) {
  const int ny = int(p.y_centres.size()), nz = int(p.z_centres.size());
  const State& st = d.initial;
  for (std::size_t k = 0; k < p.time.size(); ++k) {
    const FieldsSnapshot f = d.frame(k);
    const PositionSample a = sample_position(f.view(), nz, p.col_A, p.bed, st),
                         bm = sample_position(f.view(), nz, p.col_Bm, p.bed, st),
                         bp = sample_position(f.view(), nz, p.col_Bp, p.bed, st);
    p.A.push(a);
    p.Bm.push(bm);
    p.Bp.push(bp);
    p.B.push(union_of(bm, bp));
    const PositionSample wm = sample_position(f.view(), nz, p.col_Wm, p.bed, st),
                         wp = sample_position(f.view(), nz, p.col_Wp, p.bed, st);
    p.Wm.push(wm);
    p.Wp.push(wp);
    p.W.push(union_of(wm, wp));
    const std::vector<Scalar> prof_p = layer_profile(f.P, ny, nz, p.bed.middle);
    const std::vector<Scalar> prof_phi = layer_profile(f.phi, ny, nz, p.bed.middle);
    const std::vector<Scalar> h = surface_profile(p.z_centres, ny, f.phi);
    if (k == 0) {
      p.pressure_start = prof_p;
      p.phi_start = prof_phi;
      p.surface_start = h;
      p.sigma_zz_start = layer_profile(f.S, ny, nz, p.bed.middle, 9, 8);
      p.field_pressure_start = f.P;
    }
    if (std::find(p.window.begin(), p.window.end(), int64_t(k)) == p.window.end()) continue;
    rows.pressure.push_back(prof_p);
    rows.phi.push_back(prof_phi);
    rows.surface.push_back(h);
    rows.field_p.push_back(f.P);
    rows.field_phi.push_back(f.phi);
  }
}

// Per-cell window mean and population std of a field.
void field_stats(const std::vector<std::vector<Scalar>>& rows, std::vector<Scalar>& mean,
                 std::vector<Scalar>* std_out) {
  ElementwiseStats st;
  for (const std::vector<Scalar>& r : rows) st.add(r);
  mean = st.mean();
  if (std_out) *std_out = st.stddev();
}

// v_x / V0 of the window-mean field at the rows of the three slice centres.
void velocity_profiles(const ProfilesData& d, Profiles& p) {
  const std::size_t ny = p.y_centres.size(), nz = p.z_centres.size();
  p.velocity_x.clear();
  for (int j = 0; j < 3; ++j) {
    const RowRange r =
        rows_between(p.z_edges, p.bed.layers.slice_centre(j), p.bed.layers.slice_centre(j) + 1e-12);
    p.velocity_rows[j] = r.first;
    for (std::size_t iy = 0; iy < ny; ++iy)
      p.velocity_x.push_back(d.velocity[(iy * nz + std::size_t(r.first)) * 3] / p.cfg.shear_speed);
  }
}

// The band fit of the window average and its statistics over the middle
// layer's rows that fit.
void band_statistics(const ProfilesData& d, Profiles& p) {
  p.band_y_c = d.band_y_c;
  p.band_w = d.band_w;
  p.band_status = d.band_status;
  std::vector<Scalar> mid_w, mid_yc;
  for (int iz = p.bed.middle.first; iz < p.bed.middle.first + p.bed.middle.count; ++iz)
    if (iz < int(p.band_status.size()) && p.band_status[iz] == 0) {
      mid_w.push_back(p.band_w[iz]);
      mid_yc.push_back(p.band_y_c[iz]);
    }
  p.band_mean_width = mean_spread(mid_w);
  p.band_mean_y_c = mean_spread(mid_yc);
}

// Laguerre-cell packing fraction at snapshot 0 and evenly spaced window
// snapshots, at A and B (both sides).
void laguerre_packing(const ProfilesData& d, const ProfilesOptions& opt, Profiles& p) {
  p.z_top = p.bed.layers.H + 2 * p.cfg.mean_diameter;
  p.have_voronoi = opt.cell_volumes != nullptr && opt.voronoi_snapshots > 0;
  if (!opt.cell_volumes)
    p.voronoi_reason = "built without CGAL";
  else if (!p.have_voronoi)
    p.voronoi_reason = "--voronoi-snapshots 0";
  if (!p.have_voronoi) return;
  const std::vector<int64_t>& win = p.window;
  std::vector<int64_t> picked{0};
  const int w = int(win.size()), m = std::min(opt.voronoi_snapshots, w);
  for (int i = 0; i < m; ++i) {
    const int64_t k = win[m == 1 ? w - 1 : std::size_t(std::llround(double(i) * (w - 1) / (m - 1)))];
    if (k != picked.back()) picked.push_back(k);
  }
  State st = d.initial;
  const Scalar z0 = p.bed.layers.layer_edges[1], z1 = p.bed.layers.layer_edges[2];
  std::vector<Scalar> a_win, b_win;
  for (int64_t k : picked) {
    FieldsSnapshot f = d.frame(std::size_t(k));
    st.bodies.x = std::move(f.x);
    st.bodies.q = std::move(f.q);
    update_sphere_positions(st);
    const VoronoiInput vin = voronoi_input(st, p.z_top);
    const std::vector<Scalar> pf = body_packing_fractions(
        st, vin, opt.cell_volumes(vin.centres, vin.radii, vin.lo, vin.hi, vin.periodic));
    auto at = [&](const Column& c) {
      return mean_over_bodies(pf, st.bodies.x, st.bodies.kinematic, {c.lo, c.hi, z0, z1});
    };
    const MeanSpread a = at(p.col_A), bm = at(p.col_Bm), bp = at(p.col_Bp);
    const int64_t nb = bm.n + bp.n;
    const Scalar b =
        nb ? ((bm.n ? bm.n * bm.mean : 0) + (bp.n ? bp.n * bp.mean : 0)) / Scalar(nb) : kProfilesNaN;
    p.voronoi_snapshots.push_back(k);
    p.voronoi_phi_A.push_back(a.mean);
    p.voronoi_phi_B.push_back(b);
    p.voronoi_bodies_A.push_back(a.n);
    p.voronoi_bodies_B.push_back(nb);
    if (p.time[k] >= p.cfg.window_begin && p.time[k] <= p.cfg.window_end) {
      a_win.push_back(a.mean);
      b_win.push_back(b);
    }
  }
  p.voronoi_window_phi_A = mean_spread(a_win);
  p.voronoi_window_phi_B = mean_spread(b_win);
}

}  // namespace

void add_differences(SteadyState& s, const std::vector<Scalar>& t, const std::vector<Scalar>& a,
                     const std::vector<Scalar>& b, const std::array<std::vector<Scalar>, 3>& slice_a,
                     const std::array<std::vector<Scalar>, 3>& slice_b) {
  s.add("pressure_excess", t, minus(a, b));
  for (int j = 0; j < 3; ++j) s.add("delta_p_" + std::to_string(j + 1), t, minus(slice_a[j], slice_b[j]));
}

void window_estimates(Profiles& p) {
  window_statistics(p);
  paired_statistics(p);
  p.surface_drop_A = surface_drop(p);
}

namespace {

// The sizes compute_profiles relies on (read_profiles_data checks the files
// the same way).
void check_data(const ProfilesData& d) {
  const std::size_t ny = d.y_centres.size(), nz = d.z_centres.size(), n = d.time.size();
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw Error(d.fields_path + ": " + what);
  };
  need(ny > 0 && nz > 0 && d.y_edges.size() == ny + 1 && d.z_edges.size() == nz + 1,
       "grid edges and centres disagree in length");
  need(n > 0 && d.bed_height.size() == n && d.band_width.size() == n,
       "time, bed height and band width differ in length");
  need(d.band_y_c.size() == nz && d.band_w.size() == nz && d.band_status.size() == nz,
       "the band fit does not have one row per grid row");
  need(d.velocity.size() == 3 * ny * nz, "the velocity field does not match the grid");
  need(bool(d.frame), "no snapshot reader");
}

}  // namespace

Profiles compute_profiles(const ProfilesData& d, const SceneConfig& cfg, const ProfilesOptions& opt) {
  check_data(d);
  Profiles p;
  p.cfg = cfg;
  p.fields_path = d.fields_path;
  p.snapshots_path = d.snapshots_path;
  p.y_edges = d.y_edges;
  p.z_edges = d.z_edges;
  p.y_centres = d.y_centres;
  p.z_centres = d.z_centres;
  p.time = d.time;
  p.bed_height = d.bed_height;
  p.band_width = d.band_width;
  p.window = window_snapshots(p.time, cfg, d.fields_path);
  set_geometry(d.fields_path, cfg, p);
  WindowRows rows;
  scan_snapshots(d, p, rows);
  p.P0 = p.B.pressure[0];  // middle-layer pressure at B at t = 0
  p.pressure_end = profile_estimates(rows.pressure, p.y_centres);
  p.pressure_ratio_end = scaled(p.pressure_end, 1 / p.P0);
  p.phi_end = profile_estimates(rows.phi, p.y_centres);
  p.surface_end = profile_estimates(rows.surface, p.y_centres);
  field_stats(rows.field_p, p.field_pressure, &p.field_pressure_std);
  field_stats(rows.field_phi, p.field_phi, nullptr);
  window_estimates(p);
  band_statistics(d, p);
  velocity_profiles(d, p);
  p.series = d.series;
  for (std::size_t b = 0; b < d.initial.num_bodies(); ++b)
    p.particles += d.initial.bodies.kinematic[b] ? 0 : 1;
  p.steady = detect_steady(p.series, p, cfg.particle().elongated());
  laguerre_packing(d, opt, p);
  return p;
}

}  // namespace lsc
