#include "libcommon/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "libcommon/coarsegrain.hpp"
#include "libcommon/schema.hpp"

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
  m.std = std::sqrt(ss / Scalar(m.n));  // population (1/n), as fields.h5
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

int column_of(const std::vector<Scalar>& y_edges, Scalar y) {
  const int ny = int(y_edges.size()) - 1;
  if (ny < 1 || !(y >= y_edges.front() && y <= y_edges.back()))
    throw Error("position y = " + std::to_string(y) + " m lies outside the grid [" +
                std::to_string(ny < 1 ? 0.0 : y_edges.front()) + ", " +
                std::to_string(ny < 1 ? 0.0 : y_edges.back()) + "] m");
  for (int i = 0; i < ny; ++i)
    if (y >= y_edges[i] && y < y_edges[i + 1]) return i;
  return ny - 1;  // y on the last edge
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

Scalar column_mean(const std::vector<Scalar>& f, int nz, int iy, RowRange rows, int stride,
                   int comp) {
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

std::vector<Scalar> layer_profile(const std::vector<Scalar>& f, int ny, int nz, RowRange rows,
                                  int stride, int comp) {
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
    if (!s.bodies.kinematic[b] && seen[b] == s.bodies.count[b] && vcell[b] > 0)
      phi[b] = vbody[b] / vcell[b];
  return phi;
}

MeanSpread mean_over_bodies(const std::vector<Scalar>& value, const std::vector<Vec3>& x,
                            const std::vector<uint8_t>& kinematic, const Selection& sel) {
  std::vector<Scalar> v;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (!kinematic[b] && sel.contains(x[b])) v.push_back(value[b]);
  return mean_spread(v);
}

std::vector<Scalar> read_row(const h5::Group& g, const std::string& name, hsize_t k) {
  const std::vector<hsize_t> dims = g.shape(name);
  if (dims.empty() || k >= dims[0])
    throw Error(g.where(name) + ": no row " + std::to_string(k));
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = k;
  count[0] = 1;
  hsize_t m = 1;
  for (std::size_t i = 1; i < dims.size(); ++i) m *= dims[i];
  std::vector<Scalar> out(m);
  const h5::Handle d(H5Dopen2(g.id(), name.c_str(), H5P_DEFAULT));
  if (!d.valid()) throw Error(g.where(name) + ": cannot open dataset");
  const h5::Handle fs(H5Dget_space(d.id()));
  const h5::Handle ms(H5Screate_simple(1, &m, nullptr));
  if (!fs.valid() || !ms.valid() ||
      H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
      H5Dread(d.id(), H5T_NATIVE_DOUBLE, ms.id(), fs.id(), H5P_DEFAULT, out.data()) < 0)
    throw Error(g.where(name) + ": cannot read row " + std::to_string(k));
  return out;
}

namespace {

constexpr Scalar kDeg = 180.0 / kPi;

// mean, std, sem as a (3,) dataset.
void write_spread(const h5::Group& g, const std::string& name, const MeanSpread& m,
                  const std::string& units) {
  g.write(name, std::vector<Scalar>{m.mean, m.std, m.sem}, units);
}

// Per-element window statistics of equally long rows.
struct RowStats {
  std::vector<std::vector<Scalar>> rows;
  void add(const std::vector<Scalar>& r) { rows.push_back(r); }
  RowSpread get() const {
    const std::size_t m = rows.empty() ? 0 : rows[0].size();
    RowSpread r;
    r.mean.assign(m, 0);
    r.std.assign(m, 0);
    r.sem.assign(m, 0);
    std::vector<Scalar> col(rows.size());
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = 0; k < rows.size(); ++k) col[k] = rows[k][i];
      const MeanSpread s = mean_spread(col);
      r.mean[i] = s.mean;
      r.std[i] = s.std;
      r.sem[i] = s.sem;
    }
    return r;
  }
};

std::vector<Scalar> scaled(std::vector<Scalar> v, Scalar f) {
  for (Scalar& x : v) x *= f;
  return v;
}

}  // namespace

