// Time per step against the number of spheres: a settled bed (the filled.h5
// named by LSC_BENCH_SCALE_BED; bench/scale.py makes one) tiled `copies`
// times along its periodic x axis, so that every size does the same work per
// sphere (the same local packing and contacts; walls sheared as in
// production). Arguments: copies, threads. Time per step and sphere-steps per
// second as counters; bench/scale.py runs one size per process to read its
// peak memory and draws the curve.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "filled_bed.hpp"
#include "libcommon/scene/stages.hpp"

using namespace lsc;

namespace {

// `copies` images of s side by side along x (the periodic axis): bodies and
// spheres appended copy after copy; contact history not carried.
State tile_x(const State& s, int copies) {
  State out = s;
  out.history = {};
  const Scalar lx = s.domain.length()[0];
  out.domain.hi[0] = s.domain.lo[0] + copies * lx;
  const auto nb = static_cast<int32_t>(s.num_bodies()), ns = static_cast<int32_t>(s.num_spheres());
  for (int c = 1; c < copies; ++c) {
    Bodies& b = out.bodies;
    for (int32_t k = 0; k < nb; ++k) {
      b.x.push_back(s.bodies.x[k] + Vec3(c * lx, 0, 0));
      b.v.push_back(s.bodies.v[k]);
      b.w.push_back(s.bodies.w[k]);
      b.q.push_back(s.bodies.q[k]);
      b.mass.push_back(s.bodies.mass[k]);
      b.inertia.push_back(s.bodies.inertia[k]);
      b.first.push_back(s.bodies.first[k] + c * ns);
      b.count.push_back(s.bodies.count[k]);
      b.kinematic.push_back(s.bodies.kinematic[k]);
    }
    Spheres& sp = out.spheres;
    for (int32_t i = 0; i < ns; ++i) {
      sp.x.push_back(s.spheres.x[i] + Vec3(c * lx, 0, 0));
      sp.r.push_back(s.spheres.r[i]);
      sp.body.push_back(s.spheres.body[i] + c * nb);
      sp.offset.push_back(s.spheres.offset[i]);
    }
  }
  return out;
}

// Bodies in the Z order (Morton curve) of cells of size h: a diagnostic of
// how much of the large beds' cost is memory locality
// (LSC_BENCH_SCALE_ORDER=morton; the default keeps the tiled order, copy
// after copy, each in the fill's y order).
std::vector<int32_t> morton_order(const State& s, Scalar h) {
  auto spread = [](uint64_t v) {  // 21 bits to every third of 63
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    return (v | v << 2) & 0x1249249249249249ULL;
  };
  std::vector<uint64_t> key(s.num_bodies());
  for (std::size_t k = 0; k < key.size(); ++k) {
    const Vec3 c = (s.bodies.x[k] - s.domain.lo) / h;
    auto cell = [&](int a) { return static_cast<uint64_t>(std::max(0.0, std::floor(c[a]))); };
    key[k] = spread(cell(0)) | spread(cell(1)) << 1 | spread(cell(2)) << 2;
  }
  std::vector<int32_t> order(key.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int32_t>(k);
  std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) { return key[a] < key[b]; });
  return order;
}

void scale(benchmark::State& st) {
  const char* path = std::getenv("LSC_BENCH_SCALE_BED");
  if (!path) throw Error("LSC_BENCH_SCALE_BED is not set (run bench/scale.py)");
  const FilledBed bed = read_sheared_bed(path);
  const SceneConfig& c = bed.config;
  State s = tile_x(bed.state, static_cast<int>(st.range(0)));  // the copies keep the walls' velocities
  const char* order = std::getenv("LSC_BENCH_SCALE_ORDER");
  if (order && std::string(order) == "morton") permute_bodies(s, morton_order(s, 2 * c.mean_diameter));
  omp_set_num_threads(static_cast<int>(st.range(1)));
  Simulation sim(s, scene_time_step(c, s), scene_skin(c, s));
  const char* precision = std::getenv("LSC_BENCH_SCALE_PRECISION");  // "mixed": run.precision = "mixed"
  sim.set_mixed_precision(precision && std::string(precision) == "mixed");
  sim.run(20);  // warm up
  const int64_t steps = 50;
  sim.timers = {};
  for (auto _ : st) sim.run(steps);
  // Where the time goes: the neighbour builds, the forces (pair loop and
  // sums), the kicks and drifts, per sphere-step.
  const double per = 1e9 / (static_cast<double>(s.num_spheres()) * steps * st.iterations());
  st.counters["ns_neighbor"] = sim.timers.neighbor * per;
  st.counters["ns_force"] = sim.timers.force * per;
  st.counters["ns_integrate"] = sim.timers.integrate * per;
  const double n = static_cast<double>(s.num_spheres()), done = static_cast<double>(steps * st.iterations());
  st.counters["spheres"] = n;
  st.counters["pairs_per_sphere"] = static_cast<double>(sim.neighbors().num_pairs()) / n;
  st.counters["s_per_step"] =
      benchmark::Counter(done, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["sphere_steps_per_s"] = benchmark::Counter(n * done, benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(scale)
    ->ArgsProduct({{1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
