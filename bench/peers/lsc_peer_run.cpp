// The lsc side of bench/peers/run.sh: the same work as the peers' input
// scripts. Loads a filled bed, sets the walls moving at +-V0/2, runs a
// warm-up, then times a segment of steps at the given dt and prints one
// line: "steps S spheres N seconds T sphere_steps_per_s R contacts_per_sphere C dt D skin K
// default_dt E precision P" (E: the step lsc's own rule gives this bed,
// scene_time_step; P: the pair loop's arithmetic, lsc's default whatever
// the bed's file says).
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "../filled_bed.hpp"
#include "libcommon/engine/simulation.hpp"
#include "libcommon/scene/stages.hpp"

int main(int argc, char** argv) {
  using namespace lsc;
  if (argc != 5) {
    std::fprintf(stderr, "usage: lsc_peer_run FILLED.h5 DT WARMUP_STEPS STEPS\n");
    return 2;
  }
  try {
    FilledBed bed = read_sheared_bed(argv[1]);
    State& s = bed.state;
    const SceneConfig& c = bed.config;
    const Scalar dt = std::atof(argv[2]), skin = scene_skin(c, s);
    const long warm = std::atol(argv[3]), steps = std::atol(argv[4]);
    Simulation sim(s, dt, skin);
    const std::string precision = SceneConfig{}.precision;
    sim.set_mixed_precision(precision == "mixed");
    sim.run(warm);
    const double t0 = omp_get_wtime();
    sim.run(steps);
    const double t = omp_get_wtime() - t0;
    const double n = static_cast<double>(s.num_spheres());
    std::printf(
        "steps %ld spheres %.0f seconds %.6g sphere_steps_per_s %.6g contacts_per_sphere %.4g dt %g skin "
        "%g default_dt %.6g precision %s\n",
        steps, n, t, n * steps / t, 2.0 * sim.contacts().size() / n, dt, skin, scene_time_step(c, s),
        precision.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lsc_peer_run: %s\n", e.what());
    return 1;
  }
  return 0;
}