Profiles compute_profiles(const ProfilesInput& in, const SceneConfig& cfg,
                          const ProfilesOptions& opt) {
  const h5::Group& ff = in.fields;
  const h5::Group& sf = in.snapshots;
  const std::string& fields_path = in.fields_path;
  const std::string& snaps_path = in.snapshots_path;
  Profiles p;
  p.cfg = cfg;
  p.fields_path = fields_path;
  p.snapshots_path = snaps_path;

  // ---- inputs ----
  p.y_edges = ff.read_f64("grid/y_edges");
  p.z_edges = ff.read_f64("grid/z_edges");
  p.y_centres = ff.read_f64("grid/y_centres");
  p.z_centres = ff.read_f64("grid/z_centres");
  const std::vector<Scalar>&y_edges = p.y_edges, &z_edges = p.z_edges, &yc = p.y_centres,
                          &zc = p.z_centres;
  const int ny = int(yc.size()), nz = int(zc.size());
  if (ny < 1 || nz < 1 || y_edges.size() != yc.size() + 1 || z_edges.size() != zc.size() + 1)
    throw Error(fields_path + ": /grid: edges and centres disagree in length");
  const std::size_t nc = std::size_t(ny) * std::size_t(nz);
  p.time = ff.read_f64("snapshots/time");
  p.bed_height = ff.read_f64("snapshots/bed_height");
  const std::vector<Scalar>&times = p.time, &bed = p.bed_height;
  const std::size_t n = times.size();
  if (n == 0) throw Error(fields_path + ": /snapshots/time: no snapshots");
  if (bed.size() != n) throw Error(fields_path + ": /snapshots/bed_height: length differs from time");
  for (const char* d : {"snapshots/phi", "snapshots/pressure", "snapshots/stress"}) {
    const auto sh = ff.shape(d);
    if (sh.size() < 3 || sh[0] != n || sh[1] != hsize_t(ny) || sh[2] != hsize_t(nz))
      throw Error(ff.where(d) + ": shape does not match the grid and snapshot count");
  }

  const SnapshotReader reader(sf);
  if (reader.size() != n)
    throw Error(snaps_path + ": " + std::to_string(reader.size()) + " snapshots, but " +
                fields_path + " has " + std::to_string(n) + " (not the series coarse-grained)");
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(reader.times()[k] - times[k]) > 1e-9 * std::max(1.0, std::abs(times[k])))
      throw Error(snaps_path + ": snapshot " + std::to_string(k) + " time differs from " +
                  fields_path + " (not the series coarse-grained)");
  State st = reader.initial();
  const h5::Group snaps = sf.open_group("snapshots");

  p.window = window_snapshots(times, cfg, fields_path);
  const std::vector<int64_t>& in_window = p.window;

  // ---- geometry: layers, slices, columns ----
  const Scalar H = bed[0];  // the filling height: bed height of the filled state (snapshot 0)
  if (!(std::isfinite(H) && H > 0))
    throw Error(fields_path + ": /snapshots/bed_height: snapshot 0 has no bed height");
  p.layers = make_layers(H);
  const Layers& L = p.layers;
  p.middle = rows_between(z_edges, L.layer_edges[1], L.layer_edges[2]);
  const RowRange mid = p.middle;
  for (int j = 0; j < 3; ++j)
    p.slices[j] = rows_between(z_edges, L.slice_edges[j], L.slice_edges[j + 1]);
  if (mid.count == 0) throw Error(fields_path + ": /grid: the middle layer lies outside the grid");
  p.column_A = column_of(y_edges, cfg.position_a);
  p.column_B = column_of(y_edges, cfg.position_b);
  const int iA = p.column_A, iB = p.column_B;
  const Selection selA{y_edges[iA], y_edges[iA + 1], L.layer_edges[1], L.layer_edges[2]};
  const Selection selB{y_edges[iB], y_edges[iB + 1], L.layer_edges[1], L.layer_edges[2]};

  // ---- per snapshot ----
  p.pressure_A.resize(n);
  p.pressure_B.resize(n);
  p.phi_A.resize(n);
  p.phi_B.resize(n);
  p.theta_x_A.resize(n);
  p.theta_x_B.resize(n);
  p.rods_A.resize(n);
  p.rods_B.resize(n);
  p.stress_A.resize(n);
  p.stress_B.resize(n);
  std::array<std::vector<Scalar>, 3> slA, slB, dP;
  RowStats py, phiy, surf, field_p, field_phi, ratio;
  for (std::size_t k = 0; k < n; ++k) {
    const std::vector<Scalar> P = read_row(ff, "snapshots/pressure", k);
    const std::vector<Scalar> phi = read_row(ff, "snapshots/phi", k);
    const std::vector<Scalar> S = read_row(ff, "snapshots/stress", k);
    if (P.size() != nc || phi.size() != nc || S.size() != 9 * nc)
      throw Error(fields_path + ": /snapshots: snapshot " + std::to_string(k) + " has the wrong size");
    p.pressure_A[k] = column_mean(P, nz, iA, mid);
    p.pressure_B[k] = column_mean(P, nz, iB, mid);
    p.phi_A[k] = column_mean(phi, nz, iA, mid);
    p.phi_B[k] = column_mean(phi, nz, iB, mid);
    for (int a = 0; a < 3; ++a) {
      p.stress_A[k][a] = column_mean(S, nz, iA, mid, 9, 4 * a);  // diagonal component 3a + a
      p.stress_B[k][a] = column_mean(S, nz, iB, mid, 9, 4 * a);
    }
    // Rod alignment of the bodies whose centre lies in the column and the middle layer.
    const std::vector<Vec3> x = snaps.read_frame_vec3("x", k);
    const std::vector<Quat> q = snaps.read_frame_quat("q", k);
    const MeanSpread ta = mean_theta_x(x, q, st.bodies.count, st.bodies.kinematic, selA);
    const MeanSpread tb = mean_theta_x(x, q, st.bodies.count, st.bodies.kinematic, selB);
    p.theta_x_A[k] = ta.mean * kDeg;
    p.theta_x_B[k] = tb.mean * kDeg;
    p.rods_A[k] = ta.n;
    p.rods_B[k] = tb.n;
    const std::vector<Scalar> prof_p = layer_profile(P, ny, nz, mid);
    const std::vector<Scalar> prof_phi = layer_profile(phi, ny, nz, mid);
    const std::vector<Scalar> h = surface_profile(zc, ny, phi);
    if (k == 0) {
      p.pressure_start = prof_p;
      p.phi_start = prof_phi;
      p.surface_start = h;
      p.field_pressure_start = P;
    }
    if (std::find(in_window.begin(), in_window.end(), int64_t(k)) != in_window.end()) {
      for (int j = 0; j < 3; ++j) {
        slA[j].push_back(column_mean(P, nz, iA, p.slices[j]));
        slB[j].push_back(column_mean(P, nz, iB, p.slices[j]));
        dP[j].push_back(slA[j].back() - slB[j].back());
      }
      py.add(prof_p);
      phiy.add(prof_phi);
      surf.add(h);
      field_p.add(P);
      field_phi.add(phi);
    }
  }
  p.P0 = p.pressure_B[0];  // middle-layer pressure at B at t = 0
  for (const auto& r : py.rows) ratio.add(scaled(r, 1 / p.P0));
  p.pressure_end = py.get();
  p.pressure_ratio_end = ratio.get();
  p.phi_end = phiy.get();
  p.surface_end = surf.get();
  p.field_pressure = field_p.get();
  p.field_phi = field_phi.get();
  for (int j = 0; j < 3; ++j) {
    p.slice_pressure_A[j] = mean_spread(slA[j]);
    p.slice_pressure_B[j] = mean_spread(slB[j]);
    p.slice_delta_P[j] = mean_spread(dP[j]);
  }

  // ---- shear band ----
  const h5::Group fband = ff.open_group("average/band");
  p.band_y_c = fband.read_f64("y_c");
  p.band_w = fband.read_f64("width");
  p.band_status = fband.read_i32("status");
  std::vector<Scalar> mid_w, mid_yc;
  for (int iz = mid.first; iz < mid.first + mid.count; ++iz)
    if (iz < int(p.band_status.size()) && p.band_status[iz] == 0) {
      mid_w.push_back(p.band_w[iz]);
      mid_yc.push_back(p.band_y_c[iz]);
    }
  p.band_mean_width = mean_spread(mid_w);
  p.band_mean_y_c = mean_spread(mid_yc);
  p.band_width.assign(n, kProfilesNaN);
  if (ff.exists("snapshots/band/mean_width")) p.band_width = ff.read_f64("snapshots/band/mean_width");

  // ---- window statistics of the time series ----
  auto win = [&](const std::vector<Scalar>& v) {
    std::vector<Scalar> w;
    for (int64_t k : in_window) w.push_back(v[k]);
    return mean_spread(w);
  };
  auto split = [](const std::vector<Vec3>& s, int a) {
    std::vector<Scalar> r;
    for (const Vec3& v : s) r.push_back(v[a]);
    return r;
  };
  p.bed_height_window = win(bed);
  p.w_pressure_A = win(p.pressure_A);
  p.w_pressure_B = win(p.pressure_B);
  p.w_phi_A = win(p.phi_A);
  p.w_phi_B = win(p.phi_B);
  p.w_theta_x_A = win(p.theta_x_A);
  p.w_theta_x_B = win(p.theta_x_B);
  p.w_band_width = win(p.band_width);
  for (int c = 0; c < 3; ++c) {
    p.w_stress_A[c] = win(split(p.stress_A, c));
    p.w_stress_B[c] = win(split(p.stress_B, c));
  }

  // ---- Laguerre-cell packing fraction ----
  p.z_top = H + 2 * cfg.mean_diameter;
  p.have_voronoi = opt.cell_volumes != nullptr && opt.voronoi_snapshots > 0;
  if (!opt.cell_volumes) p.voronoi_reason = "built without CGAL";
  else if (!p.have_voronoi) p.voronoi_reason = "--voronoi-snapshots 0";
  if (p.have_voronoi) {
    std::vector<int64_t> pick{0};
    const int w = int(in_window.size()), m = std::min(opt.voronoi_snapshots, w);
    for (int i = 0; i < m; ++i) {
      const int64_t k = in_window[m == 1 ? w - 1 : std::size_t(std::llround(double(i) * (w - 1) / (m - 1)))];
      if (k != pick.back()) pick.push_back(k);
    }
    for (int64_t k : pick) {
      st.bodies.x = snaps.read_frame_vec3("x", k);
      st.bodies.q = snaps.read_frame_quat("q", k);
      update_sphere_positions(st);
      const VoronoiInput vin = voronoi_input(st, p.z_top);
      const std::vector<Scalar> cells =
          opt.cell_volumes(vin.centres, vin.radii, vin.lo, vin.hi, vin.periodic);
      const std::vector<Scalar> pf = body_packing_fractions(st, vin, cells);
      const MeanSpread a = mean_over_bodies(pf, st.bodies.x, st.bodies.kinematic, selA);
      const MeanSpread b = mean_over_bodies(pf, st.bodies.x, st.bodies.kinematic, selB);
      p.voronoi_snapshots.push_back(k);
      p.voronoi_phi_A.push_back(a.mean);
      p.voronoi_phi_B.push_back(b.mean);
      p.voronoi_bodies_A.push_back(a.n);
      p.voronoi_bodies_B.push_back(b.n);
    }
    // Window statistics over the Laguerre snapshots in the window (all but snapshot 0
    // unless it lies in the window).
    std::vector<Scalar> a, b;
    for (std::size_t i = 0; i < pick.size(); ++i)
      if (times[pick[i]] >= cfg.window_begin && times[pick[i]] <= cfg.window_end) {
        a.push_back(p.voronoi_phi_A[i]);
        b.push_back(p.voronoi_phi_B[i]);
      }
    p.voronoi_window_phi_A = mean_spread(a);
    p.voronoi_window_phi_B = mean_spread(b);
  }
  return p;
}

