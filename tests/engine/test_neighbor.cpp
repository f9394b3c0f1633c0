// The Verlet list equals a brute-force all-pairs search, across the
// periodic boundary and after bodies wrap.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "libcommon/engine/simulation.hpp"
#include "scenes.hpp"

using namespace lsc;
using lsc::test::random_gas;

namespace {
std::set<std::pair<int32_t, int32_t>> list_pairs(const NeighborList& nl) {
  std::set<std::pair<int32_t, int32_t>> out;
  for (std::size_t i = 0; i + 1 < nl.row.size(); ++i)
    for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p) out.emplace(static_cast<int32_t>(i), nl.col[p]);
  return out;
}
}  // namespace

TEST(NeighborList, EqualsBruteForceWithPeriodicImages) {
  for (int ar : {1, 3}) {
    State s = random_gas(120, ar, 1e-3, 7e-3, 0.5, 10 + ar, {true, false, true});
    NeighborList nl;
    nl.skin = 0.3e-3;
    nl.build(s);
    const auto bf = brute_force_pairs(s, nl.skin);
    const std::set<std::pair<int32_t, int32_t>> expected(bf.begin(), bf.end());
    EXPECT_EQ(list_pairs(nl), expected);
    // Each pair's shift is whole periods on the periodic axes (to
    // rounding) and gives the nearest image; some pairs cross a periodic
    // boundary.
    const Vec3 len = s.domain.length();
    int crossing = 0;
    for (std::size_t i = 0; i + 1 < nl.row.size(); ++i)
      for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p) {
        const Vec3 raw = s.spheres.x[i] - s.spheres.x[nl.col[p]], sh = nl.shift[p];
        for (int a = 0; a < 3; ++a) {
          const double k = std::round(raw[a] / len[a]);
          EXPECT_NEAR(sh[a], s.domain.periodic[a] ? k * len[a] : 0.0, 1e-15) << "pair " << p << " axis " << a;
          if (s.domain.periodic[a]) EXPECT_LE(std::abs((raw - sh)[a]), 0.5 * len[a] + 1e-15);
        }
        crossing += sh.norm() > 0;
      }
    EXPECT_GT(crossing, 0);
    // Spheres of one body never appear.
    for (std::size_t i = 0; i + 1 < nl.row.size(); ++i)
      for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p)
        EXPECT_NE(s.spheres.body[i], s.spheres.body[nl.col[p]]);
  }
}

TEST(NeighborList, HoldsEveryTouchingPairWhileBodiesMoveAndWrap) {
  State s = random_gas(150, 2, 1e-3, 7e-3, 1.0, 21);
  s.gravity = Vec3::Zero();
  Simulation sim(s, 2e-7, 0.2e-3);
  const int64_t builds0 = sim.neighbors().builds;
  for (int n = 0; n < 40; ++n) {
    sim.run(250);
    const auto touching = brute_force_pairs(s, 0.0);
    const auto listed = list_pairs(sim.neighbors());
    for (const auto& pr : touching) EXPECT_TRUE(listed.count(pr)) << pr.first << "," << pr.second;
  }
  EXPECT_GT(sim.neighbors().builds, builds0 + 3);  // the list was rebuilt on the way
  // Bodies were wrapped back into the box at rebuilds.
  for (const Vec3& x : s.bodies.x)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(x[a], s.domain.lo[a] - 1e-3);
      EXPECT_LT(x[a], s.domain.hi[a] + 1e-3);
    }
}

TEST(NeighborList, HistorySurvivesRebuildAndImport) {
  State s = random_gas(100, 1, 1e-3, 6e-3, 0.5, 31);
  NeighborList nl;
  nl.skin = 0.3e-3;
  nl.build(s);
  for (std::size_t p = 0; p < nl.num_pairs(); ++p) nl.spring[p] = Vec3(p, 0, 1);
  const ContactHistory h = nl.export_history();
  nl.build(s);  // same positions: every spring kept
  for (std::size_t p = 0; p < nl.num_pairs(); ++p) EXPECT_EQ(nl.spring[p], Vec3(p, 0, 1));
  NeighborList fresh;
  fresh.skin = 0.3e-3;
  fresh.build(s);
  fresh.import_history(h);
  EXPECT_EQ(fresh.spring, nl.spring);
}
