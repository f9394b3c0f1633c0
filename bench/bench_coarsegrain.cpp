// Cost of coarse-graining one snapshot of an AR = 5 LSC cell (4500 rods =
// 22,500 constituent spheres, the LSC walls of make_cell, 40,000 contacts) on
// the default grid, on 1 and 2 threads; plus the other per-snapshot work of
// lsc-coarsegrain: reading the snapshot, the band fit and the bed height.
// The configuration is synthetic: rods with random orientations on a
// jittered lattice at the density of a settled bed (overlaps allowed), the
// contacts the 40,000 closest sphere pairs of different bodies, with random
// forces. Compare with the simulation time between two snapshots (1 s of
// simulated time, ~1e5 steps, minutes of wall time).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "libcommon/analysis/band_fit.hpp"
#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"

using namespace lsc;

namespace {

struct Scene {
  SceneConfig cfg;
  State state;
  std::vector<Contact> contacts;
  Grid grid;
  std::string file;  // a one-snapshot sheared.h5
};

const Scene& scene() {
  static Scene sc = [] {
    Scene c;
    c.cfg.aspect_ratio = 5;
    State& s = c.state = make_cell(c.cfg);
    const std::vector<Scalar> d = generate_diameters(c.cfg);
    const Vec3 L = c.cfg.cell_length();
    const Scalar dp = c.cfg.wall_diameter;
    // Slots at the volume per rod of a bed at phi = 0.58.
    Scalar volume = 0;
    for (Scalar v : d) volume += kPi / 6 * v * v * v;
    const Scalar width = L[1] - dp, slot = std::cbrt(volume / 0.58 / d.size());
    const int nx = static_cast<int>(L[0] / slot), ny = static_cast<int>(width / slot);
    const int nz = static_cast<int>((d.size() + nx * ny - 1) / (nx * ny));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<Scalar> u(-0.5, 0.5);
    std::normal_distribution<Scalar> g(0, 1);
    std::vector<Vec3> off;
    std::vector<Scalar> rad;
    std::size_t n = 0;
    for (int k = 0; k < nz && n < d.size(); ++k)
      for (int j = 0; j < ny && n < d.size(); ++j)
        for (int i = 0; i < nx && n < d.size(); ++i, ++n) {
          rod_shape(d[n], 5, off, rad);
          const Vec3 x((i + 0.5 + 0.3 * u(rng)) * L[0] / nx,
                       -0.5 * width + (j + 0.5 + 0.3 * u(rng)) * width / ny,
                       0.5 * dp + (k + 0.5 + 0.3 * u(rng)) * slot);
          const int32_t b =
              add_body(s, x, Quat(g(rng), g(rng), g(rng), g(rng)).normalized(), off, rad, s.material.density);
          s.bodies.v[b] = Vec3(0.01 * g(rng), 0.002 * g(rng), 0.002 * g(rng));
          s.bodies.w[b] = Vec3(g(rng), g(rng), g(rng));
        }
    update_sphere_positions(s);
    // The 40,000 closest pairs (smallest gap r_i + r_j - |d|) of different bodies.
    NeighborList nl;
    nl.skin = 0.5e-3;
    nl.build(s);
    struct Pair {
      Scalar gap;
      int32_t i, j;
      Vec3 shift;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i + 1 < nl.row.size(); ++i)
      for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p) {
        const int32_t j = nl.col[p];
        const Vec3 dx = s.spheres.x[i] - s.spheres.x[j] - nl.shift[p];
        pairs.push_back({dx.norm() - s.spheres.r[i] - s.spheres.r[j], int32_t(i), j, nl.shift[p]});
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.gap < b.gap; });
    pairs.resize(std::min<std::size_t>(pairs.size(), 40000));
    for (const Pair& p : pairs) {
      const Vec3 dx = s.spheres.x[p.i] - s.spheres.x[p.j] - p.shift;
      const Vec3 nrm = dx.normalized();
      const Vec3 point = s.spheres.x[p.i] - (s.spheres.r[p.i] + 0.5 * std::min<Scalar>(p.gap, 0)) * nrm;
      const Vec3 f = 1e-3 * (nrm + 0.3 * Vec3(g(rng), g(rng), g(rng)));
      c.contacts.push_back({p.i, p.j, s.spheres.body[p.i], s.spheres.body[p.j], point, f, p.shift});
    }
    c.grid = default_grid(s, c.cfg, default_cell_size(c.cfg));
    // A one-snapshot file for the read benchmark.
    c.file = (std::filesystem::temp_directory_path() / ("lsc_bench_cg_" + std::to_string(::getpid()) + ".h5"))
                 .string();
    h5::AtomicFile out(c.file);
    write_provenance(out.file(), "snapshots", {"bench_coarsegrain", "", c.cfg.to_toml()});
    SnapshotWriter w(out.file(), s);
    w.append(s, c.contacts);
    w.flush();
    out.commit();
    std::printf(
        "scene: %zu bodies, %zu spheres, %zu walls spheres, %zu contacts, grid %d x %d cells "
        "of %.3g x %.3g mm\n",
        s.num_bodies(), s.num_spheres(), s.num_bodies() - d.size(), c.contacts.size(), c.grid.ny, c.grid.nz,
        c.grid.hy * 1e3, c.grid.hz * 1e3);
    return c;
  }();
  return sc;
}

void coarse_grain(benchmark::State& st) {
  const Scene& c = scene();
  omp_set_num_threads(static_cast<int>(st.range(0)));
  const CoarseGrainer cg(c.state, c.grid);
  for (auto _ : st) {
    const Fields f = cg.compute(c.state, c.contacts);
    benchmark::DoNotOptimize(f.pressure.data());
  }
  st.counters["spheres"] = static_cast<double>(c.state.num_spheres());
  st.counters["contacts"] = static_cast<double>(c.contacts.size());
  st.counters["cells"] = static_cast<double>(c.grid.size());
}

void read_snapshot(benchmark::State& st) {
  const Scene& c = scene();
  const h5::File f = open_checked(c.file, "snapshots");
  const SnapshotReader r(f);
  for (auto _ : st) {
    const Snapshot s = r.read(0);
    benchmark::DoNotOptimize(s.contacts.data());
  }
}

void band_fit_and_bed_height(benchmark::State& st) {
  const Scene& c = scene();
  omp_set_num_threads(2);
  const Fields f = CoarseGrainer(c.state, c.grid).compute(c.state, c.contacts);
  std::vector<Scalar> vx(f.pressure.size());
  for (std::size_t k = 0; k < vx.size(); ++k) vx[k] = f.v[3 * k];
  const std::vector<Scalar> y = c.grid.y_centres();
  for (auto _ : st) {
    const std::vector<BandFit> fits = fit_band(y, c.grid.nz, f.phi, vx, c.cfg.shear_speed);
    benchmark::DoNotOptimize(fits.data());
    benchmark::DoNotOptimize(bed_height(c.state, c.cfg));
  }
}

}  // namespace

BENCHMARK(coarse_grain)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(read_snapshot)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(band_fit_and_bed_height)->UseRealTime()->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!scene().file.empty()) std::filesystem::remove(scene().file);
  return 0;
}
