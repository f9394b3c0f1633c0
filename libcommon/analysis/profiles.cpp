#include "libcommon/analysis/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/io/schema.hpp"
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

Vec3 rod_axis(const Quat& q) { return q * Vec3::UnitZ(); }

Scalar theta_x(const Quat& q) {
  const Vec3 p = rod_axis(q).normalized();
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

// One snapshot's fields with its bodies.
struct Frame {
  std::vector<Scalar> P, phi, S;
  std::vector<Vec3> x;
  std::vector<Quat> q;
  FieldsFrame view() const { return {P, phi, S, x, q}; }
};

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

// Grid and snapshot times of fields.h5, checked against each other and
// against the snapshot series.
void read_grid(const ProfilesInput& in, Profiles& p) {
  const h5::Group& ff = in.fields;
  p.y_edges = ff.read_f64("grid/y_edges");
  p.z_edges = ff.read_f64("grid/z_edges");
  p.y_centres = ff.read_f64("grid/y_centres");
  p.z_centres = ff.read_f64("grid/z_centres");
  const std::size_t ny = p.y_centres.size(), nz = p.z_centres.size();
  if (ny < 1 || nz < 1 || p.y_edges.size() != ny + 1 || p.z_edges.size() != nz + 1)
    throw Error(in.fields_path + ": /grid: edges and centres disagree in length");
  p.time = ff.read_f64("snapshots/time");
  p.bed_height = ff.read_f64("snapshots/bed_height");
  const std::size_t n = p.time.size();
  if (n == 0) throw Error(in.fields_path + ": /snapshots/time: no snapshots");
  if (p.bed_height.size() != n)
    throw Error(in.fields_path + ": /snapshots/bed_height: length differs from time");
  for (const char* d : {"snapshots/phi", "snapshots/pressure", "snapshots/stress"}) {
    const auto sh = ff.shape(d);
    if (sh.size() < 3 || sh[0] != n || sh[1] != hsize_t(ny) || sh[2] != hsize_t(nz))
      throw Error(ff.where(d) + ": shape does not match the grid and snapshot count");
  }
  p.band_width.assign(n, kProfilesNaN);
  if (ff.exists("snapshots/band/mean_width")) p.band_width = ff.read_f64("snapshots/band/mean_width");
  if (p.band_width.size() != n)
    throw Error(ff.where("snapshots/band/mean_width") + ": length differs from time");
}

void check_series(const SnapshotReader& reader, const ProfilesInput& in, const Profiles& p) {
  const std::size_t n = p.time.size();
  if (reader.size() != n)
    throw Error(in.snapshots_path + ": " + std::to_string(reader.size()) + " snapshots, but " +
                in.fields_path + " has " + std::to_string(n) + " (not the series coarse-grained)");
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(reader.times()[k] - p.time[k]) > 1e-9 * std::max(1.0, std::abs(p.time[k])))
      throw Error(in.snapshots_path + ": snapshot " + std::to_string(k) + " time differs from " +
                  in.fields_path + " (not the series coarse-grained)");
}

