#include "libcommon/analysis/shear_monitor.hpp"

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/scene/shear_cell.hpp"

namespace lsc {

void ShearMonitor::add_file(const std::string& path) {
  const h5::File f = open_checked(path, "snapshots");
  const SnapshotReader r(f);
  std::size_t& done = added_[path];
  if (done >= r.size()) return;
  const State statics = r.initial();
  for (; done < r.size(); ++done) add(statics, r.read(done));
}

// As lsc-coarsegrain (setup_fields, write_fields) and lsc-profiles
// (set_geometry): the grid of the first snapshot, H its bed height.
std::unique_ptr<ShearMonitor::Geometry> ShearMonitor::geometry(const State& statics,
                                                               const Snapshot& s) const {
  auto g = std::make_unique<Geometry>();
  g->st = statics;
  g->st.bodies.x = s.x;
  g->st.bodies.q = s.q;
  update_sphere_positions(g->st);
  g->grid = default_grid(g->st, cfg_, default_cell_size(cfg_));
  g->cg = std::make_unique<CoarseGrainer>(g->st, g->grid, cg_method(cfg_), cg_kernel_radius(cfg_),
                                          cg_branch(cfg_));
  const Scalar H = bed_height(g->st, cfg_);
  const std::string why = "the stop rule (shear.stop_steady_strain) watches positions A and B: ";
  if (!(std::isfinite(H) && H > 0)) throw Error(why + "the bed has no height");
  const std::vector<Scalar> ye = g->grid.y_edges();
  g->bed = bed_geometry(H, g->grid.z_edges());
  if (g->bed.middle.count == 0) throw Error(why + "the middle layer lies outside the grid");
  try {
    g->A = make_column(ye, cfg_.position_a, cfg_.column_width);
    g->Bm = make_column(ye, -cfg_.position_b, cfg_.column_width);
    g->Bp = make_column(ye, cfg_.position_b, cfg_.column_width);
  } catch (const Error& e) {
    throw Error(why + "profiles.position_a/_b, column_width: " + e.what());
  }
  return g;
}

void ShearMonitor::check(const State& s) const {
  Snapshot snap;
  snap.x = s.bodies.x;
  snap.q = s.bodies.q;
  geometry(s, snap);
}

void ShearMonitor::add(const State& statics, const Snapshot& s) {
  if (!g_) g_ = geometry(statics, s);
  Geometry& g = *g_;
  const Fields f = g.cg->compute(s.x, s.v, s.w, s.q, s.contacts);
  g.st.bodies.x = s.x;
  g.st.bodies.q = s.q;
  update_sphere_positions(g.st);
  const FieldsFrame frame{f.pressure, f.phi, f.stress, s.x, s.q};
  const int nz = g.grid.nz;
  const PositionSample a = sample_position(frame, nz, g.A, g.bed, g.st);
  const PositionSample b =
      union_of(sample_position(frame, nz, g.Bm, g.bed, g.st), sample_position(frame, nz, g.Bp, g.bed, g.st));
  time.push_back(s.time);
  pressure_A.push_back(a.pressure);
  pressure_B.push_back(b.pressure);
  for (int j = 0; j < 3; ++j) {
    slice_A[j].push_back(a.slice_pressure[j]);
    slice_B[j].push_back(b.slice_pressure[j]);
  }
  theta_x_A.push_back(a.theta_x);
  theta_x_B.push_back(b.theta_x);
  band_width.push_back(
      middle_band_width(g.grid, fit_band_rows(g.grid, f, cfg_.shear_speed), bed_height(g.st, cfg_)).mean);
}

void ShearMonitor::add_to(SteadyState& s) const {
  s.add("pressure_A", time, pressure_A);
  s.add("pressure_B", time, pressure_B);
  add_differences(s, time, pressure_A, pressure_B, slice_A, slice_B);
  s.add("band_width", time, band_width);
  if (cfg_.particle().elongated()) {
    s.add("theta_x_A", time, theta_x_A);
    s.add("theta_x_B", time, theta_x_B);
  }
}

}  // namespace lsc
