#include "libcommon/analysis/voronoi.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

namespace lsc {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<long, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
using RT = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb>>;

// A convex polyhedron as planar polygons, each counter-clockwise seen from outside.
using Polygon = std::vector<Vec3>;
using Polyhedron = std::vector<Polygon>;

// The axis-aligned box [a, b] as six outward-oriented quads.
Polyhedron box_polyhedron(const Vec3& a, const Vec3& b) {
  auto c = [&](int i, int j, int k) { return Vec3(i ? b.x() : a.x(), j ? b.y() : a.y(), k ? b.z() : a.z()); };
  return {{c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)}, {c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)},
          {c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)}, {c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)},
          {c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)}, {c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)}};
}

// Keep the part of P in the half-space n.x <= d (Sutherland-Hodgman on each
// face, then close the hole with the cap polygon lying in the plane).
void clip(Polyhedron& P, const Vec3& n, Scalar d) {
  const auto outside = [&](const Polygon& f) {
    return std::any_of(f.begin(), f.end(), [&](const Vec3& p) { return n.dot(p) > d; });
  };
  if (std::none_of(P.begin(), P.end(), outside)) return;  // plane misses the polyhedron
  Polyhedron out;
  Polygon cap;
  for (const Polygon& f : P) {
    Polygon g;
    for (std::size_t k = 0; k < f.size(); ++k) {
      const Vec3& p = f[k];
      const Vec3& q = f[(k + 1) % f.size()];
      const Scalar sp = n.dot(p) - d, sq = n.dot(q) - d;
      if (sp <= 0) g.push_back(p);
      if ((sp <= 0) == (sq <= 0)) continue;
      // Edge crossing the plane: interpolate from the inside end, so the two
      // faces sharing this edge get bitwise the same point.
      const bool p_in = sp <= 0;
      const Vec3& a = p_in ? p : q;
      const Vec3& b = p_in ? q : p;
      const Scalar sa = p_in ? sp : sq, sb = p_in ? sq : sp;
      const Vec3 x = a + (b - a) * (sa / (sa - sb));
      g.push_back(x);
      cap.push_back(x);
    }
    if (g.size() >= 3) out.push_back(std::move(g));
  }
  if (cap.size() >= 3) {
    // Order the cap counter-clockwise about n (outward: the removed side).
    Vec3 centre = Vec3::Zero();
    for (const Vec3& x : cap) centre += x;
    centre /= Scalar(cap.size());
    const Vec3 u = n.unitOrthogonal(), w = n.normalized().cross(u);
    std::vector<std::pair<Scalar, Vec3>> ang;
    for (const Vec3& x : cap) ang.emplace_back(std::atan2((x - centre).dot(w), (x - centre).dot(u)), x);
    std::sort(ang.begin(), ang.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    for (std::size_t k = 0; k < cap.size(); ++k) cap[k] = ang[k].second;
    out.push_back(std::move(cap));
  }
  P = std::move(out);
}

// Volume by the divergence theorem: signed tetrahedra from a reference point
// to a fan triangulation of every face.
Scalar volume(const Polyhedron& P) {
  if (P.empty()) return 0;
  const Vec3 o = P.front().front();
  Scalar v = 0;
  for (const Polygon& f : P)
    for (std::size_t k = 1; k + 1 < f.size(); ++k) v += (f[0] - o).dot((f[k] - o).cross(f[k + 1] - o));
  return v / 6;
}

// Weighted points (weight r^2): the originals first (index = sphere), then
// their images shifted by whole periods (up to kmax of them per axis) that
// land inside the start region slo .. shi.
struct WeightedPoints {
  std::vector<Vec3> pos;
  std::vector<Scalar> wt;
};
WeightedPoints with_images(const std::vector<Vec3>& c, const std::vector<Scalar>& r, const Vec3& L,
                           const Vec3& slo, const Vec3& shi, const std::array<int, 3>& kmax) {
  WeightedPoints w{c, {}};
  for (Scalar x : r) w.wt.push_back(x * x);
  for (int kx = -kmax[0]; kx <= kmax[0]; ++kx)
    for (int ky = -kmax[1]; ky <= kmax[1]; ++ky)
      for (int kz = -kmax[2]; kz <= kmax[2]; ++kz) {
        if (kx == 0 && ky == 0 && kz == 0) continue;
        const Vec3 s(kx * L.x(), ky * L.y(), kz * L.z());
        for (std::size_t i = 0; i < c.size(); ++i) {
          const Vec3 p = c[i] + s;
          if (((p - slo).array() < 0).any() || ((shi - p).array() < 0).any()) continue;
          w.pos.push_back(p);
          w.wt.push_back(r[i] * r[i]);
        }
      }
  return w;
}

// Power-diagram neighbours (indices into w) of each of the first n points;
// hidden[i] when point i has an empty cell. Serial: CGAL marks cells.
void power_neighbours(const WeightedPoints& w, long n, const Vec3& slo, const Vec3& shi, Scalar rmax,
                      std::vector<std::vector<long>>& nb, std::vector<char>& hidden) {
  std::vector<std::pair<RT::Weighted_point, long>> pts;
  for (std::size_t j = 0; j < w.pos.size(); ++j)
    pts.emplace_back(RT::Weighted_point(K::Point_3(w.pos[j].x(), w.pos[j].y(), w.pos[j].z()), w.wt[j]),
                     long(j));
  // Eight far weightless corner points keep the triangulation 3-D for any
  // input; their cells lie far outside the start region, so they never clip.
  const Vec3 mid = (slo + shi) / 2;
  const Scalar far = 4 * ((shi - slo).norm() + rmax);
  for (int k = 0; k < 8; ++k)
    pts.emplace_back(
        RT::Weighted_point(K::Point_3(mid.x() + (k & 1 ? far : -far), mid.y() + (k & 2 ? far : -far),
                                      mid.z() + (k & 4 ? far : -far)),
                           0.0),
        -1L);
  RT rt(pts.begin(), pts.end());
  std::vector<RT::Vertex_handle> vh(n);
  for (RT::Vertex_handle v : rt.finite_vertex_handles())
    if (v->info() >= 0 && v->info() < n) vh[v->info()] = v;
  nb.assign(n, {});
  hidden.assign(n, 0);
  for (long i = 0; i < n; ++i) {
    if (vh[i] == RT::Vertex_handle()) {
      hidden[i] = 1;
      continue;
    }
    std::vector<RT::Vertex_handle> adj;
    rt.finite_adjacent_vertices(vh[i], std::back_inserter(adj));
    for (RT::Vertex_handle v : adj)
      if (v->info() >= 0) nb[i].push_back(v->info());
  }
}

// The cell of sphere i at centre ci, in coordinates centred on it: the start
// region cut by the radical plane with each neighbour j (power
// |y|^2 - w_i <= |y - e|^2 - w_j), nearest planes first, so the later ones
// mostly miss.
Polyhedron laguerre_cell(const WeightedPoints& w, long i, const Vec3& ci, const std::vector<long>& nb,
                         const Vec3& slo, const Vec3& shi) {
  std::vector<std::pair<Scalar, long>> planes;
  for (long j : nb) {
    const Vec3 e = w.pos[j] - ci;
    planes.emplace_back((e.squaredNorm() + w.wt[i] - w.wt[j]) / (2 * e.norm()), j);
  }
  std::sort(planes.begin(), planes.end());
  Polyhedron P = box_polyhedron(slo - ci, shi - ci);
  for (const auto& pl : planes) {
    const Vec3 e = w.pos[pl.second] - ci;
    clip(P, e, (e.squaredNorm() + w.wt[i] - w.wt[pl.second]) / 2);
  }
  return P;
}

// One try with periodic images within `margin` of the periodic faces.
// Returns false if some cell could be cut by an image left out.
bool try_margin(const std::vector<Vec3>& c, const std::vector<Scalar>& r, const Vec3& lo, const Vec3& hi,
                const std::array<bool, 3>& periodic, Scalar margin, std::vector<Scalar>& vol) {
  const long n = long(c.size());
  const Vec3 L = hi - lo;
  Scalar rmax = 0;
  for (Scalar x : r) rmax = std::max(rmax, x);
  // Start region: the box, widened by the margin on periodic axes.
  Vec3 slo = lo, shi = hi;
  std::array<int, 3> kmax{0, 0, 0};
  for (int a = 0; a < 3; ++a)
    if (periodic[a]) slo[a] -= margin, shi[a] += margin, kmax[a] = int(std::ceil(margin / L[a]));
  const WeightedPoints w = with_images(c, r, L, slo, shi, kmax);
  std::vector<std::vector<long>> nb;
  std::vector<char> hidden;
  power_neighbours(w, n, slo, shi, rmax, nb, hidden);
  vol.assign(n, 0);
  int bad = 0;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : bad)
  for (long i = 0; i < n; ++i) {
    if (hidden[i]) continue;
    const Polyhedron P = laguerre_cell(w, i, c[i], nb[i], slo, shi);
    // An image left out (beyond the margin, radius <= rmax) cannot cut the
    // cell if at every vertex its least power exceeds sphere i's power.
    for (const Polygon& f : P)
      for (const Vec3& y : f)
        for (int a = 0; a < 3; ++a) {
          if (!periodic[a]) continue;
          const Scalar x = c[i][a] + y[a];
          const Scalar dist = std::min(x - slo[a], shi[a] - x);
          if (dist <= 0 || dist * dist - rmax * rmax < y.squaredNorm() - w.wt[i]) ++bad;
        }
    vol[i] = volume(P);
  }
  return bad == 0;
}

}  // namespace

