// Engine throughput on settled LSC beds: sphere-steps per second on 1 and 2
// threads with the time split, the cost of each effect (full law,
// frictionless, frictionless and undamped) and of the run guards. The beds are filled.h5 files
// named by LSC_BENCH_SPHERES and LSC_BENCH_RODS (bench/run_engine_bench.sh
// makes them with lsc-generate and lsc-fill).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <map>

#include "filled_bed.hpp"
#include "libcommon/scene/stages.hpp"

using namespace lsc;

namespace {

const FilledBed& bed(const char* env) {
  static std::map<std::string, FilledBed> cache;
  const char* path = std::getenv(env);
  if (!path) throw Error(std::string(env) + " is not set (run bench/run_engine_bench.sh)");
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, read_sheared_bed(path)).first;
  return it->second;
}

// fx picks the kernel through the material (effects_of): an effect left out
// is switched off by zeroing its coefficient. `guarded`: the production run
// guards (scene_guards, every 100 steps), to measure their cost. `order`:
// the bodies first put in order of their coordinate on that axis
// (slab_order; -1: as in the file, y order since lsc-fill writes it). In z
// order (close to the fills before, which also put all walls first) each
// thread owns a layer and far more contacts join the two threads' bodies
// (SPEC bed: 9.5 % against 2.2 %; the old fill order 13.7 %). `mixed`:
// the mixed-precision pair kernel (run.precision = "mixed").
void run_bed(benchmark::State& st, const char* env, Effects fx, bool guarded = false, int order = -1,
             bool mixed = false) {
  const FilledBed& b = bed(env);
  omp_set_num_threads(static_cast<int>(st.range(0)));
  State s = b.state;
  if (order >= 0) permute_bodies(s, slab_order(s, order));
  if (!fx.friction) s.material.friction = 0;
  if (!fx.damping) s.material.damping = 0;
  s.wall_material.reset();  // the walls follow (a file's walls equal to the particles' read as none)
  // dt = 2e-5 s for spheres as in the LIGGGHTS reference run; rods use the
  // default rule of their smaller spheres.
  const Scalar dt = b.config.aspect_ratio == 1 ? 2e-5 : scene_time_step(b.config, s);
  Simulation sim(s, dt, scene_skin(b.config, s));  // run.skin = 0.2 <d>
  if (guarded) sim.set_guards(scene_guards(b.config));
  sim.set_mixed_precision(mixed);
  sim.run(200);  // warm up
  sim.timers = {};
  const int64_t steps = 500;
  for (auto _ : st) sim.run(steps);
  const double total = sim.timers.neighbor + sim.timers.force + sim.timers.integrate;
  const double sphere_steps = static_cast<double>(s.num_spheres()) * steps * st.iterations();
  st.counters["sphere_steps_per_s"] = benchmark::Counter(sphere_steps, benchmark::Counter::kIsRate);
  st.counters["spheres"] = static_cast<double>(s.num_spheres());
  st.counters["pairs_per_sphere"] = static_cast<double>(sim.neighbors().num_pairs()) / s.num_spheres();
  st.counters["neighbor_frac"] = sim.timers.neighbor / total;
  st.counters["force_frac"] = sim.timers.force / total;
  st.counters["integrate_frac"] = sim.timers.integrate / total;
  st.counters["dt"] = dt;
}

const Effects kFull{true, true, true};
const Effects kFrictionless{false, true, true};
const Effects kElastic{false, false, true};

}  // namespace

BENCHMARK_CAPTURE(run_bed, spheres_full, "LSC_BENCH_SPHERES", kFull)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, spheres_full_zorder, "LSC_BENCH_SPHERES", kFull, false, 2)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, spheres_full_guarded, "LSC_BENCH_SPHERES", kFull, true)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, spheres_full_mixed, "LSC_BENCH_SPHERES", kFull, false, -1, true)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, spheres_frictionless, "LSC_BENCH_SPHERES", kFrictionless)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, spheres_frictionless_undamped, "LSC_BENCH_SPHERES", kElastic)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, rods_full, "LSC_BENCH_RODS", kFull)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, rods_full_zorder, "LSC_BENCH_RODS", kFull, false, 2)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, rods_full_mixed, "LSC_BENCH_RODS", kFull, false, -1, true)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, rods_full_guarded, "LSC_BENCH_RODS", kFull, true)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_bed, rods_frictionless, "LSC_BENCH_RODS", kFrictionless)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
