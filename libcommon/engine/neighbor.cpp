#include "libcommon/engine/neighbor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace lsc {

Vec3 minimum_image(const Vec3& dx, const Domain& d) {
  Vec3 r = dx;
  const Vec3 len = d.length();
  for (int a = 0; a < 3; ++a)
    if (d.periodic[a]) r[a] -= len[a] * std::nearbyint(r[a] / len[a]);
  return r;
}

namespace {

bool excluded(const State& s, int32_t i, int32_t j) {
  const int32_t bi = s.spheres.body[i], bj = s.spheres.body[j];
  // Spheres of one body never interact; neither do two wall spheres.
  return bi == bj || (s.bodies.kinematic[bi] && s.bodies.kinematic[bj]);
}

// Linked cells over the domain; coordinates on open axes are clamped into
// the outer cells, on periodic axes wrapped.
struct CellGrid {
  std::array<int, 3> n{1, 1, 1};
  Vec3 lo, len, inv;
  std::array<bool, 3> periodic;
  std::vector<int32_t> start;  // CSR over cells
  std::vector<int32_t> items;

  CellGrid(const State& s, Scalar cell_size) {
    lo = s.domain.lo;
    len = s.domain.length();
    periodic = s.domain.periodic;
    const std::size_t ns = s.num_spheres();
    // Cells no smaller than the cutoff, and not many more cells than
    // spheres (a sparse scene in a large box would waste memory).
    for (;; cell_size *= 1.25) {
      std::size_t total = 1;
      for (int a = 0; a < 3; ++a) {
        n[a] = std::max(1, static_cast<int>(std::floor(len[a] / cell_size)));
        total *= n[a];
      }
      if (total <= 4 * ns + 64) break;
    }
    for (int a = 0; a < 3; ++a) inv[a] = n[a] / len[a];
    std::vector<int32_t> cell(ns);
    start.assign(static_cast<std::size_t>(n[0]) * n[1] * n[2] + 1, 0);
    for (std::size_t i = 0; i < ns; ++i) {
      cell[i] = index(coords(s.spheres.x[i]));
      ++start[cell[i] + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    items.resize(ns);
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < ns; ++i) items[fill[cell[i]]++] = static_cast<int32_t>(i);
  }
  std::array<int, 3> coords(const Vec3& x) const {
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a) {
      int k = static_cast<int>(std::floor((x[a] - lo[a]) * inv[a]));
      if (periodic[a]) {
        k %= n[a];
        if (k < 0) k += n[a];
      } else {
        k = std::clamp(k, 0, n[a] - 1);
      }
      c[a] = k;
    }
    return c;
  }
  int32_t index(const std::array<int, 3>& c) const { return (c[2] * n[1] + c[1]) * n[0] + c[0]; }
  // The distinct neighbour cells of cell c (itself included).
  template <class Fn>
  void for_neighbors(const std::array<int, 3>& c, Fn&& fn) const {
    std::array<std::array<int, 3>, 3> k;
    std::array<int, 3> m;
    for (int a = 0; a < 3; ++a) {
      m[a] = 0;
      for (int d = -1; d <= 1; ++d) {
        int v = c[a] + d;
        if (periodic[a])
          v = (v % n[a] + n[a]) % n[a];
        else if (v < 0 || v >= n[a])
          continue;
        bool seen = false;
        for (int q = 0; q < m[a]; ++q) seen |= k[a][q] == v;
        if (!seen) k[a][m[a]++] = v;
      }
    }
    for (int z = 0; z < m[2]; ++z)
      for (int y = 0; y < m[1]; ++y)
        for (int x = 0; x < m[0]; ++x) fn(index({k[0][x], k[1][y], k[2][z]}));
  }
};

Scalar max_radius(const State& s) {
  Scalar r = 0;
  for (Scalar v : s.spheres.r) r = std::max(r, v);
  return r;
}

}  // namespace

bool NeighborList::moved(const std::vector<Vec3>& x, std::ptrdiff_t i0, std::ptrdiff_t i1) const {
  const Scalar limit2 = 0.25 * skin * skin;
  bool out = false;
  for (std::ptrdiff_t i = i0; i < i1; ++i) out |= (x[i] - x_at_build[i]).squaredNorm() > limit2;
  return out;
}

