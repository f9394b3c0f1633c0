// Neighbour search: linked cells build a Verlet half list with a skin; the
// list is rebuilt only when a sphere has moved more than half the skin. The
// contact history (Mindlin springs) lives in the list, one slot per pair,
// and is carried over on every rebuild by matching sphere indices.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "libcommon/engine/state.hpp"

namespace lsc {

// Loops of the engine over fewer items than this run on one thread: forking
// would cost more than the work, and oversubscribed threads spin for whole
// time slices at each barrier.
inline constexpr std::ptrdiff_t kParallelMin = 512;

struct NeighborList {
  Scalar skin = 0;
  // Pair p = (i, j) with i < j, rows in CSR: pairs of sphere i are
  // row[i] .. row[i+1]-1, sorted by j.
  std::vector<int32_t> row;
  std::vector<int32_t> col;
  std::vector<int32_t> irow;  // the row (first member i) of each pair
  std::vector<Vec3> shift;    // periodic image: the pair uses x_j + shift
  std::vector<Vec3> spring;   // Mindlin spring of the pair (zero when not touching)
  // Transpose: the pairs in which sphere j is the second member are
  // tpair[trow[j]] .. tpair[trow[j+1]-1], in increasing p.
  std::vector<int32_t> trow;
  std::vector<int32_t> tpair;
  std::vector<Vec3> x_at_build;
  int64_t builds = 0;

  std::size_t num_pairs() const { return col.size(); }
  // True when one of the spheres [i0, i1) at x moved more than skin/2
  // since the last build.
  bool moved(const std::vector<Vec3>& x, std::ptrdiff_t i0, std::ptrdiff_t i1) const;
  // Builds the list for the spheres of `s` (positions must be current),
  // keeping the springs of pairs already in the list.
  void build(const State& s);
  // Seeds the springs from a stored history (after the first build).
  void import_history(const ContactHistory& h);
  // Exports the non-zero springs.
  ContactHistory export_history() const;
};

// All pairs within the cutoff r_i + r_j + skin by brute force (for tests):
// pairs (i, j, i < j) with the same exclusions as the list.
std::vector<std::pair<int32_t, int32_t>> brute_force_pairs(const State& s, Scalar skin);

// The minimum-image separation x_i - x_j on the periodic axes of d.
Vec3 minimum_image(const Vec3& dx, const Domain& d);

}  // namespace lsc
