// lsc-profiles: the profiles of SPEC §4 (fields.h5 + sheared.h5 -> profiles.h5):
// layers and slices of the bed, pressure, stress, packing fraction and rod
// alignment at positions A and B vs z and t, middle-layer profiles vs y, the
// free surface, the shear band, and a Laguerre-cell packing fraction.
// Layout: docs/hdf5-schema.md, section "profiles.h5".
#include <CLI/CLI.hpp>
#include <omp.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "libcommon/cli.hpp"
#include "libcommon/coarsegrain.hpp"
#include "libcommon/config.hpp"
#include "libcommon/profiles.hpp"
#include "libcommon/schema.hpp"
#ifndef LSC_NO_CGAL
#include "libcommon/voronoi.hpp"
#endif

namespace {

using namespace lsc;

constexpr Scalar kDeg = 180.0 / kPi;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// mean, std, sem as a (3,) dataset.
void write_spread(const h5::Group& g, const std::string& name, const MeanSpread& m,
                  const std::string& units) {
  g.write(name, std::vector<Scalar>{m.mean, m.std, m.sem}, units);
}

// Per-element window statistics of equally long rows.
struct RowStats {
  std::vector<std::vector<Scalar>> rows;
  void add(const std::vector<Scalar>& r) { rows.push_back(r); }
  void get(std::vector<Scalar>& mean, std::vector<Scalar>& sd, std::vector<Scalar>& se) const {
    const std::size_t m = rows.empty() ? 0 : rows[0].size();
    mean.assign(m, 0);
    sd.assign(m, 0);
    se.assign(m, 0);
    std::vector<Scalar> col(rows.size());
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = 0; k < rows.size(); ++k) col[k] = rows[k][i];
      const MeanSpread s = mean_spread(col);
      mean[i] = s.mean;
      sd[i] = s.std;
      se[i] = s.sem;
    }
  }
};

std::vector<Scalar> scaled(std::vector<Scalar> v, Scalar f) {
  for (Scalar& x : v) x *= f;
  return v;
}

