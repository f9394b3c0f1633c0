// Time per step against the number of spheres: a settled bed (the filled.h5
// named by LSC_BENCH_SCALE_BED; bench/scale.py makes one) tiled `copies`
// times along its periodic x axis, so that every size does the same work per
// sphere (the same local packing and contacts; walls sheared as in
// production). Arguments: copies, threads. Time per step and sphere-steps per
// second as counters; bench/scale.py runs one size per process to read its
// peak memory and draws the curve.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>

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

void scale(benchmark::State& st) {
  const char* path = std::getenv("LSC_BENCH_SCALE_BED");
  if (!path) throw Error("LSC_BENCH_SCALE_BED is not set (run bench/scale.py)");
  const FilledBed bed = read_sheared_bed(path);
  const SceneConfig& c = bed.config;
  State s = tile_x(bed.state, static_cast<int>(st.range(0)));  // the copies keep the walls' velocities
  omp_set_num_threads(static_cast<int>(st.range(1)));
  Simulation sim(s, scene_time_step(c, s), scene_skin(c, s));
  sim.run(20);  // warm up
  const int64_t steps = 50;
  for (auto _ : st) sim.run(steps);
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