void NeighborList::build(const State& s) {
  const std::size_t ns = s.num_spheres();
  const Scalar rmax = max_radius(s);
  const Vec3 len = s.domain.length();
  for (int a = 0; a < 3; ++a)
    if (s.domain.periodic[a] && len[a] <= 2 * (2 * rmax + skin))
      throw Error("neighbour search: periodic length must exceed twice the cutoff 2 r_max + skin");
  const CellGrid grid(s, 2 * rmax + skin);
  const auto& x = s.spheres.x;
  const auto& r = s.spheres.r;

  // Candidate pairs of sphere i, sorted by j: (j, shift).
  auto collect = [&](int32_t i, std::vector<std::pair<int32_t, Vec3>>& out) {
    out.clear();
    grid.for_neighbors(grid.coords(x[i]), [&](int32_t c) {
      for (int32_t q = grid.start[c]; q < grid.start[c + 1]; ++q) {
        const int32_t j = grid.items[q];
        if (j <= i || excluded(s, i, j)) continue;
        const Vec3 raw = x[i] - x[j];
        const Vec3 d = minimum_image(raw, s.domain);
        const Scalar cut = r[i] + r[j] + skin;
        if (d.squaredNorm() < cut * cut) out.emplace_back(j, raw - d);
      }
    });
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  };

  std::vector<int32_t> new_row(ns + 1, 0);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ns);
  const bool parallel = n > kParallelMin;
#pragma omp parallel if (parallel)
  {
    std::vector<std::pair<int32_t, Vec3>> buf;
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      collect(static_cast<int32_t>(i), buf);
      new_row[i + 1] = static_cast<int32_t>(buf.size());
    }
  }
  std::partial_sum(new_row.begin(), new_row.end(), new_row.begin());
  const std::size_t np = static_cast<std::size_t>(new_row[ns]);
  // The pair loop indexes the pairs' Vec3 arrays as flat scalars, 3 p in int32.
  if (np > static_cast<std::size_t>(INT32_MAX / 3))
    throw Error("neighbour list: " + std::to_string(np) + " pairs, more than the engine's limit of " +
                std::to_string(INT32_MAX / 3));
  std::vector<int32_t> new_col(np), new_irow(np);
  std::vector<Vec3> new_shift(np), new_spring(np, Vec3::Zero());
  const bool have_old = row.size() == ns + 1;
#pragma omp parallel if (parallel)
  {
    std::vector<std::pair<int32_t, Vec3>> buf;
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      collect(static_cast<int32_t>(i), buf);
      int32_t p = new_row[i];
      int32_t o = have_old ? row[i] : 0;
      const int32_t oe = have_old ? row[i + 1] : 0;
      for (const auto& [j, sh] : buf) {
        new_col[p] = j;
        new_irow[p] = static_cast<int32_t>(i);
        new_shift[p] = sh;
        // History carried over by sphere index (rows are sorted by j).
        while (o < oe && col[o] < j) ++o;
        if (o < oe && col[o] == j) new_spring[p] = spring[o];
        ++p;
      }
    }
  }
  row = std::move(new_row);
  col = std::move(new_col);
  irow = std::move(new_irow);
  shift = std::move(new_shift);
  spring = std::move(new_spring);

  // Transpose by counting sort, in increasing p (deterministic).
  trow.assign(ns + 1, 0);
  for (int32_t j : col) ++trow[j + 1];
  std::partial_sum(trow.begin(), trow.end(), trow.begin());
  tpair.resize(np);
  std::vector<int32_t> fill(trow.begin(), trow.end() - 1);
  for (std::size_t p = 0; p < np; ++p) tpair[fill[col[p]]++] = static_cast<int32_t>(p);

  x_at_build = x;
  ++builds;
}

void NeighborList::import_history(const ContactHistory& h) {
  for (std::size_t k = 0; k < h.i.size(); ++k) {
    const int32_t i = h.i[k], j = h.j[k];
    if (i < 0 || static_cast<std::size_t>(i) + 1 >= row.size()) continue;
    const auto b = col.begin() + row[i], e = col.begin() + row[i + 1];
    const auto it = std::lower_bound(b, e, j);
    if (it != e && *it == j) spring[it - col.begin()] = h.spring[k];
  }
}

ContactHistory NeighborList::export_history() const {
  ContactHistory h;
  for (std::size_t i = 0; i + 1 < row.size(); ++i)
    for (int32_t p = row[i]; p < row[i + 1]; ++p)
      if (spring[p].squaredNorm() > 0) {
        h.i.push_back(static_cast<int32_t>(i));
        h.j.push_back(col[p]);
        h.spring.push_back(spring[p]);
      }
  return h;
}

std::vector<std::pair<int32_t, int32_t>> brute_force_pairs(const State& s, Scalar skin) {
  std::vector<std::pair<int32_t, int32_t>> out;
  const int32_t ns = static_cast<int32_t>(s.num_spheres());
  for (int32_t i = 0; i < ns; ++i)
    for (int32_t j = i + 1; j < ns; ++j) {
      if (excluded(s, i, j)) continue;
      const Vec3 d = minimum_image(s.spheres.x[i] - s.spheres.x[j], s.domain);
      const Scalar cut = s.spheres.r[i] + s.spheres.r[j] + skin;
      if (d.squaredNorm() < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

}  // namespace lsc
