#include "libcommon/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "libcommon/coarsegrain.hpp"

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

}  // namespace lsc