// Layers, slices and the columns of A and B (B at -+position_b).
void set_geometry(const ProfilesInput& in, const SceneConfig& cfg, Profiles& p) {
  const Scalar H = p.bed_height[0];  // the filling height: bed height of the filled state
  if (!(std::isfinite(H) && H > 0))
    throw Error(in.fields_path + ": /snapshots/bed_height: snapshot 0 has no bed height");
  p.bed = bed_geometry(H, p.z_edges);
  if (p.bed.middle.count == 0)
    throw Error(in.fields_path + ": /grid: the middle layer lies outside the grid");
  try {
    p.col_A = make_column(p.y_edges, cfg.position_a, cfg.column_width);
    p.col_Bm = make_column(p.y_edges, -cfg.position_b, cfg.column_width);
    p.col_Bp = make_column(p.y_edges, cfg.position_b, cfg.column_width);
  } catch (const Error& e) {
    throw Error(in.fields_path + ": positions A, B (profiles.position_a/_b, column_width): " + e.what());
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
void scan_snapshots(const ProfilesInput& in, const SnapshotReader& reader, Profiles& p, WindowRows& rows) {
  const int ny = int(p.y_centres.size()), nz = int(p.z_centres.size());
  const std::size_t nc = std::size_t(ny) * std::size_t(nz);
  const State st = reader.initial();
  for (std::size_t k = 0; k < p.time.size(); ++k) {
    Frame f{in.fields.read_row_f64("snapshots/pressure", k), in.fields.read_row_f64("snapshots/phi", k),
            in.fields.read_row_f64("snapshots/stress", k), reader.positions(k), reader.orientations(k)};
    if (f.P.size() != nc || f.phi.size() != nc || f.S.size() != 9 * nc)
      throw Error(in.fields_path + ": /snapshots: snapshot " + std::to_string(k) + " has the wrong size");
    const PositionSample a = sample_position(f.view(), nz, p.col_A, p.bed, st),
                         bm = sample_position(f.view(), nz, p.col_Bm, p.bed, st),
                         bp = sample_position(f.view(), nz, p.col_Bp, p.bed, st);
    p.A.push(a);
    p.Bm.push(bm);
    p.Bp.push(bp);
    p.B.push(union_of(bm, bp));
    const std::vector<Scalar> prof_p = layer_profile(f.P, ny, nz, p.bed.middle);
    const std::vector<Scalar> prof_phi = layer_profile(f.phi, ny, nz, p.bed.middle);
    const std::vector<Scalar> h = surface_profile(p.z_centres, ny, f.phi);
    if (k == 0) {
      p.pressure_start = prof_p;
      p.phi_start = prof_phi;
      p.surface_start = h;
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
void read_velocity(const h5::Group& ff, Profiles& p) {
  const std::size_t ny = p.y_centres.size(), nz = p.z_centres.size();
  const auto shape = ff.shape("average/v");
  if (shape != std::vector<hsize_t>{hsize_t(ny), hsize_t(nz), 3})
    throw Error(ff.where("average/v") + ": shape does not match the grid");
  std::vector<std::vector<Scalar>> v(ny);  // v[iy][iz * 3 + a]
  for (std::size_t iy = 0; iy < ny; ++iy) v[iy] = ff.read_row_f64("average/v", iy);
  p.velocity_x.clear();
  for (int j = 0; j < 3; ++j) {
    const RowRange r =
        rows_between(p.z_edges, p.bed.layers.slice_centre(j), p.bed.layers.slice_centre(j) + 1e-12);
    p.velocity_rows[j] = r.first;
    for (std::size_t iy = 0; iy < ny; ++iy)
      p.velocity_x.push_back(v[iy][std::size_t(r.first) * 3] / p.cfg.shear_speed);
  }
}

void read_band(const h5::Group& ff, Profiles& p) {
  const h5::Group fband = ff.open_group("average/band");
  p.band_y_c = fband.read_f64("y_c");
  p.band_w = fband.read_f64("width");
  p.band_status = fband.read_i32("status");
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
void laguerre_packing(const SnapshotReader& reader, const ProfilesOptions& opt, Profiles& p) {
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
  State st = reader.initial();
  const Scalar z0 = p.bed.layers.layer_edges[1], z1 = p.bed.layers.layer_edges[2];
  std::vector<Scalar> a_win, b_win;
  for (int64_t k : picked) {
    st.bodies.x = reader.positions(k);
    st.bodies.q = reader.orientations(k);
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

Profiles compute_profiles(const ProfilesInput& in, const SceneConfig& cfg, const ProfilesOptions& opt) {
  Profiles p;
  p.cfg = cfg;
  p.fields_path = in.fields_path;
  p.snapshots_path = in.snapshots_path;
  read_grid(in, p);
  const SnapshotReader reader(in.snapshots);
  check_series(reader, in, p);
  p.window = window_snapshots(p.time, cfg, in.fields_path);
  set_geometry(in, cfg, p);
  WindowRows rows;
  scan_snapshots(in, reader, p, rows);
  p.P0 = p.B.pressure[0];  // middle-layer pressure at B at t = 0
  p.pressure_end = profile_estimates(rows.pressure, p.y_centres);
  p.pressure_ratio_end = scaled(p.pressure_end, 1 / p.P0);
  p.phi_end = profile_estimates(rows.phi, p.y_centres);
  p.surface_end = profile_estimates(rows.surface, p.y_centres);
  field_stats(rows.field_p, p.field_pressure, &p.field_pressure_std);
  field_stats(rows.field_phi, p.field_phi, nullptr);
  window_statistics(p);
  read_band(in.fields, p);
  read_velocity(in.fields, p);
  p.series = reader.series();
  const State& st0 = reader.initial();
  for (std::size_t b = 0; b < st0.num_bodies(); ++b) p.particles += st0.bodies.kinematic[b] ? 0 : 1;
  p.steady = detect_steady(p.series, p, cfg.aspect_ratio > 1);
  laguerre_packing(reader, opt, p);
  return p;
}

namespace {

constexpr const char* kEstimateColumns = "mean, se, se_time, se_space, tau_int, n";

// Estimates as a (k, 6) dataset (or (6,) for one), columns kEstimateColumns.
void write_estimates(const h5::Group& g, const std::string& name, const std::vector<Estimate>& es,
                     const std::string& units, bool single = false) {
  std::vector<Scalar> v;
  for (const Estimate& e : es)
    v.insert(v.end(), {e.mean, e.se, e.se_time, e.se_space, e.tau_int, Scalar(e.n)});
  if (single)
    g.write(name, v, {6}, units);
  else
    g.write(name, v, {hsize_t(es.size()), 6}, units);
  g.set_attr("estimate_columns", kEstimateColumns);  // of every (.., 6) dataset in g
}
void write_estimate(const h5::Group& g, const std::string& name, const Estimate& e,
                    const std::string& units) {
  write_estimates(g, name, {e}, units, true);
}
std::vector<Estimate> list(const std::array<Estimate, 3>& a) { return {a.begin(), a.end()}; }

void write_geometry(const h5::Group& f, const Profiles& p) {
  const h5::Group grid = f.create_group("grid");
  grid.write("y_edges", p.y_edges, "m");
  grid.write("z_edges", p.z_edges, "m");
  grid.write("y_centres", p.y_centres, "m");
  grid.write("z_centres", p.z_centres, "m");
  const Layers& L = p.bed.layers;
  const h5::Group lay = f.create_group("layers");
  lay.set_attr("bed_height", L.H, "m");
  lay.set_attr("bed_height_window", p.bed_height_window.mean, "m");
  lay.set_attr("bed_height_window_std", p.bed_height_window.std, "m");
  lay.write("layer_edges", std::vector<Scalar>(L.layer_edges.begin(), L.layer_edges.end()), "m");
  lay.write("slice_edges", std::vector<Scalar>(L.slice_edges.begin(), L.slice_edges.end()), "m");
  lay.write("slice_z", {L.slice_centre(0), L.slice_centre(1), L.slice_centre(2)}, "m");
  lay.write("slice_row_first",
            std::vector<int32_t>{p.bed.slices[0].first, p.bed.slices[1].first, p.bed.slices[2].first});
  lay.write("slice_row_count",
            std::vector<int32_t>{p.bed.slices[0].count, p.bed.slices[1].count, p.bed.slices[2].count});
  lay.set_attr("middle_row_first", int64_t(p.bed.middle.first));
  lay.set_attr("middle_row_count", int64_t(p.bed.middle.count));
  const h5::Group pos = f.create_group("positions");
  pos.set_attr("y_A", p.cfg.position_a, "m");
  pos.set_attr("y_B", p.cfg.position_b, "m");
  pos.set_attr("column_width", p.cfg.column_width, "m");
  pos.set_attr("y_lo_A", p.col_A.lo, "m");
  pos.set_attr("y_hi_A", p.col_A.hi, "m");
  pos.set_attr("y_lo_B", p.col_Bp.lo, "m");  // and its mirror -y_hi_B .. -y_lo_B
  pos.set_attr("y_hi_B", p.col_Bp.hi, "m");
  const h5::Group wg = f.create_group("window");
  wg.set_attr("begin", p.cfg.window_begin, "s");
  wg.set_attr("end", p.cfg.window_end, "s");
  wg.set_attr("count", int64_t(p.window.size()));
  wg.write("snapshots", p.window);
  wg.write("time", pick(p.time, p.window), "s");
}

void write_position_series(const h5::Group& ts, const std::string& q, const PositionSeries& s) {
  ts.write("pressure_" + q, s.pressure, "Pa");
  ts.write("phi_" + q, s.phi, "1");
  ts.write("stress_" + q, s.stress, "Pa");
  ts.write("theta_x_" + q, s.theta_x, "deg");
  ts.write("theta_x_count_" + q, s.rods);
  std::vector<Scalar> sl;
  for (std::size_t k = 0; k < s.pressure.size(); ++k)
    for (int j = 0; j < 3; ++j) sl.push_back(s.slice_pressure[j][k]);
  ts.write("slice_pressure_" + q, sl, {hsize_t(s.pressure.size()), 3}, "Pa");
}

void write_window(const h5::Group& f, const Profiles& p) {
  const h5::Group wa = f.create_group("window_average");
  for (const auto& [q, w] : {std::pair<std::string, const PositionWindow*>{"A", &p.wA}, {"B", &p.wB}}) {
    write_estimate(wa, "pressure_" + q, w->pressure, "Pa");
    write_estimate(wa, "phi_" + q, w->phi, "1");
    write_estimate(wa, "theta_x_" + q, w->theta_x, "deg");
    write_estimate(wa, "theta_x_count_" + q, w->rods, "1");
    write_estimates(wa, "stress_" + q, list(w->stress), "Pa");
  }
  write_estimate(wa, "delta_phi", p.delta_phi, "1");
  write_estimate(wa, "sigma_yy_minus_xx_A", p.sigma_yy_minus_xx_A, "Pa");
  write_estimate(wa, "sigma_zz_minus_xx_A", p.sigma_zz_minus_xx_A, "Pa");
  write_estimate(wa, "theta_x_B_change", p.theta_x_B_change, "deg");
  write_estimate(wa, "band_width", p.band_width_w, "m");
  const h5::Group sl = f.create_group("slices");
  sl.write("z", {p.bed.layers.slice_centre(0), p.bed.layers.slice_centre(1), p.bed.layers.slice_centre(2)},
           "m");
  write_estimates(sl, "pressure_A", list(p.wA.slice_pressure), "Pa");
  write_estimates(sl, "pressure_B", list(p.wB.slice_pressure), "Pa");
  write_estimates(sl, "delta_P", list(p.delta_P), "Pa");
  write_estimates(sl, "delta_P_start", list(p.delta_P_start), "Pa");
  const h5::Group st = f.create_group("steady");
  st.set_attr("steady_from", p.steady.steady_from, "s");
  st.set_attr("steady_from_strain", p.steady.steady_from * p.cfg.shear_speed / p.cfg.wall_diameter, "d_p");
  st.set_attr("window_before_steady", int64_t(!(p.steady.steady_from <= p.cfg.window_begin) ? 1 : 0));
  for (std::size_t k = 0; k < p.steady.names.size(); ++k)
    st.set_attr(p.steady.names[k], p.steady.from[k], "s");
}

void write_y_profiles(const h5::Group& f, const Profiles& p) {
  const h5::Group yp = f.create_group("profiles_y");
  yp.write("y", p.y_centres, "m");
  yp.set_attr("P0", p.P0, "Pa");
  std::vector<Scalar> ratio_start = p.pressure_start;
  for (Scalar& v : ratio_start) v /= p.P0;
  const std::tuple<const char*, const std::vector<Scalar>*, const std::vector<Estimate>*, const char*>
      rows[] = {{"pressure", &p.pressure_start, &p.pressure_end, "Pa"},
                {"pressure_ratio", &ratio_start, &p.pressure_ratio_end, "1"},
                {"phi", &p.phi_start, &p.phi_end, "1"},
                {"surface", &p.surface_start, &p.surface_end, "m"}};
  for (const auto& [name, start, end, units] : rows) {
    yp.write(std::string(name) + "_start", *start, units);
    write_estimates(yp, std::string(name) + "_end", *end, units);
  }
}

void write_band_field_voronoi(const h5::Group& f, const Profiles& p) {
  const h5::Group bg = f.create_group("band");
  bg.write("z", p.z_centres, "m");
  bg.write("y_c", p.band_y_c, "m");
  bg.write("width", p.band_w, "m");
  bg.write("status", p.band_status);
  bg.set_attr("mean_width", p.band_mean_width.mean, "m");
  bg.set_attr("mean_width_std", p.band_mean_width.std, "m");
  bg.set_attr("mean_y_c", p.band_mean_y_c.mean, "m");
  bg.set_attr("mean_y_c_std", p.band_mean_y_c.std, "m");
  bg.set_attr("rows", p.band_mean_width.n);
  const h5::Group vel = f.create_group("velocity");
  vel.write("y", p.y_centres, "m");
  vel.write("rows", std::vector<int32_t>(p.velocity_rows.begin(), p.velocity_rows.end()));
  std::vector<Scalar> zr, ycr, wr;
  for (int r : p.velocity_rows) {
    zr.push_back(p.z_centres[std::size_t(r)]);
    ycr.push_back(r < int(p.band_y_c.size()) ? p.band_y_c[std::size_t(r)] : kProfilesNaN);
    wr.push_back(r < int(p.band_w.size()) ? p.band_w[std::size_t(r)] : kProfilesNaN);
  }
  vel.write("z", zr, "m");
  vel.write("y_c", ycr, "m");
  vel.write("width", wr, "m");
  vel.write("vx_over_v0", p.velocity_x, {3, hsize_t(p.y_centres.size())}, "1");
  const h5::Group se = f.create_group("series");
  se.set_attr("particles", p.particles);
  se.write("time", p.series.time, "s");
  se.write("kinetic_energy", p.series.kinetic_energy, "J");
  se.write("contacts", p.series.contacts);
  se.write("mean_overlap", p.series.mean_overlap, "m");
  se.write("wall_shear_force", wall_shear_force(p.series), "N");
  const h5::Group fg = f.create_group("field");
  const std::vector<hsize_t> s2{hsize_t(p.y_centres.size()), hsize_t(p.z_centres.size())};
  fg.write("pressure", p.field_pressure, s2, "Pa");
  fg.write("pressure_std", p.field_pressure_std, s2, "Pa");
  fg.write("pressure_start", p.field_pressure_start, s2, "Pa");
  fg.write("phi", p.field_phi, s2, "1");
  const h5::Group vg = f.create_group("voronoi");
  vg.set_attr("available", int64_t(p.have_voronoi ? 1 : 0));
  if (!p.have_voronoi) {
    vg.set_attr("reason", p.voronoi_reason);
    return;
  }
  vg.set_attr("z_top", p.z_top, "m");
  vg.write("snapshots", p.voronoi_snapshots);
  std::vector<Scalar> tv;
  for (int64_t k : p.voronoi_snapshots) tv.push_back(p.time[k]);
  vg.write("time", tv, "s");
  vg.write("phi_A", p.voronoi_phi_A, "1");
  vg.write("phi_B", p.voronoi_phi_B, "1");
  vg.write("bodies_A", p.voronoi_bodies_A);
  vg.write("bodies_B", p.voronoi_bodies_B);
  for (const auto& [name, m] :
       {std::pair<const char*, const MeanSpread*>{"window_phi_A", &p.voronoi_window_phi_A},
        {"window_phi_B", &p.voronoi_window_phi_B}})
    vg.write(name, std::vector<Scalar>{m->mean, m->std, m->sem}, "1");
}

}  // namespace

void write_profiles(const h5::Group& f, const Profiles& p) {
  f.set_attr("fields_file", p.fields_path);
  f.set_attr("snapshots_file", p.snapshots_path);
  write_geometry(f, p);
  const h5::Group ts = f.create_group("time_series");
  ts.write("time", p.time, "s");
  ts.write("bed_height", p.bed_height, "m");
  ts.write("band_width", p.band_width, "m");
  write_position_series(ts, "A", p.A);
  write_position_series(ts, "B", p.B);
  write_position_series(ts, "B_minus", p.Bm);
  write_position_series(ts, "B_plus", p.Bp);
  write_window(f, p);
  write_y_profiles(f, p);
  write_band_field_voronoi(f, p);
}

namespace {

// JSON text: numbers in full precision, NaN/Inf as null.
std::string json_number(Scalar v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class JsonObject {
 public:
  void number(const std::string& key, Scalar v) { add(key, json_number(v)); }
  void list(const std::string& key, const std::vector<Scalar>& v) {
    std::string s = "[";
    for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + json_number(v[k]);
    add(key, s + "]");
  }
  void estimate(const std::string& key, const Estimate& e) {
    number(key, e.mean);
    number(key + "_se", e.se);
  }
  void estimates(const std::string& key, const std::vector<Estimate>& es) {
    std::vector<Scalar> m, s;
    for (const Estimate& e : es) {
      m.push_back(e.mean);
      s.push_back(e.se);
    }
    list(key, m);
    list(key + "_se", s);
  }
  void text(const std::string& key, const std::string& v) { add(key, "\"" + v + "\""); }
  std::string str() const { return "{\n" + body_ + "\n}\n"; }

 private:
  void add(const std::string& key, const std::string& value) {
    body_ += (body_.empty() ? "" : ",\n") + std::string("  \"") + key + "\": " + value;
  }
  std::string body_;
};

}  // namespace

std::string summary_json(const Profiles& p) {
  const bool rods = p.cfg.aspect_ratio > 1;
  auto rod = [&](const Estimate& e) { return rods ? e : Estimate{}; };
  JsonObject j;
  j.number("aspect_ratio", p.cfg.aspect_ratio);
  j.number("mu", p.cfg.material.friction);
  j.number("seed", Scalar(p.cfg.seed));
  j.number("seeds", 1);
  j.list("window", {p.cfg.window_begin, p.cfg.window_end});
  j.number("snapshots_in_window", Scalar(p.window.size()));
  j.number("steady_from", p.steady.steady_from);
  j.number("steady_from_strain", p.steady.steady_from * p.cfg.shear_speed / p.cfg.wall_diameter);
  j.number("window_before_steady", !(p.steady.steady_from <= p.cfg.window_begin) ? 1 : 0);
  j.number("column_width", p.cfg.column_width);
  j.estimates("delta_p", list(p.delta_P));
  j.estimates("delta_p_start", list(p.delta_P_start));
  j.estimate("p_A", p.wA.pressure);
  j.estimate("p_B", p.wB.pressure);
  j.number("p0", p.P0);
  j.estimate("phi_A", p.wA.phi);
  j.estimate("phi_B", p.wB.phi);
  j.estimate("delta_phi", p.delta_phi);
  j.estimate("theta_x_A_deg", rod(p.wA.theta_x));
  j.estimate("theta_x_B_deg", rod(p.wB.theta_x));
  j.estimate("theta_x_B_change_deg", rod(p.theta_x_B_change));
  j.number("theta_x_A_count", p.wA.rods.mean);
  j.number("theta_x_B_count", p.wB.rods.mean);
  j.estimate("sigma_xx_A", p.wA.stress[0]);
  j.estimate("sigma_yy_A", p.wA.stress[1]);
  j.estimate("sigma_zz_A", p.wA.stress[2]);
  j.estimate("sigma_yy_minus_xx_A", p.sigma_yy_minus_xx_A);
  j.estimate("sigma_zz_minus_xx_A", p.sigma_zz_minus_xx_A);
  j.estimate("band_width", p.band_width_w);
  return j.str();
}

}  // namespace lsc