void write_profiles(const h5::Group& f, const Profiles& p) {
  const SceneConfig& cfg = p.cfg;
  const Layers& L = p.layers;
  const int iA = p.column_A, iB = p.column_B;
  const std::size_t ny = p.y_centres.size(), nz = p.z_centres.size();
  f.set_attr("fields_file", p.fields_path);
  f.set_attr("snapshots_file", p.snapshots_path);

  const h5::Group grid = f.create_group("grid");
  grid.write("y_edges", p.y_edges, "m");
  grid.write("z_edges", p.z_edges, "m");
  grid.write("y_centres", p.y_centres, "m");
  grid.write("z_centres", p.z_centres, "m");

  const std::vector<Scalar> slice_z{L.slice_centre(0), L.slice_centre(1), L.slice_centre(2)};
  const h5::Group lay = f.create_group("layers");
  lay.set_attr("bed_height", L.H, "m");
  lay.set_attr("bed_height_window", p.bed_height_window.mean, "m");
  lay.set_attr("bed_height_window_std", p.bed_height_window.std, "m");
  lay.write("layer_edges", std::vector<Scalar>(L.layer_edges.begin(), L.layer_edges.end()), "m");
  lay.write("slice_edges", std::vector<Scalar>(L.slice_edges.begin(), L.slice_edges.end()), "m");
  lay.write("slice_z", slice_z, "m");
  lay.write("slice_row_first",
            std::vector<int32_t>{p.slices[0].first, p.slices[1].first, p.slices[2].first});
  lay.write("slice_row_count",
            std::vector<int32_t>{p.slices[0].count, p.slices[1].count, p.slices[2].count});
  lay.set_attr("middle_row_first", int64_t(p.middle.first));
  lay.set_attr("middle_row_count", int64_t(p.middle.count));

  const h5::Group pos = f.create_group("positions");
  pos.set_attr("y_A", cfg.position_a, "m");
  pos.set_attr("y_B", cfg.position_b, "m");
  pos.set_attr("column_A", int64_t(iA));
  pos.set_attr("column_B", int64_t(iB));
  pos.set_attr("y_lo_A", p.y_edges[iA], "m");
  pos.set_attr("y_hi_A", p.y_edges[iA + 1], "m");
  pos.set_attr("y_lo_B", p.y_edges[iB], "m");
  pos.set_attr("y_hi_B", p.y_edges[iB + 1], "m");

  const h5::Group wg = f.create_group("window");
  wg.set_attr("begin", cfg.window_begin, "s");
  wg.set_attr("end", cfg.window_end, "s");
  wg.set_attr("count", int64_t(p.window.size()));
  wg.write("snapshots", p.window);
  {
    std::vector<Scalar> tw;
    for (int64_t k : p.window) tw.push_back(p.time[k]);
    wg.write("time", tw, "s");
  }

  const h5::Group ts = f.create_group("time_series");
  ts.write("time", p.time, "s");
  ts.write("bed_height", p.bed_height, "m");
  ts.write("pressure_A", p.pressure_A, "Pa");
  ts.write("pressure_B", p.pressure_B, "Pa");
  ts.write("stress_A", p.stress_A, "Pa");
  ts.write("stress_B", p.stress_B, "Pa");
  ts.write("phi_A", p.phi_A, "1");
  ts.write("phi_B", p.phi_B, "1");
  ts.write("theta_x_A", p.theta_x_A, "deg");
  ts.write("theta_x_B", p.theta_x_B, "deg");
  ts.write("rods_A", p.rods_A);
  ts.write("rods_B", p.rods_B);
  ts.write("band_width", p.band_width, "m");

  const h5::Group wa = f.create_group("window_average");
  write_spread(wa, "pressure_A", p.w_pressure_A, "Pa");
  write_spread(wa, "pressure_B", p.w_pressure_B, "Pa");
  write_spread(wa, "phi_A", p.w_phi_A, "1");
  write_spread(wa, "phi_B", p.w_phi_B, "1");
  write_spread(wa, "theta_x_A", p.w_theta_x_A, "deg");
  write_spread(wa, "theta_x_B", p.w_theta_x_B, "deg");
  write_spread(wa, "band_width", p.w_band_width, "m");
  {
    std::vector<Scalar> a, b;  // (3, 3): component xx, yy, zz x (mean, std, sem)
    for (int c = 0; c < 3; ++c) {
      const MeanSpread &ma = p.w_stress_A[c], &mb = p.w_stress_B[c];
      a.insert(a.end(), {ma.mean, ma.std, ma.sem});
      b.insert(b.end(), {mb.mean, mb.std, mb.sem});
    }
    write_array(wa, "stress_A", a, {3, 3}, "Pa");
    write_array(wa, "stress_B", b, {3, 3}, "Pa");
  }

  const h5::Group sl = f.create_group("slices");
  sl.write("z", slice_z, "m");
  {
    const std::array<MeanSpread, 3>* src[3] = {&p.slice_pressure_A, &p.slice_pressure_B,
                                               &p.slice_delta_P};
    const char* names[3] = {"pressure_A", "pressure_B", "delta_P"};
    for (int q = 0; q < 3; ++q) {
      std::vector<Scalar> m, s, e;
      for (const MeanSpread& x : *src[q]) {
        m.push_back(x.mean);
        s.push_back(x.std);
        e.push_back(x.sem);
      }
      sl.write(names[q], m, "Pa");
      sl.write(std::string(names[q]) + "_std", s, "Pa");
      sl.write(std::string(names[q]) + "_sem", e, "Pa");
    }
  }

  // "<name>_start" (snapshot 0) and "<name>_end", "_end_std", "_end_sem" (the window).
  auto start_end = [](const h5::Group& g, const std::string& name,
                      const std::vector<Scalar>& start, const RowSpread& end,
                      const std::string& units) {
    g.write(name + "_start", start, units);
    g.write(name + "_end", end.mean, units);
    g.write(name + "_end_std", end.std, units);
    g.write(name + "_end_sem", end.sem, units);
  };
  const h5::Group yp = f.create_group("profiles_y");
  yp.write("y", p.y_centres, "m");
  yp.set_attr("P0", p.P0, "Pa");
  start_end(yp, "pressure", p.pressure_start, p.pressure_end, "Pa");
  start_end(yp, "pressure_ratio", scaled(p.pressure_start, 1 / p.P0), p.pressure_ratio_end, "1");
  start_end(yp, "phi", p.phi_start, p.phi_end, "1");
  start_end(yp, "surface", p.surface_start, p.surface_end, "m");

  const h5::Group bg = f.create_group("band");
  bg.write("z", p.z_centres, "m");
  bg.write("y_c", p.band_y_c, "m");
  bg.write("width", p.band_w, "m");
  bg.write("status", p.band_status);
  bg.set_attr("mean_width", p.band_mean_width.mean, "m");
  bg.set_attr("mean_width_std", p.band_mean_width.std, "m");
  bg.set_attr("mean_width_sem", p.band_mean_width.sem, "m");
  bg.set_attr("mean_y_c", p.band_mean_y_c.mean, "m");
  bg.set_attr("mean_y_c_std", p.band_mean_y_c.std, "m");
  bg.set_attr("rows", p.band_mean_width.n);

  const h5::Group fg = f.create_group("field");
  const std::vector<hsize_t> s2{hsize_t(ny), hsize_t(nz)};
  write_array(fg, "pressure", p.field_pressure.mean, s2, "Pa");
  write_array(fg, "pressure_std", p.field_pressure.std, s2, "Pa");
  write_array(fg, "pressure_start", p.field_pressure_start, s2, "Pa");
  write_array(fg, "phi", p.field_phi.mean, s2, "1");

  const h5::Group vg = f.create_group("voronoi");
  vg.set_attr("available", int64_t(p.have_voronoi ? 1 : 0));
  if (!p.have_voronoi) vg.set_attr("reason", p.voronoi_reason);
  if (p.have_voronoi) {
    vg.set_attr("z_top", p.z_top, "m");
    vg.write("snapshots", p.voronoi_snapshots);
    std::vector<Scalar> tv;
    for (int64_t k : p.voronoi_snapshots) tv.push_back(p.time[k]);
    vg.write("time", tv, "s");
    vg.write("phi_A", p.voronoi_phi_A, "1");
    vg.write("phi_B", p.voronoi_phi_B, "1");
    vg.write("bodies_A", p.voronoi_bodies_A);
    vg.write("bodies_B", p.voronoi_bodies_B);
    write_spread(vg, "window_phi_A", p.voronoi_window_phi_A, "1");
    write_spread(vg, "window_phi_B", p.voronoi_window_phi_B, "1");
  }
}

}  // namespace lsc
