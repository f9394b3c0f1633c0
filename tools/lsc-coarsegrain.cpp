// lsc-coarsegrain: coarse-grained fields of a snapshot series (sheared.h5 ->
// fields.h5): packing fraction, velocity, kinetic/contact/total stress and
// pressure on a y-z grid per snapshot, their window average and standard
// deviation, the shear-band fit per height and the bed height.
// Layout: docs/hdf5-schema.md, section "fields.h5".
#include <CLI/CLI.hpp>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "libcommon/band_fit.hpp"
#include "libcommon/cli.hpp"
#include "libcommon/coarsegrain.hpp"
#include "libcommon/config.hpp"
#include "libcommon/schema.hpp"
#include "libcommon/shear_cell.hpp"

namespace {

using namespace lsc;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// The fit results of one set of rows as flat columns.
struct BandColumns {
  std::vector<Scalar> y_c, width, r2, rms;
  std::vector<int32_t> status;
};
BandColumns columns(const std::vector<BandFit>& fits) {
  BandColumns c;
  for (const BandFit& f : fits) {
    c.y_c.push_back(f.y_c);
    c.width.push_back(f.width);
    c.r2.push_back(f.r2);
    c.rms.push_back(f.rms);
    c.status.push_back(f.status());
  }
  return c;
}

std::vector<Scalar> vx_of(const Fields& f) {
  std::vector<Scalar> vx(f.pressure.size());
  for (std::size_t c = 0; c < vx.size(); ++c) vx[c] = f.v[3 * c];
  return vx;
}

int run(int argc, char** argv) {
  CLI::App app{
      "Coarse-grains a snapshot series (kind \"snapshots\") into fields on a y-z grid "
      "(kind \"fields\"): packing fraction, velocity, stress, pressure, shear band, bed height."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input, output;
  double cell_size = 0;
  std::vector<double> window;
  int threads = 0;
  app.add_option("--input", input, "snapshot series, e.g. sheared.h5")->required();
  app.add_option("--output", output, "fields file to write, e.g. fields.h5")->required();
  app.add_option("--cell-size", cell_size,
                 "cell size [m] (default: [coarsegrain] cell_size, or one mean diameter / the "
                 "rods' sphere diameter)");
  app.add_option("--window", window, "averaging window BEGIN END [s] (default: [coarsegrain] window)")
      ->expected(2);
  app.add_option("--threads", threads, "OpenMP threads (default: [run] threads or all cores)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  if (app.count("--cell-size")) require_positive("--cell-size", cell_size);
  if (!window.empty()) {
    require(std::isfinite(window[0]), "--window BEGIN", "must be finite", window[0]);
    require(std::isfinite(window[1]) && window[1] > window[0], "--window END",
            "must be finite and > BEGIN", window[1]);
  }
  if (app.count("--threads")) require(threads >= 1, "--threads", "must be >= 1", threads);

  const double t_start = omp_get_wtime();
  h5::File in = open_checked(input, "snapshots");
  const Provenance prov = read_provenance(in);
  SceneConfig cfg = parse_config(prov.config_toml, input + ": /config");
  if (app.count("--cell-size")) cfg.cg_cell_size = cell_size;
  if (!window.empty()) {
    cfg.window_begin = window[0];
    cfg.window_end = window[1];
  }
  if (threads > 0) omp_set_num_threads(threads);
  else if (cfg.threads > 0) omp_set_num_threads(cfg.threads);

  const SnapshotReader reader(in);
  const std::size_t n = reader.size();
  if (n == 0) throw Error(input + ": /snapshots: no snapshots");
  const std::vector<Scalar>& times = reader.times();
  std::vector<int64_t> in_window;
  for (std::size_t k = 0; k < n; ++k)
    if (times[k] >= cfg.window_begin && times[k] <= cfg.window_end) in_window.push_back(int64_t(k));
  if (in_window.empty())
    throw Error(input + ": no snapshot in the averaging window [" + num(cfg.window_begin) + ", " +
                num(cfg.window_end) + "] s (the snapshots span " + num(times.front()) + " .. " +
                num(times.back()) + " s); choose one with --window BEGIN END");

  // The grid from the first snapshot (the filled state).
  State st = reader.initial();
  {
    const Snapshot s0 = reader.read(0);
    st.bodies.x = s0.x;
    st.bodies.q = s0.q;
    update_sphere_positions(st);
  }
  const Scalar h = default_cell_size(cfg);
  const Grid g = default_grid(st, cfg, h);
  const CoarseGrainer cg(st, g);
  const hsize_t ny = hsize_t(g.ny), nz = hsize_t(g.nz), hn = hsize_t(n);
  const std::vector<Scalar> yc = g.y_centres(), zc = g.z_centres();
  const Scalar v0 = cfg.shear_speed;

  h5::AtomicFile out(output);
  h5::File& f = out.file();
  write_provenance(f, "fields", {"lsc-coarsegrain", command_line(argc, argv), cfg.to_toml()});
  const h5::Group grid = f.create_group("grid");
  grid.write("y_edges", g.y_edges(), "m");
  grid.write("z_edges", g.z_edges(), "m");
  grid.write("y_centres", yc, "m");
  grid.write("z_centres", zc, "m");
  grid.set_attr("x_length", g.x_length, "m");
  grid.set_attr("cell_volume", g.cell_volume(), "m^3");
  grid.set_attr("cell_size", h, "m");

  const h5::Group snap = f.create_group("snapshots");
  snap.write("time", times, "s");
  snap.write("step", reader.steps());
  const RowDataset d_phi(snap, "phi", hn, {ny, nz}, "1");
  const RowDataset d_v(snap, "v", hn, {ny, nz, 3}, "m/s");
  const RowDataset d_s(snap, "stress", hn, {ny, nz, 9}, "Pa");
  const RowDataset d_sc(snap, "stress_contact", hn, {ny, nz, 9}, "Pa");
  const RowDataset d_sk(snap, "stress_kinetic", hn, {ny, nz, 9}, "Pa");
  const RowDataset d_p(snap, "pressure", hn, {ny, nz}, "Pa");
  const RowDataset d_yc(snap, "band/y_c", hn, {nz}, "m");
  const RowDataset d_w(snap, "band/width", hn, {nz}, "m");
  const RowDataset d_r2(snap, "band/r2", hn, {nz}, "1");
  const RowDataset d_rms(snap, "band/rms", hn, {nz}, "1");
  const RowDataset d_st = RowDataset::int32(snap, "band/status", hn, {nz});
  std::vector<Scalar> bed(n), outside(n), mean_width(n);
  Scalar h_sum = 0, h_sum2 = 0;

  FieldsAccumulator acc;
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Snapshot s = reader.read(k);
    const Fields fk = cg.compute(s.x, s.v, s.w, s.q, s.contacts);
    d_phi.write(k, fk.phi);
    d_v.write(k, fk.v);
    d_s.write(k, fk.stress);
    d_sc.write(k, fk.stress_contact);
    d_sk.write(k, fk.stress_kinetic);
    d_p.write(k, fk.pressure);
    const std::vector<BandFit> fits = fit_band(yc, g.nz, fk.phi, vx_of(fk), v0);
    const BandColumns bc = columns(fits);
    d_yc.write(k, bc.y_c);
    d_w.write(k, bc.width);
    d_r2.write(k, bc.r2);
    d_rms.write(k, bc.rms);
    d_st.write(k, bc.status);
    // H with the fill stage's definition (slabs of <d>/4, exact sphere-slab volumes).
    st.bodies.x = s.x;
    st.bodies.q = s.q;
    update_sphere_positions(st);
    bed[k] = bed_height(st, cfg);
    outside[k] = fk.particle_volume > 0 ? fk.outside_volume / fk.particle_volume : 0;
    mean_width[k] = mean_band_width(fits, zc, bed[k] / 3, 2 * bed[k] / 3).mean;
    if (next < in_window.size() && in_window[next] == int64_t(k)) {
      acc.add(fk);
      h_sum += bed[k];
      h_sum2 += bed[k] * bed[k];
      ++next;
    }
  }
  snap.write("bed_height", bed, "m");
  snap.write("outside_fraction", outside, "1");
  snap.write("band/mean_width", mean_width, "m");

  // Window average and standard deviation.
  const Fields mean = acc.mean(), sd = acc.stddev();
  const h5::Group avg = f.create_group("average");
  avg.set_attr("window_begin", cfg.window_begin, "s");
  avg.set_attr("window_end", cfg.window_end, "s");
  avg.set_attr("count", int64_t(acc.count()));
  avg.write("snapshots", in_window);
  const std::vector<hsize_t> s2{ny, nz}, s3{ny, nz, 3}, s9{ny, nz, 9};
  write_array(avg, "phi", mean.phi, s2, "1");
  write_array(avg, "phi_std", sd.phi, s2, "1");
  write_array(avg, "v", mean.v, s3, "m/s");
  write_array(avg, "v_std", sd.v, s3, "m/s");
  write_array(avg, "stress", mean.stress, s9, "Pa");
  write_array(avg, "stress_std", sd.stress, s9, "Pa");
  write_array(avg, "stress_contact", mean.stress_contact, s9, "Pa");
  write_array(avg, "stress_contact_std", sd.stress_contact, s9, "Pa");
  write_array(avg, "stress_kinetic", mean.stress_kinetic, s9, "Pa");
  write_array(avg, "stress_kinetic_std", sd.stress_kinetic, s9, "Pa");
  write_array(avg, "pressure", mean.pressure, s2, "Pa");
  write_array(avg, "pressure_std", sd.pressure, s2, "Pa");
  avg.write("phi_z", row_mean_phi(g, mean.phi), "1");
  const Scalar nw = Scalar(acc.count());
  const Scalar H = h_sum / nw;  // window mean of the snapshots' bed heights
  avg.set_attr("bed_height", H, "m");
  avg.set_attr("bed_height_std", std::sqrt(std::max(Scalar(0), h_sum2 / nw - H * H)), "m");
  const std::vector<BandFit> fits = fit_band(yc, g.nz, mean.phi, vx_of(mean), v0);
  const BandColumns bc = columns(fits);
  const h5::Group band = avg.create_group("band");
  band.write("y_c", bc.y_c, "m");
  band.write("width", bc.width, "m");
  band.write("r2", bc.r2, "1");
  band.write("rms", bc.rms, "1");
  band.write("status", bc.status);
  const BandWidth mw = mean_band_width(fits, zc, H / 3, 2 * H / 3);
  band.set_attr("z_lo", H / 3, "m");
  band.set_attr("z_hi", 2 * H / 3, "m");
  band.set_attr("mean_width", mw.mean, "m");
  band.set_attr("mean_width_std", mw.stddev, "m");
  band.set_attr("rows", int64_t(mw.rows));
  band.set_attr("phi_min", BandFitOptions{}.phi_min);
  band.set_attr("v0", v0, "m/s");
  out.commit();

  std::printf(
      "lsc-coarsegrain: %zu snapshots (%zu in [%g, %g] s), grid %d x %d cells of %.4g x %.4g mm, "
      "H = %.4g m, middle-layer band width W = %.4g m (%d rows), %.2f s\n",
      n, acc.count(), cfg.window_begin, cfg.window_end, g.ny, g.nz, g.hy * 1e3, g.hz * 1e3, H,
      mw.mean, mw.rows, omp_get_wtime() - t_start);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-coarsegrain", run, argc, argv); }
