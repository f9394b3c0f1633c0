#include "libcommon/analysis/profiles_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "libcommon/base/cli.hpp"
#include "libcommon/io/schema.hpp"

namespace lsc {

namespace {

// Grid and per-snapshot series of fields.h5, checked against each other.
void read_grid(const ProfilesInput& in, ProfilesData& d) {
  const h5::Group& ff = in.fields;
  d.y_edges = ff.read_f64("grid/y_edges");
  d.z_edges = ff.read_f64("grid/z_edges");
  d.y_centres = ff.read_f64("grid/y_centres");
  d.z_centres = ff.read_f64("grid/z_centres");
  const std::size_t ny = d.y_centres.size(), nz = d.z_centres.size();
  if (ny < 1 || nz < 1 || d.y_edges.size() != ny + 1 || d.z_edges.size() != nz + 1)
    throw Error(in.fields_path + ": /grid: edges and centres disagree in length");
  d.time = ff.read_f64("snapshots/time");
  d.bed_height = ff.read_f64("snapshots/bed_height");
  const std::size_t n = d.time.size();
  if (n == 0) throw Error(in.fields_path + ": /snapshots/time: no snapshots");
  if (d.bed_height.size() != n)
    throw Error(in.fields_path + ": /snapshots/bed_height: length differs from time");
  for (const char* name : {"snapshots/phi", "snapshots/pressure", "snapshots/stress"}) {
    const auto sh = ff.shape(name);
    if (sh.size() < 3 || sh[0] != n || sh[1] != hsize_t(ny) || sh[2] != hsize_t(nz))
      throw Error(ff.where(name) + ": shape does not match the grid and snapshot count");
  }
  d.band_width.assign(n, kNaN);
  if (ff.exists("snapshots/band/mean_width")) d.band_width = ff.read_f64("snapshots/band/mean_width");
  if (d.band_width.size() != n)
    throw Error(ff.where("snapshots/band/mean_width") + ": length differs from time");
}

// The window average's band fit per row and velocity field.
void read_average(const h5::Group& ff, ProfilesData& d) {
  const h5::Group band = ff.open_group("average/band");
  d.band_y_c = band.read_f64("y_c");
  d.band_w = band.read_f64("width");
  d.band_status = band.read_i32("status");
  const std::size_t ny = d.y_centres.size(), nz = d.z_centres.size();
  if (ff.shape("average/v") != std::vector<hsize_t>{hsize_t(ny), hsize_t(nz), 3})
    throw Error(ff.where("average/v") + ": shape does not match the grid");
  d.velocity = ff.read_flat_f64("average/v");
}

void check_series(const SnapshotReader& reader, const ProfilesInput& in, const ProfilesData& d) {
  const std::size_t n = d.time.size();
  if (reader.size() != n)
    throw Error(in.snapshots_path + ": " + std::to_string(reader.size()) + " snapshots, but " +
                in.fields_path + " has " + std::to_string(n) + " (not the series coarse-grained)");
  for (std::size_t k = 0; k < n; ++k)
    if (std::abs(reader.times()[k] - d.time[k]) > 1e-9 * std::max(1.0, std::abs(d.time[k])))
      throw Error(in.snapshots_path + ": snapshot " + std::to_string(k) + " time differs from " +
                  in.fields_path + " (not the series coarse-grained)");
}

}  // namespace

ProfilesData read_profiles_data(const ProfilesInput& in) {
  ProfilesData d;
  d.fields_path = in.fields_path;
  d.snapshots_path = in.snapshots_path;
  read_grid(in, d);
  read_average(in.fields, d);
  const auto reader = std::make_shared<const SnapshotReader>(in.snapshots);
  check_series(*reader, in, d);
  d.initial = reader->initial();
  d.series = reader->series();
  const std::size_t nc = d.y_centres.size() * d.z_centres.size();
  d.frame = [reader, ff = in.fields, path = in.fields_path, nc](std::size_t k) {
    FieldsSnapshot f{ff.read_row_f64("snapshots/pressure", k), ff.read_row_f64("snapshots/phi", k),
                     ff.read_row_f64("snapshots/stress", k), reader->positions(k), reader->orientations(k)};
    if (f.P.size() != nc || f.phi.size() != nc || f.S.size() != 9 * nc)
      throw Error(path + ": /snapshots: snapshot " + std::to_string(k) + " has the wrong size");
    return f;
  };
  return d;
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
template <std::size_t N>
std::vector<Estimate> list(const std::array<Estimate, N>& a) {
  return {a.begin(), a.end()};
}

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
  pos.set_attr("y_lo_B_wide", p.col_Wp.lo, "m");  // and its mirror
  pos.set_attr("y_hi_B_wide", p.col_Wp.hi, "m");
  const h5::Group wg = f.create_group("window");
  wg.set_attr("begin", p.cfg.window_begin, "s");
  wg.set_attr("end", p.cfg.window_end, "s");
  wg.set_attr("count", int64_t(p.window.size()));
  wg.write("snapshots", p.window);
  std::vector<Scalar> window_time;
  for (int64_t k : p.window) window_time.push_back(p.time[std::size_t(k)]);
  wg.write("time", window_time, "s");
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
  yp.write("sigma_zz_start", p.sigma_zz_start, "Pa");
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
  write_position_series(ts, "B_wide", p.W);
  write_position_series(ts, "B_wide_minus", p.Wm);
  write_position_series(ts, "B_wide_plus", p.Wp);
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
  const bool rods = p.cfg.particle().elongated();
  auto rod = [&](const Estimate& e) { return rods ? e : Estimate{}; };
  JsonObject j;
  j.number("aspect_ratio", p.cfg.aspect_ratio);
  j.number("friction", p.cfg.material.friction);
  // The walls' material where the scene gives it ([wall_material]): part of the case.
  for (const auto& [key, value] : p.cfg.wall_material) j.number("wall_material." + key, value);
  j.number("seed", Scalar(p.cfg.seed));
  j.number("seeds", 1);
  j.list("window", {p.cfg.window_begin, p.cfg.window_end});
  j.number("snapshots_in_window", Scalar(p.window.size()));
  j.number("steady_from", p.steady.steady_from);
  j.number("steady_from_strain", p.steady.steady_from * p.cfg.shear_speed / p.cfg.wall_diameter);
  j.number("strain_per_second", p.cfg.shear_speed / p.cfg.wall_diameter);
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
  // The paper's W: the fit of the window-mean velocity profile, averaged
  // over the middle layer's rows (its error comes from the fills alone).
  j.estimate("band_width_field", Estimate{p.band_mean_width.mean, kProfilesNaN});
  j.estimate("p_excess_mid", p.p_excess_mid);
  j.estimate("p_ratio_excess", p.p_ratio_excess);
  j.estimates("p_A_slices", list(p.wA.slice_pressure));
  j.estimates("p_B_slices", list(p.wB.slice_pressure));
  j.estimates("slice_drop_A", list(p.slice_drop_A));
  j.estimates("slice_drop_B", list(p.slice_drop_B));
  j.estimate("sigma_xx_B", p.wB.stress[0]);
  j.estimate("sigma_yy_B", p.wB.stress[1]);
  j.estimate("sigma_zz_B", p.wB.stress[2]);
  j.estimate("k_A", p.k_A);
  j.estimate("k_B", p.k_B);
  j.estimate("k_A_minus_B", p.k_A_minus_B);
  j.estimate("p_excess_mid_start", p.p_excess_mid_start);
  j.estimate("k_A_minus_B_start", p.k_A_minus_B_start);
  j.estimate("delta_phi_start", p.delta_phi_start);
  j.estimate("sigma_zz_A_start", p.sigma_zz_A_start);
  j.estimate("sigma_zz_A_change", p.sigma_zz_A_change);
  j.estimate("surface_drop_A", p.surface_drop_A);
  j.estimate("p_B_wide", p.p_W);
  j.estimates("delta_p_wide", list(p.delta_P_wide));
  j.estimate("p_excess_mid_wide", p.p_excess_mid_wide);
  j.estimate("p_ratio_excess_wide", p.p_ratio_excess_wide);
  return j.str();
}

namespace {

PositionSeries read_position_series(const h5::Group& ts, const std::string& q) {
  PositionSeries s;
  s.pressure = ts.read_f64("pressure_" + q);
  s.phi = ts.read_f64("phi_" + q);
  s.stress = ts.read_vec3("stress_" + q);
  s.theta_x = ts.read_f64("theta_x_" + q);
  s.rods = ts.read_i64("theta_x_count_" + q);
  const std::vector<Scalar> sl = ts.read_flat_f64("slice_pressure_" + q);
  for (std::size_t k = 0; k + 2 < sl.size(); k += 3)
    for (int j = 0; j < 3; ++j) s.slice_pressure[j].push_back(sl[k + std::size_t(j)]);
  if (s.phi.size() != s.pressure.size() || s.stress.size() != s.pressure.size() ||
      s.slice_pressure[0].size() != s.pressure.size())
    throw Error(ts.where("*_" + q) + ": the series of position " + q + " differ in length");
  return s;
}

std::vector<Estimate> read_estimates(const h5::Group& g, const std::string& name) {
  const std::vector<Scalar> v = g.read_flat_f64(name);
  std::vector<Estimate> out;
  for (std::size_t k = 0; k + 5 < v.size(); k += 6)
    out.push_back({v[k], v[k + 1], v[k + 2], v[k + 3], v[k + 4], int64_t(v[k + 5])});
  return out;
}

}  // namespace

Profiles read_profiles_series(const h5::Group& f, const std::string& path) {
  Profiles p;
  try {
    p.cfg = parse_stored_config(f.read_string("config"), path + ": /config");
    p.y_centres = f.open_group("grid").read_f64("y_centres");
    p.y_edges = f.open_group("grid").read_f64("y_edges");
    const h5::Group ts = f.open_group("time_series");
    p.time = ts.read_f64("time");
    p.bed_height = ts.read_f64("bed_height");
    p.band_width = ts.read_f64("band_width");
    p.A = read_position_series(ts, "A");
    p.B = read_position_series(ts, "B");
    p.Bm = read_position_series(ts, "B_minus");
    p.Bp = read_position_series(ts, "B_plus");
    if (ts.exists("pressure_B_wide")) {  // written since 2026-12-23
      p.W = read_position_series(ts, "B_wide");
      p.Wm = read_position_series(ts, "B_wide_minus");
      p.Wp = read_position_series(ts, "B_wide_plus");
    }
    const h5::Group w = f.open_group("window");
    p.window = w.read_i64("snapshots");
    p.cfg.window_begin = w.attr_double("begin");
    p.cfg.window_end = w.attr_double("end");
    const h5::Group yp = f.open_group("profiles_y");
    p.P0 = yp.attr_double("P0");
    p.surface_end = read_estimates(yp, "surface_end");
    if (yp.exists("sigma_zz_start")) p.sigma_zz_start = yp.read_f64("sigma_zz_start");  // since 2026-12-24
    p.band_mean_width.mean = f.open_group("band").attr_double("mean_width");
    const h5::Group st = f.open_group("steady");
    p.steady.steady_from = st.attr_double("steady_from");
  } catch (const Error& e) {
    throw Error(path + ": not a complete profiles file: " + e.what());
  }
  const std::size_t n = p.time.size();
  for (int64_t k : p.window)
    if (k < 0 || std::size_t(k) >= n) throw Error(path + ": /window/snapshots: index outside the series");
  if (p.A.pressure.size() != n || p.B.pressure.size() != n || p.surface_end.size() != p.y_centres.size() ||
      p.y_edges.size() != p.y_centres.size() + 1 ||
      (!p.sigma_zz_start.empty() && p.sigma_zz_start.size() != p.y_centres.size()))
    throw Error(path + ": the time series and the grid disagree in length");
  return p;
}

}  // namespace lsc