int run(int argc, char** argv) {
  CLI::App app{
      "Profiles of SPEC §4 from coarse-grained fields (kind \"fields\") and the snapshot series "
      "they came from (kind \"snapshots\"), written as kind \"profiles\"."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string fields_path, snaps_path, output;
  std::vector<double> window;
  int threads = 0, voronoi_snapshots = 5;
  app.add_option("--fields", fields_path, "coarse-grained fields, e.g. fields.h5")->required();
  app.add_option("--snapshots", snaps_path, "the snapshot series coarse-grained, e.g. sheared.h5")
      ->required();
  app.add_option("-o,--output", output, "profiles file to write, e.g. profiles.h5")->required();
  app.add_option("--window", window,
                 "averaging window BEGIN END [s] (default: [coarsegrain] window of the config)")
      ->expected(2);
  app.add_option("--voronoi-snapshots", voronoi_snapshots,
                 "window snapshots (evenly spaced) for the Laguerre packing fraction; 0 = none "
                 "(default 5)");
  app.add_option("--threads", threads, "OpenMP threads (default: [run] threads or all cores)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  if (!window.empty()) {
    require(std::isfinite(window[0]), "--window BEGIN", "must be finite", window[0]);
    require(std::isfinite(window[1]) && window[1] > window[0], "--window END",
            "must be finite and > BEGIN", window[1]);
  }
  require(voronoi_snapshots >= 0, "--voronoi-snapshots", "must be >= 0", voronoi_snapshots);
  if (app.count("--threads")) require(threads >= 1, "--threads", "must be >= 1", threads);
  const double t_start = omp_get_wtime();

  // ---- inputs ----
  h5::File ff = open_checked(fields_path, "fields");
  h5::File sf = open_checked(snaps_path, "snapshots");
  const Provenance prov = read_provenance(ff);
  SceneConfig cfg = parse_config(prov.config_toml, fields_path + ": /config");
  if (!window.empty()) {
    cfg.window_begin = window[0];
    cfg.window_end = window[1];
  }
  if (threads > 0) omp_set_num_threads(threads);
  else if (cfg.threads > 0) omp_set_num_threads(cfg.threads);

  const std::vector<Scalar> y_edges = ff.read_f64("grid/y_edges"),
                            z_edges = ff.read_f64("grid/z_edges"),
                            yc = ff.read_f64("grid/y_centres"), zc = ff.read_f64("grid/z_centres");
  const int ny = int(yc.size()), nz = int(zc.size());
  if (ny < 1 || nz < 1 || y_edges.size() != yc.size() + 1 || z_edges.size() != zc.size() + 1)
    throw Error(fields_path + ": /grid: edges and centres disagree in length");
  const std::size_t nc = std::size_t(ny) * std::size_t(nz);
  const std::vector<Scalar> times = ff.read_f64("snapshots/time");
  const std::vector<Scalar> bed = ff.read_f64("snapshots/bed_height");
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

  std::vector<int64_t> in_window;
  for (std::size_t k = 0; k < n; ++k)
    if (times[k] >= cfg.window_begin && times[k] <= cfg.window_end) in_window.push_back(int64_t(k));
  if (in_window.empty())
    throw Error(fields_path + ": no snapshot in the averaging window [" + num(cfg.window_begin) +
                ", " + num(cfg.window_end) + "] s (the snapshots span " + num(times.front()) +
                " .. " + num(times.back()) + " s); choose one with --window BEGIN END");

  // ---- geometry: layers, slices, columns ----
  const Scalar H = bed[0];  // the filling height: bed height of the filled state (snapshot 0)
  if (!(std::isfinite(H) && H > 0))
    throw Error(fields_path + ": /snapshots/bed_height: snapshot 0 has no bed height");
  const Layers L = make_layers(H);
  const RowRange mid = rows_between(z_edges, L.layer_edges[1], L.layer_edges[2]);
  std::array<RowRange, 3> slice;
  for (int j = 0; j < 3; ++j) slice[j] = rows_between(z_edges, L.slice_edges[j], L.slice_edges[j + 1]);
  if (mid.count == 0) throw Error(fields_path + ": /grid: the middle layer lies outside the grid");
  const int iA = column_of(y_edges, cfg.position_a), iB = column_of(y_edges, cfg.position_b);
  const Selection selA{y_edges[iA], y_edges[iA + 1], L.layer_edges[1], L.layer_edges[2]};
  const Selection selB{y_edges[iB], y_edges[iB + 1], L.layer_edges[1], L.layer_edges[2]};

  // ---- per snapshot ----
  std::vector<Scalar> pA(n), pB(n), phiA(n), phiB(n), thA(n), thB(n);
  std::vector<int64_t> nA(n), nB(n);
  std::vector<Vec3> sA(n), sB(n);  // sigma_xx, yy, zz
  std::array<std::vector<Scalar>, 3> slA, slB, dP;
  RowStats py, phiy, surf, field_p, field_phi, ratio;
  std::vector<Scalar> py0, phiy0, surf0, field_p0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::vector<Scalar> P = read_row(ff, "snapshots/pressure", k);
    const std::vector<Scalar> phi = read_row(ff, "snapshots/phi", k);
    const std::vector<Scalar> S = read_row(ff, "snapshots/stress", k);
    if (P.size() != nc || phi.size() != nc || S.size() != 9 * nc)
      throw Error(fields_path + ": /snapshots: snapshot " + std::to_string(k) + " has the wrong size");
    pA[k] = column_mean(P, nz, iA, mid);
    pB[k] = column_mean(P, nz, iB, mid);
    phiA[k] = column_mean(phi, nz, iA, mid);
    phiB[k] = column_mean(phi, nz, iB, mid);
    for (int a = 0; a < 3; ++a) {
      sA[k][a] = column_mean(S, nz, iA, mid, 9, 4 * a);  // diagonal component 3a + a
      sB[k][a] = column_mean(S, nz, iB, mid, 9, 4 * a);
    }
    // Rod alignment of the bodies whose centre lies in the column and the middle layer.
    const std::vector<Vec3> x = snaps.read_frame_vec3("x", k);
    const std::vector<Quat> q = snaps.read_frame_quat("q", k);
    const MeanSpread ta = mean_theta_x(x, q, st.bodies.count, st.bodies.kinematic, selA);
    const MeanSpread tb = mean_theta_x(x, q, st.bodies.count, st.bodies.kinematic, selB);
    thA[k] = ta.mean * kDeg;
    thB[k] = tb.mean * kDeg;
    nA[k] = ta.n;
    nB[k] = tb.n;
    const std::vector<Scalar> prof_p = layer_profile(P, ny, nz, mid);
    const std::vector<Scalar> prof_phi = layer_profile(phi, ny, nz, mid);
    const std::vector<Scalar> h = surface_profile(zc, ny, phi);
    if (k == 0) {
      py0 = prof_p;
      phiy0 = prof_phi;
      surf0 = h;
      field_p0 = P;
    }
    if (std::find(in_window.begin(), in_window.end(), int64_t(k)) != in_window.end()) {
      for (int j = 0; j < 3; ++j) {
        slA[j].push_back(column_mean(P, nz, iA, slice[j]));
        slB[j].push_back(column_mean(P, nz, iB, slice[j]));
        dP[j].push_back(slA[j].back() - slB[j].back());
      }
      py.add(prof_p);
      phiy.add(prof_phi);
      surf.add(h);
      field_p.add(P);
      field_phi.add(phi);
    }
  }
  const Scalar P0 = pB[0];  // middle-layer pressure at B at t = 0
  for (const auto& r : py.rows) ratio.add(scaled(r, 1 / P0));

  // Window statistics of a per-snapshot series.
  auto win = [&](const std::vector<Scalar>& v) {
    std::vector<Scalar> w;
    for (int64_t k : in_window) w.push_back(v[k]);
    return mean_spread(w);
  };

  // ---- shear band ----
  const h5::Group fband = ff.open_group("average/band");
  const std::vector<Scalar> band_yc = fband.read_f64("y_c"), band_w = fband.read_f64("width");
  const std::vector<int32_t> band_status = fband.read_i32("status");
  std::vector<Scalar> mid_w, mid_yc;
  for (int iz = mid.first; iz < mid.first + mid.count; ++iz)
    if (iz < int(band_status.size()) && band_status[iz] == 0) {
      mid_w.push_back(band_w[iz]);
      mid_yc.push_back(band_yc[iz]);
    }
  const MeanSpread bw = mean_spread(mid_w), byc = mean_spread(mid_yc);
  std::vector<Scalar> snap_w(n, kProfilesNaN);
  if (ff.exists("snapshots/band/mean_width")) snap_w = ff.read_f64("snapshots/band/mean_width");

  // ---- Laguerre-cell packing fraction ----
  const Scalar z_top = H + 2 * cfg.mean_diameter;
  std::vector<int64_t> vor_k;
  std::vector<Scalar> vA, vB;
  std::vector<int64_t> vnA, vnB;
#ifndef LSC_NO_CGAL
  const bool have_voronoi = voronoi_snapshots > 0;
  if (have_voronoi) {
    std::vector<int64_t> pick{0};
    const int w = int(in_window.size()), m = std::min(voronoi_snapshots, w);
    for (int i = 0; i < m; ++i) {
      const int64_t k = in_window[m == 1 ? w - 1 : std::size_t(std::llround(double(i) * (w - 1) / (m - 1)))];
      if (k != pick.back()) pick.push_back(k);
    }
    for (int64_t k : pick) {
      st.bodies.x = snaps.read_frame_vec3("x", k);
      st.bodies.q = snaps.read_frame_quat("q", k);
      update_sphere_positions(st);
      const VoronoiInput in = voronoi_input(st, z_top);
      const std::vector<Scalar> cells =
          laguerre_cell_volumes(in.centres, in.radii, in.lo, in.hi, in.periodic);
      const std::vector<Scalar> pf = body_packing_fractions(st, in, cells);
      const MeanSpread a = mean_over_bodies(pf, st.bodies.x, st.bodies.kinematic, selA);
      const MeanSpread b = mean_over_bodies(pf, st.bodies.x, st.bodies.kinematic, selB);
      vor_k.push_back(k);
      vA.push_back(a.mean);
      vB.push_back(b.mean);
      vnA.push_back(a.n);
      vnB.push_back(b.n);
    }
  }
#else
  const bool have_voronoi = false;
#endif

  // ---- output ----
  h5::AtomicFile out(output);
  h5::File& f = out.file();
  write_provenance(f, "profiles", {"lsc-profiles", command_line(argc, argv), cfg.to_toml()});
  f.set_attr("fields_file", fields_path);
  f.set_attr("snapshots_file", snaps_path);

  const h5::Group grid = f.create_group("grid");
  grid.write("y_edges", y_edges, "m");
  grid.write("z_edges", z_edges, "m");
  grid.write("y_centres", yc, "m");
  grid.write("z_centres", zc, "m");

  const h5::Group lay = f.create_group("layers");
  lay.set_attr("bed_height", H, "m");
  const MeanSpread Hw = win(bed);
  lay.set_attr("bed_height_window", Hw.mean, "m");
  lay.set_attr("bed_height_window_std", Hw.std, "m");
  lay.write("layer_edges", std::vector<Scalar>(L.layer_edges.begin(), L.layer_edges.end()), "m");
  lay.write("slice_edges", std::vector<Scalar>(L.slice_edges.begin(), L.slice_edges.end()), "m");
  lay.write("slice_z", std::vector<Scalar>{L.slice_centre(0), L.slice_centre(1), L.slice_centre(2)}, "m");
  lay.write("slice_row_first", std::vector<int32_t>{slice[0].first, slice[1].first, slice[2].first});
  lay.write("slice_row_count", std::vector<int32_t>{slice[0].count, slice[1].count, slice[2].count});
  lay.set_attr("middle_row_first", int64_t(mid.first));
  lay.set_attr("middle_row_count", int64_t(mid.count));

  const h5::Group pos = f.create_group("positions");
  pos.set_attr("y_A", cfg.position_a, "m");
  pos.set_attr("y_B", cfg.position_b, "m");
  pos.set_attr("column_A", int64_t(iA));
  pos.set_attr("column_B", int64_t(iB));
  pos.set_attr("y_lo_A", y_edges[iA], "m");
  pos.set_attr("y_hi_A", y_edges[iA + 1], "m");
  pos.set_attr("y_lo_B", y_edges[iB], "m");
  pos.set_attr("y_hi_B", y_edges[iB + 1], "m");

  const h5::Group wg = f.create_group("window");
  wg.set_attr("begin", cfg.window_begin, "s");
  wg.set_attr("end", cfg.window_end, "s");
  wg.set_attr("count", int64_t(in_window.size()));
  wg.write("snapshots", in_window);
  {
    std::vector<Scalar> tw;
    for (int64_t k : in_window) tw.push_back(times[k]);
    wg.write("time", tw, "s");
  }

  auto split = [](const std::vector<Vec3>& s, int a) {
    std::vector<Scalar> r;
    for (const Vec3& v : s) r.push_back(v[a]);
    return r;
  };
  const h5::Group ts = f.create_group("time_series");
  ts.write("time", times, "s");
  ts.write("bed_height", bed, "m");
  ts.write("pressure_A", pA, "Pa");
  ts.write("pressure_B", pB, "Pa");
  ts.write("stress_A", sA, "Pa");
  ts.write("stress_B", sB, "Pa");
  ts.write("phi_A", phiA, "1");
  ts.write("phi_B", phiB, "1");
  ts.write("theta_x_A", thA, "deg");
  ts.write("theta_x_B", thB, "deg");
  ts.write("rods_A", nA);
  ts.write("rods_B", nB);
  ts.write("band_width", snap_w, "m");

  const h5::Group wa = f.create_group("window_average");
  write_spread(wa, "pressure_A", win(pA), "Pa");
  write_spread(wa, "pressure_B", win(pB), "Pa");
  write_spread(wa, "phi_A", win(phiA), "1");
  write_spread(wa, "phi_B", win(phiB), "1");
  write_spread(wa, "theta_x_A", win(thA), "deg");
  write_spread(wa, "theta_x_B", win(thB), "deg");
  write_spread(wa, "band_width", win(snap_w), "m");
  {
    std::vector<Scalar> a, b;  // (3, 3): component xx, yy, zz x (mean, std, sem)
    for (int c = 0; c < 3; ++c) {
      const MeanSpread ma = win(split(sA, c)), mb = win(split(sB, c));
      a.insert(a.end(), {ma.mean, ma.std, ma.sem});
      b.insert(b.end(), {mb.mean, mb.std, mb.sem});
    }
    write_array(wa, "stress_A", a, {3, 3}, "Pa");
    write_array(wa, "stress_B", b, {3, 3}, "Pa");
  }

  const h5::Group sl = f.create_group("slices");
  sl.write("z", std::vector<Scalar>{L.slice_centre(0), L.slice_centre(1), L.slice_centre(2)}, "m");
  {
    std::vector<Scalar> m[9];
    const std::array<std::vector<Scalar>, 3>* src[3] = {&slA, &slB, &dP};
    for (int q = 0; q < 3; ++q)
      for (int j = 0; j < 3; ++j) {
        const MeanSpread s = mean_spread((*src[q])[j]);
        m[3 * q].push_back(s.mean);
        m[3 * q + 1].push_back(s.std);
        m[3 * q + 2].push_back(s.sem);
      }
    const char* names[3] = {"pressure_A", "pressure_B", "delta_P"};
    for (int q = 0; q < 3; ++q) {
      sl.write(names[q], m[3 * q], "Pa");
      sl.write(std::string(names[q]) + "_std", m[3 * q + 1], "Pa");
      sl.write(std::string(names[q]) + "_sem", m[3 * q + 2], "Pa");
    }
  }

  const h5::Group yp = f.create_group("profiles_y");
  yp.write("y", yc, "m");
  yp.set_attr("P0", P0, "Pa");
  {
    std::vector<Scalar> m, s, e;
    py.get(m, s, e);
    yp.write("pressure_start", py0, "Pa");
    yp.write("pressure_end", m, "Pa");
    yp.write("pressure_end_std", s, "Pa");
    yp.write("pressure_end_sem", e, "Pa");
    ratio.get(m, s, e);
    yp.write("pressure_ratio_start", scaled(py0, 1 / P0), "1");
    yp.write("pressure_ratio_end", m, "1");
    yp.write("pressure_ratio_end_std", s, "1");
    yp.write("pressure_ratio_end_sem", e, "1");
    phiy.get(m, s, e);
    yp.write("phi_start", phiy0, "1");
    yp.write("phi_end", m, "1");
    yp.write("phi_end_std", s, "1");
    yp.write("phi_end_sem", e, "1");
    surf.get(m, s, e);
    yp.write("surface_start", surf0, "m");
    yp.write("surface_end", m, "m");
    yp.write("surface_end_std", s, "m");
    yp.write("surface_end_sem", e, "m");
  }

  const h5::Group bg = f.create_group("band");
  bg.write("z", zc, "m");
  bg.write("y_c", band_yc, "m");
  bg.write("width", band_w, "m");
  bg.write("status", band_status);
  bg.set_attr("mean_width", bw.mean, "m");
  bg.set_attr("mean_width_std", bw.std, "m");
  bg.set_attr("mean_width_sem", bw.sem, "m");
  bg.set_attr("mean_y_c", byc.mean, "m");
  bg.set_attr("mean_y_c_std", byc.std, "m");
  bg.set_attr("rows", bw.n);

  const h5::Group fg = f.create_group("field");
  {
    std::vector<Scalar> m, s, e;
    const std::vector<hsize_t> s2{hsize_t(ny), hsize_t(nz)};
    field_p.get(m, s, e);
    write_array(fg, "pressure", m, s2, "Pa");
    write_array(fg, "pressure_std", s, s2, "Pa");
    write_array(fg, "pressure_start", field_p0, s2, "Pa");
    field_phi.get(m, s, e);
    write_array(fg, "phi", m, s2, "1");
  }

  const h5::Group vg = f.create_group("voronoi");
  vg.set_attr("available", int64_t(have_voronoi ? 1 : 0));
#ifdef LSC_NO_CGAL
  vg.set_attr("reason", "built without CGAL");
#else
  if (!have_voronoi) vg.set_attr("reason", "--voronoi-snapshots 0");
#endif
  if (have_voronoi) {
    vg.set_attr("z_top", z_top, "m");
    vg.write("snapshots", vor_k);
    std::vector<Scalar> tv;
    for (int64_t k : vor_k) tv.push_back(times[k]);
    vg.write("time", tv, "s");
    vg.write("phi_A", vA, "1");
    vg.write("phi_B", vB, "1");
    vg.write("bodies_A", vnA);
    vg.write("bodies_B", vnB);
    // Window statistics over the Laguerre snapshots in the window (all but snapshot 0
    // unless it lies in the window).
    std::vector<Scalar> a, b;
    for (std::size_t i = 0; i < vor_k.size(); ++i)
      if (times[vor_k[i]] >= cfg.window_begin && times[vor_k[i]] <= cfg.window_end) {
        a.push_back(vA[i]);
        b.push_back(vB[i]);
      }
    write_spread(vg, "window_phi_A", mean_spread(a), "1");
    write_spread(vg, "window_phi_B", mean_spread(b), "1");
  }
  out.commit();

  std::printf(
      "lsc-profiles: %zu snapshots (%zu in [%g, %g] s), H = %.4g m, A = column %d, B = column %d, "
      "P_A = %.4g Pa, P_B = %.4g Pa (window), W = %.4g m, Voronoi: %s, %.2f s\n",
      n, in_window.size(), cfg.window_begin, cfg.window_end, H, iA, iB, win(pA).mean,
      win(pB).mean, bw.mean, have_voronoi ? "yes" : "absent",
      omp_get_wtime() - t_start);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-profiles", run, argc, argv); }
