// The state's reordering: bodies permuted with their spheres and contact
// history, and the physics unchanged by it.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include "libcommon/engine/simulation.hpp"
#include "scenes.hpp"

using namespace lsc;

namespace {

// A dense rod gas with two wall spheres, run until it has live springs.
State rods_with_history() {
  State s = test::random_gas(60, 3, 0.01, 0.05, 0.5, 11);
  s.material.damping = 0;
  add_wall_sphere(s, Vec3(0.025, 0.025, 0.01), 0.006, Vec3(0.1, 0, 0));
  add_wall_sphere(s, Vec3(0.01, 0.04, 0.035), 0.006, Vec3(0, -0.1, 0));
  Simulation sim(s, 2e-6, 0.002);
  sim.run(3000);
  sim.store_history();
  return s;
}

std::vector<int32_t> shuffled(std::size_t n, unsigned seed) {
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  return order;
}

}  // namespace

TEST(State, PermuteBodiesMovesSpheresAndHistoryWithTheirBodies) {
  const State a = rods_with_history();
  ASSERT_GT(a.history.i.size(), 20u) << "the scene needs live springs, has " << a.history.i.size();
  const std::vector<int32_t> order = shuffled(a.num_bodies(), 3);
  State b = a;
  permute_bodies(b, order);
  ASSERT_EQ(b.num_bodies(), a.num_bodies());
  ASSERT_EQ(b.num_spheres(), a.num_spheres());
  // Old sphere index of each new sphere, from the bodies' sphere ranges.
  std::vector<int32_t> old_sphere;
  for (std::size_t k = 0; k < b.num_bodies(); ++k) {
    const int32_t o = order[k];
    EXPECT_EQ(b.bodies.x[k], a.bodies.x[o]);
    EXPECT_EQ(b.bodies.v[k], a.bodies.v[o]);
    EXPECT_EQ(b.bodies.w[k], a.bodies.w[o]);
    EXPECT_EQ(b.bodies.q[k].coeffs(), a.bodies.q[o].coeffs());
    EXPECT_EQ(b.bodies.mass[k], a.bodies.mass[o]);
    EXPECT_EQ(b.bodies.kinematic[k], a.bodies.kinematic[o]);
    ASSERT_EQ(b.bodies.count[k], a.bodies.count[o]);
    ASSERT_EQ(b.bodies.first[k], static_cast<int32_t>(old_sphere.size()));
    for (int32_t m = 0; m < a.bodies.count[o]; ++m) {
      const int32_t i = b.bodies.first[k] + m, oi = a.bodies.first[o] + m;
      EXPECT_EQ(b.spheres.body[i], static_cast<int32_t>(k));
      EXPECT_EQ(b.spheres.x[i], a.spheres.x[oi]);
      EXPECT_EQ(b.spheres.r[i], a.spheres.r[oi]);
      EXPECT_EQ(b.spheres.offset[i], a.spheres.offset[oi]);
      old_sphere.push_back(oi);
    }
  }
  // Every spring is found under the old pair, turned where i and j swapped.
  std::map<std::pair<int32_t, int32_t>, Vec3> old_springs;
  for (std::size_t c = 0; c < a.history.i.size(); ++c)
    old_springs[{a.history.i[c], a.history.j[c]}] = a.history.spring[c];
  ASSERT_EQ(b.history.i.size(), a.history.i.size());
  int swapped = 0;
  for (std::size_t c = 0; c < b.history.i.size(); ++c) {
    const int32_t i = b.history.i[c], j = b.history.j[c];
    ASSERT_LT(i, j);
    const int32_t oi = old_sphere[i], oj = old_sphere[j];
    const bool swap = oi > oj;
    swapped += swap;
    const auto it = old_springs.find(swap ? std::pair{oj, oi} : std::pair{oi, oj});
    ASSERT_NE(it, old_springs.end());
    EXPECT_EQ(b.history.spring[c], swap ? Vec3(-it->second) : it->second);
  }
  EXPECT_GT(swapped, 0) << "the order should swap some pairs";
}

// The same state in another order follows the same trajectory: only the
// order of the force sums changes, so the runs agree to rounding.
TEST(State, APermutedStateRunsTheSamePhysics) {
  State a = rods_with_history();
  const std::vector<int32_t> order = shuffled(a.num_bodies(), 5);
  State b = a;
  permute_bodies(b, order);
  Simulation sa(a, 2e-6, 0.002), sb(b, 2e-6, 0.002);
  sa.run(500);
  sb.run(500);
  Scalar moved = 0;
  for (std::size_t k = 0; k < a.num_bodies(); ++k) {
    const int32_t o = order[k];
    EXPECT_NEAR((b.bodies.x[k] - a.bodies.x[o]).norm(), 0, 1e-12);
    EXPECT_NEAR((b.bodies.w[k] - a.bodies.w[o]).norm(), 0, 1e-8);
    moved = std::max(moved, (b.bodies.v[k] - a.bodies.v[o]).norm());
  }
  EXPECT_LT(moved, 1e-9);
  EXPECT_NEAR(sa.kinetic_energy(), sb.kinetic_energy(), 1e-12 * sa.kinetic_energy());
}

TEST(State, SlabOrderSortsByTheAxisAndRefusesBadOrders) {
  const State a = test::random_gas(40, 2, 0.01, 0.1, 0.1, 7);
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<int32_t> order = slab_order(a, axis);
    std::vector<int32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<int32_t> all(a.num_bodies());
    std::iota(all.begin(), all.end(), 0);
    EXPECT_EQ(sorted, all);
    for (std::size_t k = 1; k < order.size(); ++k)
      EXPECT_LE(a.bodies.x[order[k - 1]][axis], a.bodies.x[order[k]][axis]);
  }
  State b = a;
  std::vector<int32_t> twice = slab_order(a, 1);
  twice.back() = twice.front();
  EXPECT_THROW(permute_bodies(b, twice), Error);
  EXPECT_THROW(permute_bodies(b, std::vector<int32_t>(3, 0)), Error);
  EXPECT_EQ(b.bodies.x, a.bodies.x) << "a refused order leaves the state as it was";
}
