#include "libcommon/analysis/fields_file.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/scene/shear_cell.hpp"

namespace lsc {

namespace {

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

void write_grid(const h5::Group& out, const Grid& g, const SceneConfig& cfg, Scalar cell_size) {
  const h5::Group grid = out.create_group("grid");
  grid.write("y_edges", g.y_edges(), "m");
  grid.write("z_edges", g.z_edges(), "m");
  grid.write("y_centres", g.y_centres(), "m");
  grid.write("z_centres", g.z_centres(), "m");
  grid.set_attr("x_length", g.x_length, "m");
  grid.set_attr("cell_volume", g.cell_volume(), "m^3");
  grid.set_attr("cell_size", cell_size, "m");
  grid.set_attr("method", cfg.cg_method);  // what shares a sphere and a branch among the cells
  grid.set_attr("branch", cfg.cg_branch);  // where a contact's branch vector starts
  grid.set_attr("kernel_radius", cfg.cg_method == "lucy" ? cg_kernel_radius(cfg) : 0.0, "m");
}

// The grid shape of a field's datasets: [ny][nz] or [ny][nz][components].
std::vector<hsize_t> field_shape(const FieldDescriptor& d, hsize_t ny, hsize_t nz) {
  return d.components == 1 ? std::vector<hsize_t>{ny, nz}
                           : std::vector<hsize_t>{ny, nz, hsize_t(d.components)};
}

// The per-snapshot datasets of /snapshots, written row by row: one per
// field (field_descriptors), then the band fit's columns.
struct SnapshotRows {
  std::vector<h5::RowDataset> fields;
  h5::RowDataset yc, w, r2, rms, st;
  SnapshotRows(const h5::Group& snap, hsize_t n, hsize_t ny, hsize_t nz)
      : fields(make_fields(snap, n, ny, nz)),
        yc(snap, "band/y_c", n, {nz}, "m"),
        w(snap, "band/width", n, {nz}, "m"),
        r2(snap, "band/r2", n, {nz}, "1"),
        rms(snap, "band/rms", n, {nz}, "1"),
        st(h5::RowDataset::int32(snap, "band/status", n, {nz})) {}
  static std::vector<h5::RowDataset> make_fields(const h5::Group& snap, hsize_t n, hsize_t ny, hsize_t nz) {
    std::vector<h5::RowDataset> out;
    for (const FieldDescriptor& d : field_descriptors())
      out.emplace_back(snap, d.name, n, field_shape(d, ny, nz), d.units);
    return out;
  }
  void write(hsize_t k, const Fields& f, const BandColumns& bc) const {
    for (std::size_t i = 0; i < fields.size(); ++i) fields[i].write(k, f.*field_descriptors()[i].values);
    yc.write(k, bc.y_c);
    w.write(k, bc.width);
    r2.write(k, bc.r2);
    rms.write(k, bc.rms);
    st.write(k, bc.status);
  }
  // Writes what the datasets still cache; throws if that fails.
  void close() {
    for (h5::RowDataset& d : fields) d.close();
    for (h5::RowDataset* d : {&yc, &w, &r2, &rms, &st}) d->close();
  }
};

// /average: the window mean and standard deviation of every field, the bed
// height H (window mean of the snapshots') and the band fit of the mean.
BandWidth write_average(const h5::Group& out, const Grid& g, const SceneConfig& cfg,
                        const std::vector<int64_t>& in_window, const FieldsAccumulator& acc, Scalar H,
                        Scalar H_std) {
  const Fields mean = acc.mean(), sd = acc.stddev();
  const hsize_t ny = hsize_t(g.ny), nz = hsize_t(g.nz);
  const h5::Group avg = out.create_group("average");
  avg.set_attr("window_begin", cfg.window_begin, "s");
  avg.set_attr("window_end", cfg.window_end, "s");
  avg.set_attr("count", int64_t(acc.count()));
  avg.write("snapshots", in_window);
  for (const FieldDescriptor& d : field_descriptors()) {
    avg.write(d.name, mean.*d.values, field_shape(d, ny, nz), d.units);
    avg.write(std::string(d.name) + "_std", sd.*d.values, field_shape(d, ny, nz), d.units);
  }
  avg.write("phi_z", row_mean_phi(g, mean.phi), "1");
  avg.set_attr("bed_height", H, "m");
  avg.set_attr("bed_height_std", H_std, "m");
  const std::vector<BandFit> fits = fit_band_rows(g, mean, cfg.shear_speed);
  const BandColumns bc = columns(fits);
  const h5::Group band = avg.create_group("band");
  band.write("y_c", bc.y_c, "m");
  band.write("width", bc.width, "m");
  band.write("r2", bc.r2, "1");
  band.write("rms", bc.rms, "1");
  band.write("status", bc.status);
  const BandWidth mw = middle_band_width(g, fits, H);
  band.set_attr("z_lo", H / 3, "m");
  band.set_attr("z_hi", 2 * H / 3, "m");
  band.set_attr("mean_width", mw.mean, "m");
  band.set_attr("mean_width_std", mw.stddev, "m");
  band.set_attr("rows", int64_t(mw.rows));
  band.set_attr("phi_min", BandFitOptions{}.phi_min);
  band.set_attr("v0", cfg.shear_speed, "m/s");
  return mw;
}

}  // namespace

void resolve_window(SceneConfig& cfg, const h5::File& snapshots, const SnapshotReader& reader,
                    const std::string& where) {
  if (!cfg.window_from_run) return;
  const bool stopped = snapshots.exists("final") && snapshots.open_group("final").has_attr("steady_from");
  const Scalar steady_from = stopped ? snapshots.open_group("final").attr_double("steady_from") : kNaN;
  const RunWindow w = run_window(reader.times(), reader.series(), cfg, steady_from, where);
  cfg.window_from_run = false;
  cfg.window_begin = w.begin;
  cfg.window_end = w.end;
  std::printf("%s: coarsegrain.window = \"run\": [%.6g, %.6g] s, %s\n", where.c_str(), w.begin, w.end,
              w.rule.c_str());
}

std::string describe_window(const std::vector<Scalar>& times, const std::vector<int64_t>& in_window) {
  if (in_window.empty()) return "none of " + std::to_string(times.size());
  std::string out = fmt::format("#{}-#{} of {} (t = {:.6g}-{:.6g} s)", in_window.front(), in_window.back(),
                                times.size(), times[in_window.front()], times[in_window.back()]);
  // A gap (a fill carried from another machine keeps no snapshots before
  // its checkpoint): the longest step between the window's snapshots, where
  // it exceeds 1.5 of the median.
  std::vector<Scalar> steps;
  for (std::size_t k = 1; k < in_window.size(); ++k)
    steps.push_back(times[in_window[k]] - times[in_window[k - 1]]);
  if (steps.size() < 2) return out;
  const auto longest = std::max_element(steps.begin(), steps.end());
  std::vector<Scalar> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  if (*longest > 1.5 * sorted[sorted.size() / 2]) {
    const std::size_t k = static_cast<std::size_t>(longest - steps.begin());
    out += fmt::format(", with no snapshots between t = {:.6g} and {:.6g} s", times[in_window[k]],
                       times[in_window[k + 1]]);
  }
  return out;
}

FieldsSetup setup_fields(const SnapshotReader& reader, const SceneConfig& cfg, const std::string& input) {
  if (reader.size() == 0) throw Error(input + ": /snapshots: no snapshots");
  FieldsSetup s;
  s.in_window = window_snapshots(reader.times(), cfg, input);
  // The grid from the first snapshot (the filled state).
  s.statics = reader.initial();
  {
    const Snapshot s0 = reader.read(0);
    s.statics.bodies.x = s0.x;
    s.statics.bodies.q = s0.q;
    update_sphere_positions(s.statics);
  }
  s.cell_size = default_cell_size(cfg);
  s.grid = default_grid(s.statics, cfg, s.cell_size);
  return s;
}

FieldsSummary write_fields(const h5::Group& out, const SnapshotReader& reader, const SceneConfig& cfg,
                           const FieldsSetup& setup) {
  const Grid& g = setup.grid;
  const std::vector<int64_t>& in_window = setup.in_window;
  State st = setup.statics;
  const CoarseGrainer cg(st, g, cg_method(cfg), cg_kernel_radius(cfg), cg_branch(cfg));
  const std::size_t n = reader.size();
  write_grid(out, g, cfg, setup.cell_size);
  const h5::Group snap = out.create_group("snapshots");
  snap.write("time", reader.times(), "s");
  snap.write("step", reader.steps());
  SnapshotRows rows(snap, hsize_t(n), hsize_t(g.ny), hsize_t(g.nz));
  std::vector<Scalar> bed(n), outside(n), mean_width(n);
  Scalar h_sum = 0, h_sum2 = 0;
  FieldsAccumulator acc;
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Snapshot s = reader.read(k);
    const Fields fk = cg.compute(s.x, s.v, s.w, s.q, s.contacts);
    const std::vector<BandFit> fits = fit_band_rows(g, fk, cfg.shear_speed);
    rows.write(k, fk, columns(fits));
    // H with the fill stage's definition (slabs of <d>/4, exact sphere-slab volumes).
    st.bodies.x = s.x;
    st.bodies.q = s.q;
    update_sphere_positions(st);
    bed[k] = bed_height(st, cfg);
    outside[k] = fk.particle_volume > 0 ? fk.outside_volume / fk.particle_volume : 0;
    mean_width[k] = middle_band_width(g, fits, bed[k]).mean;
    if (next < in_window.size() && in_window[next] == int64_t(k)) {
      acc.add(fk);
      h_sum += bed[k];
      h_sum2 += bed[k] * bed[k];
      ++next;
    }
  }
  rows.close();
  snap.write("bed_height", bed, "m");
  snap.write("outside_fraction", outside, "1");
  snap.write("band/mean_width", mean_width, "m");
  const Scalar nw = Scalar(acc.count());
  const Scalar H = h_sum / nw;  // window mean of the snapshots' bed heights
  const Scalar H_std = std::sqrt(std::max(Scalar(0), h_sum2 / nw - H * H));
  const BandWidth mw = write_average(out, g, cfg, in_window, acc, H, H_std);
  return {acc.count(), H, mw};
}

}  // namespace lsc