std::vector<Scalar> laguerre_cell_volumes(const std::vector<Vec3>& centres, const std::vector<Scalar>& radii,
                                          const Vec3& lo, const Vec3& hi,
                                          const std::array<bool, 3>& periodic) {
  if (centres.size() != radii.size())
    throw Error("laguerre_cell_volumes: " + std::to_string(centres.size()) + " centres but " +
                std::to_string(radii.size()) + " radii");
  if (!lo.allFinite() || !hi.allFinite() || !((hi - lo).array() > 0).all())
    throw Error("laguerre_cell_volumes: box bounds must be finite with lo < hi on every axis");
  const Vec3 L = hi - lo;
  std::vector<Vec3> c(centres);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c[i].allFinite() || !std::isfinite(radii[i]))
      throw Error("laguerre_cell_volumes: sphere " + std::to_string(i) +
                  " has a non-finite centre or radius");
    if (radii[i] < 0)
      throw Error("laguerre_cell_volumes: sphere " + std::to_string(i) + " has a negative radius");
    for (int a = 0; a < 3; ++a) {
      if (periodic[a]) {
        c[i][a] = lo[a] + std::fmod(c[i][a] - lo[a], L[a]);  // wrap into [lo, hi)
        if (c[i][a] < lo[a]) c[i][a] += L[a];
        if (c[i][a] >= hi[a]) c[i][a] = lo[a];
      } else if (c[i][a] < lo[a] || c[i][a] > hi[a]) {
        throw Error("laguerre_cell_volumes: sphere " + std::to_string(i) + " lies outside the box on axis " +
                    std::to_string(a));
      }
    }
  }
  if (c.empty()) return {};

  // Images within a few spacings/diameters first; double the margin until no
  // cell can see a missing image. This ends: each cell lies within L/2 of its
  // centre along a periodic axis (its own images bound it).
  Scalar rmax = 0;
  for (Scalar x : radii) rmax = std::max(rmax, x);
  Scalar margin = 2 * std::max(std::cbrt(L.prod() / Scalar(c.size())), 2 * rmax);
  std::vector<Scalar> vol;
  while (!try_margin(c, radii, lo, hi, periodic, margin, vol)) margin *= 2;
  return vol;
}

}  // namespace lsc
