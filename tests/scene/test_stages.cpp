// The generate, fill and shear programs on a small cell: statistics of the
// sizes, a settled bed, walls dragging their neighbours, bitwise resume after
// a kill, and the one-line errors that leave existing outputs untouched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <thread>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/progress.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/engine/validation.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/stages.hpp"
#include "libcommon/scene/steady.hpp"
#include "libcommon/scene/thermo.hpp"
#include "tool_runs.hpp"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

const std::string bin = LSC_BIN_DIR;
const std::string kCell = " --set cell.size=[6,7,8] --count 150 ";

using test::at;
using test::file_bytes;
using test::last_stderr;
using test::sh;

// particles.h5 and filled.h5 of the small cell, made once.
void make_filled() { test::make_filled_once(kCell, "0.3"); }

// The filled cell sheared for 0.2 s with snapshots every 0.1 s, into `out`:
// the first run of the tests that continue a run.
void short_shear(const std::string& out) {
  make_filled();
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out +
               " --end-time 0.2 --set shear.output_interval=0.1"),
            0)
      << last_stderr();
}

}  // namespace

TEST(Generate, DiametersHaveTheRequestedRangeMeanAndSeed) {
  SceneConfig c;
  c.count = 20000;
  const auto d = generate_diameters(c);
  double mean = 0, lo = 1, hi = 0;
  for (double v : d) mean += v, lo = std::min(lo, v), hi = std::max(hi, v);
  mean /= d.size();
  EXPECT_GE(lo, 0.8 * 7.6e-3);
  EXPECT_LE(hi, 1.2 * 7.6e-3);
  EXPECT_LT(lo, 0.801 * 7.6e-3);  // the whole range is used
  EXPECT_GT(hi, 1.199 * 7.6e-3);
  // Uniform: standard error of the mean = width / sqrt(12 N).
  EXPECT_NEAR(mean, 7.6e-3, 4 * 0.4 * 7.6e-3 / std::sqrt(12.0 * d.size()));
  EXPECT_EQ(generate_diameters(c), d);
  c.seed = 2;
  EXPECT_NE(generate_diameters(c), d);
}

TEST(Generate, RodVolumeEqualsSphereVolume) {
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  rod_shape(7.6e-3, 5, off, rad);
  double v = 0;
  for (double r : rad) v += 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(v, M_PI / 6 * std::pow(7.6e-3, 3), 1e-15);
  EXPECT_NEAR((off[1] - off[0]).norm(), 2 * rad[0], 1e-15);  // touching chain
}

TEST(Fill, SmallCellSettlesWithoutOverlapsAtTheExpectedHeight) {
  make_filled();
  const h5::File f = open_checked(at("filled.h5"), "state");
  const State s = read_state(f.open_group("state"));
  const SceneConfig c = parse_config(read_provenance(f).config_toml, "filled.h5");
  EXPECT_EQ(c.material.friction, 0.3);
  EXPECT_LT(max_relative_overlap(s), 0.05);  // stated bound: 5 % of the smaller radius
  double vmax = 0, volume = 0;
  for (std::size_t b = 0; b < s.num_bodies(); ++b)
    if (!s.bodies.kinematic[b]) {
      vmax = std::max(vmax, s.bodies.v[b].norm());
      volume += s.bodies.mass[b] / c.material.density;
    }
  EXPECT_LT(vmax, 0.02);  // at rest (free fall over one diameter: 0.39 m/s)
  // H from the particle volume for packing fractions 0.5-0.65 over the
  // floor inside the side walls, plus half a wall sphere below z = 0.
  const Vec3 L = c.cell_length();
  const double area = L[0] * (L[1] - c.wall_diameter);
  const double H = f.open_group("fill").attr_double("height");
  EXPECT_GT(H, volume / (0.70 * area));
  EXPECT_LT(H, volume / (0.45 * area) + c.wall_diameter);
  // The bodies, walls included, in y order (slabs for the threads): fewer
  // contacts join the two halves of the body range than in z order (layers,
  // as the pours came) and hardly more than in the y order of the final
  // positions (settling moved the bodies a little since the last pour).
  auto joining = [&](const std::vector<int32_t>& order) {
    std::vector<std::size_t> rank(s.num_bodies());
    for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k;
    const std::size_t cut = s.num_bodies() / 2;
    int n = 0;
    for (std::size_t c = 0; c < s.history.i.size(); ++c)
      n += (rank[s.spheres.body[s.history.i[c]]] < cut) != (rank[s.spheres.body[s.history.j[c]]] < cut);
    return n;
  };
  std::vector<int32_t> as_stored(s.num_bodies());
  std::iota(as_stored.begin(), as_stored.end(), 0);
  const int in_file = joining(as_stored), layers = joining(slab_order(s, 2)), now = joining(slab_order(s, 1));
  EXPECT_LT(in_file, layers) << "contacts joining the halves of the body range";
  EXPECT_LE(in_file, 2 * now) << "contacts joining the halves of the body range";
}

TEST(Shear, ParticlesTouchingEachWallMoveWithIt) {
  make_filled();
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + at("sheared.h5") +
               " --end-time 0.4 --set shear.output_interval=0.1"),
            0)
      << last_stderr();
  const h5::File f = open_checked(at("sheared.h5"), "snapshots");
  const SnapshotReader r(f);
  ASSERT_EQ(r.size(), 5u);
  const State init = r.initial();
  const Snapshot last = r.read(r.size() - 1);
  // Mean x velocity of the particles in contact with each wall.
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  for (const Contact& k : last.contacts) {
    const bool wi = init.bodies.kinematic[k.bi], wj = init.bodies.kinematic[k.bj];
    if (wi == wj) continue;
    const int32_t wall = wi ? k.bi : k.bj, particle = wi ? k.bj : k.bi;
    const int side = last.x[wall][1] < 0 ? 0 : 1;
    sum[side] += last.v[particle][0];
    ++n[side];
  }
  ASSERT_GT(n[0], 10);
  ASSERT_GT(n[1], 10);
  EXPECT_NEAR(sum[0] / n[0], +0.019, 0.006);
  EXPECT_NEAR(sum[1] / n[1], -0.019, 0.006);
  // Each wall sphere moved by +-V0/2 t along x (modulo the period).
  const double t = last.time, Lx = init.domain.length()[0];
  for (std::size_t b = 0; b < init.num_bodies(); ++b)
    if (init.bodies.kinematic[b]) {
      const double want = (init.bodies.x[b][1] < 0 ? 0.019 : -0.019) * t;
      const double got = std::remainder(last.x[b][0] - init.bodies.x[b][0] - want, Lx);
      ASSERT_NEAR(got, 0.0, 1e-9);
    }
}

// Where the walls' material differs, the step-accuracy line also measures
// a smallest sphere on a wall sphere: the engine's own impact at that step
// (undamped walls here, so an almost elastic one).
TEST(Thermo, TheStepAccuracyLineMeasuresTheImpactOnWallsOfAnotherMaterial) {
  SceneConfig c;
  const double dt = 2e-5, r = 2.5e-3;
  const StepRadii radii{r, r, c.wall_diameter / 2};
  const std::string same = step_accuracy_line(c, dt, radii);
  EXPECT_EQ(same.rfind("# step accuracy: an impact of the smallest spheres at 1 m/s takes ", 0), 0u) << same;
  EXPECT_EQ(same.find("wall"), std::string::npos) << same;
  c.wall_material["friction"] = 0.9;  // friction alone: a head-on impact does not feel it
  EXPECT_EQ(step_accuracy_line(c, dt, radii), same);
  c.wall_material["youngs"] = 1e8;
  c.wall_material["damping"] = 0;
  const std::string line = step_accuracy_line(c, dt, radii);
  int steps = 0, wall_steps = 0;
  double wall_e = 0;
  ASSERT_EQ(std::sscanf(line.c_str(),
                        "# step accuracy: an impact of the smallest spheres at 1 m/s takes %d steps", &steps),
            1)
      << line;
  const auto at = line.find("; on a wall sphere it takes ");
  ASSERT_NE(at, std::string::npos) << line;
  ASSERT_EQ(std::sscanf(line.c_str() + at, "; on a wall sphere it takes %d steps; restitution %lf",
                        &wall_steps, &wall_e),
            2)
      << line;
  EXPECT_GT(steps, 10) << line;
  EXPECT_GT(wall_e, 0.95) << line;
  CollisionSetup on_wall;
  on_wall.radius = r;
  on_wall.material = c.material;
  on_wall.speed = 1.0;
  on_wall.mixed_precision = c.precision == "mixed";
  on_wall.wall = c.walls();
  on_wall.wall_radius = c.wall_diameter / 2;
  on_wall.dt = dt;
  const CollisionResult direct = simulate_collision(on_wall);
  EXPECT_EQ(direct.steps, wall_steps);
  EXPECT_NEAR(direct.restitution, wall_e, 1e-4);
}

TEST(Shear, WritesAThermoLogThatAgreesWithTheSeries) {
  make_filled();
  const std::string out = at("thermo.h5");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(sh(bin + "/lsc-shear -i " + at("filled.h5") + " -o " + out +
               " --end-time 0.3 --set run.thermo_interval=0.1"),
            0)
      << last_stderr();
  const double run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ifstream in(out + ".log");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 8u);  // the run, its step's accuracy, the columns, t = 0 ... 0.3, the wall time
  EXPECT_EQ(lines[0].rfind("lsc-shear " + out + ": chain of 1, 150 particles", 0), 0u) << lines[0];
  for (const char* what :
       {"mu = 0.3", "dt = ", "(bound ", "; 15 steps per contact)", "threads", "t = 0 -> 0.3 s"})
    EXPECT_NE(lines[0].find(what), std::string::npos) << what << " in " << lines[0];
  // The default step is the smallest spheres' elastic contact time at the
  // reference speed over the spheres' 15 steps per contact: the damped impact
  // lasts longer, and its steps are its contact time over the step.
  int steps = 0;
  double restitution = 0, tc = 0, dt = 0;
  ASSERT_EQ(
      std::sscanf(lines[1].c_str(),
                  "# step accuracy: an impact of the smallest spheres at 1 m/s takes %d steps; restitution "
                  "%lf (%*f %% against dt/16), contact time %lf s",
                  &steps, &restitution, &tc),
      3)
      << lines[1];
  ASSERT_EQ(std::sscanf(lines[0].c_str() + lines[0].find("dt = "), "dt = %lf", &dt), 1) << lines[0];
  EXPECT_GE(steps, 15) << lines[1];
  EXPECT_NEAR(steps, tc / dt, 1.0) << lines[1];
  EXPECT_GT(restitution, 0.0);
  EXPECT_LT(restitution, 1.0);
  EXPECT_NE(lines[2].find("E_kin[J]"), std::string::npos) << lines[2];
  // Each row: the time, the strain V0 t / d_p and the kinetic energy of the
  // series row at that time.
  const h5::File f = open_checked(out, "snapshots");
  const Series se = SnapshotReader(f).series();
  const SceneConfig c = parse_config(read_provenance(f).config_toml, out);
  // The file records the steps per contact it ran with (the spheres' 15),
  // not the 0 that asks for the shape's.
  EXPECT_EQ(c.step_rule.steps_per_contact, 15);
  int on_series = 0;
  for (int k = 0; k <= 3; ++k) {
    double t = 0, strain = 0, ekin = 0;
    ASSERT_EQ(std::sscanf(lines[3 + k].c_str(), "%lf %lf %lf", &t, &strain, &ekin), 3) << lines[3 + k];
    EXPECT_NEAR(t, 0.1 * k, 5e-4);  // dt fits the output interval, not 0.1 s
    EXPECT_NEAR(strain, c.shear_speed * t / c.wall_diameter, 1e-3);
    const auto row = std::find_if(se.time.begin(), se.time.end(),
                                  [&](double x) { return std::abs(x - t) < 1e-6 * (1 + t); });
    if (row == se.time.end()) continue;  // the last step need not be a series row
    ++on_series;
    EXPECT_NEAR(ekin, se.kinetic_energy[std::size_t(row - se.time.begin())], 1e-4 * ekin);
  }
  EXPECT_GE(on_series, 3);
  // The last line splits the wall time by part: each part at least 0, the
  // engine's more than 0, and the total within the process's wall time.
  double total = 0, part[6] = {};
  ASSERT_EQ(std::sscanf(
                lines[7].c_str(),
                "# wall time %lf s: engine %lf s (%*f %%), snapshots and series %lf s (%*f %%), checkpoints "
                "%lf s (%*f %%), stop rule %lf s (%*f %%), merge %lf s (%*f %%), other %lf s",
                &total, &part[0], &part[1], &part[2], &part[3], &part[4], &part[5]),
            7)
      << lines[7];
  EXPECT_GT(part[0], 0);
  for (double p : part) EXPECT_GE(p, 0) << lines[7];
  EXPECT_LE(total, run_seconds) << lines[7];
  EXPECT_NEAR(part[0] + part[1] + part[2] + part[3] + part[4] + part[5], total, 0.01 * total + 1e-3)
      << lines[7];
  // Not quiet: the same lines on the terminal (stderr), each after the
  // output's last three path parts.
  const std::string err = last_stderr(), name = short_name(out);
  EXPECT_EQ(name, fs::path(out).parent_path().parent_path().filename().string() + "/" +
                      fs::path(out).parent_path().filename().string() + "/thermo.h5");
  EXPECT_EQ(err.find(name + "| " + lines[0]), 0u) << err;
  EXPECT_NE(err.find("\n" + name + "| " + lines[6]), std::string::npos) << err;
}

TEST(Shear, RecordsTheTimeReachedAndAWindowInsideTheRun) {
  SceneConfig c;
  c.end_time = 150;
  c.window_begin = 127.5;
  c.window_end = 150;
  SteadyState steady;
  steady.steady_from = 42.5;
  // Run to its end: the scene's settings.
  SceneConfig u = shear_settings_used(c, steady, 150, false, false);
  EXPECT_EQ(u.end_time, 150);
  EXPECT_EQ(u.window_begin, 127.5);
  // Stopped by the rule at 115 s: the last stop_steady_strain as the window.
  c.stop_steady_strain = 300;
  const double span = 300 * c.wall_diameter / c.shear_speed;
  u = shear_settings_used(c, steady, 115, true, false);
  EXPECT_EQ(u.end_time, 115);
  EXPECT_NEAR(u.window_begin, 115 - span, 1e-9);
  EXPECT_EQ(u.window_end, 115);
  // Finished at 105 s before the rule held: the window starts at the steady
  // state, not before it; not steady at all: the last stop_steady_strain.
  ASSERT_GT(42.5, 105 - span);
  u = shear_settings_used(c, steady, 105, false, true);
  EXPECT_EQ(u.end_time, 105);
  EXPECT_EQ(u.window_begin, 42.5);
  EXPECT_EQ(u.window_end, 105);
  u = shear_settings_used(c, SteadyState{}, 105, false, true);
  EXPECT_NEAR(u.window_begin, 105 - span, 1e-9);
  // Without the rule: the scene's window cut at the time reached, refused
  // when it starts after it.
  c.stop_steady_strain = 0;
  u = shear_settings_used(c, steady, 140, false, true);
  EXPECT_EQ(u.window_begin, 127.5);
  EXPECT_EQ(u.window_end, 140);
  EXPECT_THROW(shear_settings_used(c, steady, 105, false, true), UsageError);
}

// Every physics override of lsc-shear changes what the engine integrates and
// is what the output records; settings fixed by the fill are refused.
TEST(Shear, PhysicsOverridesTakeEffectAndAreRecorded) {
  make_filled();
  const std::string common =
      bin + "/lsc-shear -q -i " + at("filled.h5") +
      " --end-time 0.1 --set shear.output_interval=0.05 --set shear.checkpoint_interval=0.05";
  ASSERT_EQ(sh(common + " -o " + at("base.h5")), 0) << last_stderr();
  const h5::File bf = open_checked(at("base.h5"), "snapshots");
  const State base = read_state(bf.open_group("final"));
  EXPECT_EQ(base.material.friction, 0.3);  // the fill's value
  struct Override {
    std::string flag;
    std::function<double(const State&)> used;            // what the engine integrated
    std::function<double(const SceneConfig&)> recorded;  // /config
    double want;
  };
  const std::vector<Override> overrides{
      {"--mu 0.8", [](const State& s) { return s.material.friction; },
       [](const SceneConfig& c) { return c.material.friction; }, 0.8},
      {"--set material.youngs=4e6", [](const State& s) { return s.material.youngs; },
       [](const SceneConfig& c) { return c.material.youngs; }, 4e6},
      {"--set material.poisson=0.2", [](const State& s) { return s.material.poisson; },
       [](const SceneConfig& c) { return c.material.poisson; }, 0.2},
      {"--set material.damping=2e-5", [](const State& s) { return s.material.damping; },
       [](const SceneConfig& c) { return c.material.damping; }, 2e-5},
      {"--set material.density=1700", [](const State& s) { return s.material.density; },
       [](const SceneConfig& c) { return c.material.density; }, 1700},
      {"--set material.law=linear --set material.stiffness=2000",
       [](const State& s) { return s.material.law == ContactLaw::linear ? s.material.stiffness : 0; },
       [](const SceneConfig& c) { return c.material.stiffness; }, 2000},
      {"--set run.gravity=4.0", [](const State& s) { return -s.gravity.z(); },
       [](const SceneConfig& c) { return c.gravity; }, 4.0},
  };
  for (const Override& o : overrides) {
    const std::string out = at("override.h5");
    ASSERT_EQ(sh(common + " " + o.flag + " -o " + out), 0) << o.flag << ": " << last_stderr();
    const h5::File f = open_checked(out, "snapshots");
    const State fin = read_state(f.open_group("final"));
    EXPECT_EQ(o.used(fin), o.want) << o.flag;
    EXPECT_EQ(o.recorded(parse_config(read_provenance(f).config_toml, out)), o.want) << o.flag;
    EXPECT_NE(fin.bodies.x, base.bodies.x) << o.flag << " did not change the trajectory";
  }
  for (const std::string flag :
       {"--set particles.aspect_ratio=5", "--set particles.count=10", "--set particles.seed=9",
        "--set cell.size=[6,7,9]", "--set cell.wall_diameter=0.009", "--set particles.spread=0.1",
        "--set fill.min_time=0.5", "--set cell.wall_lattice=square", "--set cell.split_row_density=1"}) {
    EXPECT_EQ(sh(common + " " + flag + " -o " + at("refused.h5")), kExitUsage) << flag;
    const std::string key = flag.rfind("--set ", 0) == 0 ? flag.substr(6, flag.find('=') - 6) : "particles.";
    EXPECT_NE(last_stderr().find(key), std::string::npos) << flag << ": " << last_stderr();
    EXPECT_NE(last_stderr().find("fixed by"), std::string::npos) << flag << ": " << last_stderr();
    EXPECT_FALSE(fs::exists(at("refused.h5"))) << flag;
  }
  // Flags of settings the shear cannot change are not offered at all.
  for (const std::string flag : {"--aspect-ratio 5", "--count 10", "--seed 9"}) {
    EXPECT_EQ(sh(common + " " + flag + " -o " + at("refused.h5")), kExitUsage) << flag;
    EXPECT_NE(last_stderr().find(flag.substr(0, flag.find(' ')) + " is not a flag of lsc-shear"),
              std::string::npos)
        << flag << ": " << last_stderr();
    if (flag[2] == 'a') {  // a far-off flag is not suggested (--version was); --set for --seed is
      EXPECT_EQ(last_stderr().find("did you mean"), std::string::npos) << last_stderr();
    }
  }
}

TEST(Shear, DensityOverrideScalesMassesAndInertia) {
  make_filled();
  const h5::File in = open_checked(at("filled.h5"), "state");
  const State filled = read_state(in.open_group("state"));
  SceneConfig c = parse_config(read_provenance(in).config_toml, "filled.h5");
  State s = filled;
  c.material.density = 2 * filled.material.density;
  apply_physics(s, c);
  for (std::size_t b = 0; b < s.num_bodies(); ++b) {
    if (filled.bodies.kinematic[b]) {
      EXPECT_EQ(s.bodies.mass[b], filled.bodies.mass[b]);
      continue;
    }
    EXPECT_DOUBLE_EQ(s.bodies.mass[b], 2 * filled.bodies.mass[b]);
    EXPECT_TRUE(s.bodies.inertia[b].isApprox(2 * filled.bodies.inertia[b], 1e-15));
  }
}

// shear.stop_steady_strain ends the run at the first checkpoint at which the
// monitored series have been steady for that strain, and the output records
// the time reached and the window (the last stop_steady_strain of the run).
TEST(Shear, StopsOnceSteadyForTheGivenStrain) {
  make_filled();
  const std::string out = at("stop.h5");
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out +
               " --end-time 3 --set shear.checkpoint_interval=0.1 --set shear.output_interval=0.025"
               " --set shear.stop_steady_strain=0.5 --set profiles.position_b=0.015"
               " --set profiles.column_width=0.008"),
            0)
      << last_stderr();
  const h5::File f = open_checked(out, "snapshots");
  const State fin = read_state(f.open_group("final"));
  const SceneConfig c = parse_config(read_provenance(f).config_toml, out);
  const double steady = f.open_group("final").attr_double("steady_from");
  const double strain = 0.5 * c.wall_diameter / c.shear_speed;  // 0.5 d_p of wall travel [s]
  EXPECT_LT(fin.time, 3.0);
  EXPECT_GE(fin.time - steady, strain - 1e-9);
  EXPECT_DOUBLE_EQ(c.end_time, fin.time);
  EXPECT_DOUBLE_EQ(c.window_end, fin.time);
  EXPECT_NEAR(c.window_begin, fin.time - strain, 1e-12);
  // Steady by the same rule on the recorded per-step series, and later still
  // where the A/B series settle later (test_shear_monitor).
  EXPECT_GE(steady, steady_state_of(SnapshotReader(f).series()).steady_from);
  // With a strain required before the window, the same run goes on until
  // its window of 0.5 d_p can start at 2 d_p.
  const std::string late = at("stop_late.h5");
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + late +
               " --end-time 3 --set shear.checkpoint_interval=0.1 --set shear.output_interval=0.025"
               " --set shear.stop_steady_strain=0.5 --set shear.min_strain_before_window=2"
               " --set profiles.position_b=0.015 --set profiles.column_width=0.008"),
            0)
      << last_stderr();
  const h5::File g = open_checked(late, "snapshots");
  const SceneConfig cl = parse_config(read_provenance(g).config_toml, late);
  const Scalar d_p = cl.wall_diameter / cl.shear_speed;  // seconds per d_p of wall travel
  EXPECT_LT(cl.end_time, 3.0);
  EXPECT_GE(cl.end_time, 2.5 * d_p - 1e-9);
  EXPECT_GE(cl.window_begin, 2 * d_p - 1e-9);
  EXPECT_GT(cl.end_time, fin.time);
}

TEST(Shear, AFixedWindowBeforeTheRequiredStrainIsRefused) {
  SceneConfig c;
  c.min_strain_before_window = 280;  // 63 s at V0 = 0.038 m/s, d_p = 8.55 mm
  c.window_begin = 62.9;
  c.window_end = 130;
  try {
    c.validate();
    FAIL() << "a window from 62.9 s accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("min_strain_before_window"), std::string::npos) << e.what();
  }
  c.window_begin = 63.0;
  EXPECT_NO_THROW(c.validate());
  c.stop_steady_strain = 300;  // the stop rule places the window itself
  c.window_begin = 10;
  EXPECT_NO_THROW(c.validate());
  // Overrides that depend on each other take effect in any order: the
  // relations are checked once all are in.
  SceneConfig d;
  d.min_strain_before_window = 280;
  d.window_begin = 63;
  set_value(d, "coarsegrain.window", "[7.5, 15]");  // before the minimum: not yet refused
  set_value(d, "shear.min_strain_before_window", "0");
  EXPECT_NO_THROW(d.validate());
  set_value(d, "shear.min_strain_before_window", "280");
  EXPECT_THROW(d.validate(), UsageError);
}

TEST(Shear, ExtendContinuesAPreviousRun) {
  const std::string first = at("extend_a.h5"), second = at("extend_b.h5");
  ASSERT_NO_FATAL_FAILURE(short_shear(first));
  ASSERT_EQ(sh(bin + "/lsc-shear -q --extend " + first + " -o " + second + " --end-time 0.4"), 0)
      << last_stderr();
  const h5::File a = open_checked(first, "snapshots"), b = open_checked(second, "snapshots");
  const SnapshotReader ra(a), rb(b);
  ASSERT_EQ(ra.size(), 3u);
  ASSERT_EQ(rb.size(), 5u);
  for (std::size_t k = 0; k < rb.size(); ++k) EXPECT_NEAR(rb.times()[k], 0.1 * k, 1e-12);
  for (std::size_t k = 0; k < ra.size(); ++k) EXPECT_EQ(ra.read(k).x, rb.read(k).x);  // the old part is kept
  // The continuation starts from the previous run's final state.
  const State fin = read_state(a.open_group("final"));
  EXPECT_EQ(fin.time, ra.times().back());
  EXPECT_GT(read_state(b.open_group("final")).time, fin.time);
  // And equals one straight run to the same end (its checkpoint where the
  // first run ended: a fresh engine there as in the extension).
  const std::string straight = at("extend_straight.h5");
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + straight +
               " --end-time 0.4 --set shear.output_interval=0.1 --set shear.checkpoint_interval=0.2"),
            0)
      << last_stderr();
  const h5::File c = open_checked(straight, "snapshots");
  const State se = read_state(b.open_group("final")), ss = read_state(c.open_group("final"));
  ASSERT_EQ(se.num_bodies(), ss.num_bodies());
  EXPECT_EQ(se.step, ss.step);
  for (std::size_t k = 0; k < se.num_bodies(); ++k) {
    EXPECT_EQ(se.bodies.x[k], ss.bodies.x[k]) << "body " << k;
    EXPECT_EQ(se.bodies.v[k], ss.bodies.v[k]) << "body " << k;
  }
}

TEST(Shear, AnExtensionMayChangeTheOutputIntervalNotThePhysics) {
  const std::string first = at("extend_out_a.h5"), second = at("extend_out_b.h5");
  ASSERT_NO_FATAL_FAILURE(short_shear(first));
  // Snapshots twice as often from 0.2 s on, recorded as a change.
  ASSERT_EQ(sh(bin + "/lsc-shear -q --extend " + first + " -o " + second +
               " --end-time 0.3 --set shear.output_interval=0.05"),
            0)
      << last_stderr();
  const h5::File b = open_checked(second, "snapshots");
  const SnapshotReader rb(b);
  const std::vector<double> want{0, 0.1, 0.2, 0.25, 0.3};
  ASSERT_EQ(rb.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(rb.times()[k], want[k], 1e-12);
  const Continuation p = read_continuation(b);
  EXPECT_EQ(p.continues, first);
  // (the values as the scene's TOML writes them, to 17 digits)
  EXPECT_NE(p.changes.find("; shear.output_interval = 0.1000"), std::string::npos) << p.changes;
  EXPECT_NE(p.changes.find(" -> 0.0500"), std::string::npos) << p.changes;
  EXPECT_EQ(p.changes.find("shear.end_time = 0.2000"), 0u) << p.changes;
  // A start that is not on the new interval's grid, and a change of the
  // physics, are refused (the physics: a new stage, named in the message).
  EXPECT_EQ(sh(bin + "/lsc-shear -q --extend " + first + " -o " + at("extend_out_c.h5") +
               " --end-time 0.3 --set shear.output_interval=0.15"),
            2);
  EXPECT_NE(last_stderr().find("whole number of output intervals"), std::string::npos) << last_stderr();
  EXPECT_EQ(sh(bin + "/lsc-shear -q --extend " + first + " -o " + at("extend_out_c.h5") +
               " --end-time 0.3 --mu 0.1"),
            2);
  EXPECT_NE(last_stderr().find("material.friction"), std::string::npos) << last_stderr();
  EXPECT_NE(last_stderr().find("lsc-shear -i " + first), std::string::npos) << last_stderr();
  EXPECT_FALSE(fs::exists(at("extend_out_c.h5")));
}

TEST(Shear, ASheredFileIsTheInputOfANewStage) {
  const std::string first = at("stage_a.h5"), next = at("stage_b.h5");
  ASSERT_NO_FATAL_FAILURE(short_shear(first));
  // At another friction and wall speed, from the first run's final state:
  // its clock and contacts go on; the file holds the new run only.
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + first + " -o " + next +
               " --end-time 0.3 --mu 0.1 --set cell.shear_speed=0.02 --set shear.output_interval=0.1"),
            0)
      << last_stderr();
  const h5::File a = open_checked(first, "snapshots"), b = open_checked(next, "snapshots");
  const SnapshotReader rb(b);
  ASSERT_EQ(rb.size(), 2u);
  EXPECT_NEAR(rb.times()[0], 0.2, 1e-12);
  EXPECT_NEAR(rb.times()[1], 0.3, 1e-12);
  const State fin = read_state(a.open_group("final"));
  const Snapshot s0 = rb.read(0);
  for (std::size_t k = 0; k < fin.num_bodies(); ++k) EXPECT_EQ(s0.x[k], fin.bodies.x[k]) << "body " << k;
  EXPECT_EQ(read_state(b.open_group("final")).material.friction, 0.1);
  EXPECT_GT(fin.history.i.size(), 0u);
  EXPECT_EQ(rb.initial().history.i.size(), fin.history.i.size());  // the contact history carried over
  const Continuation p = read_continuation(b);
  EXPECT_EQ(p.continues, first);
  EXPECT_NE(p.changes.find("cell.shear_speed = 0.03799"), std::string::npos) << p.changes;
  EXPECT_NE(p.changes.find(" -> 0.02; "), std::string::npos) << p.changes;
  EXPECT_NE(p.changes.find("material.friction"), std::string::npos) << p.changes;
  // What the fill fixed stays fixed.
  EXPECT_EQ(sh(bin + "/lsc-shear -q -i " + first + " -o " + at("stage_c.h5") +
               " --end-time 0.3 --set cell.size=[6,7,9]"),
            2);
  EXPECT_NE(last_stderr().find("cell.size"), std::string::npos) << last_stderr();
}

TEST(Shear, ResumeAfterAKillEqualsAnUninterruptedRun) {
  make_filled();
  const std::string settings =
      " -q -i " + at("filled.h5") + " --set shear.output_interval=0.05 --set shear.checkpoint_interval=0.15";
  const std::string common = settings + " --end-time 0.6";
  ASSERT_EQ(sh(bin + "/lsc-shear" + common + " -o " + at("straight.h5")), 0) << last_stderr();
  // Start a second run, kill it hard once two segments are on disk.
  const std::string out = at("killed.h5");
  const pid_t pid = fork();
  if (pid == 0) {
    execl((bin + "/lsc-shear").c_str(), "lsc-shear", "-q", "-i", at("filled.h5").c_str(), "--end-time", "0.6",
          "--set", "shear.output_interval=0.05", "--set", "shear.checkpoint_interval=0.15", "-o", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out + ".partial/seg_00001.h5") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(out));  // nothing that looks complete
  // A resume with other settings is refused, naming them; the checkpoints stay.
  for (const auto& [flags, key] : std::vector<std::pair<std::string, std::string>>{
           {settings + " --end-time 1.0", "shear.end_time"}, {common + " --mu 0.5", "material.friction"}}) {
    EXPECT_EQ(sh(bin + "/lsc-shear" + flags + " --resume -o " + out), kExitUsage);
    EXPECT_NE(last_stderr().find(key), std::string::npos) << last_stderr();
    EXPECT_NE(last_stderr().find("--extend"), std::string::npos) << last_stderr();
    EXPECT_TRUE(fs::exists(out + ".partial/seg_00000.h5"));
  }
  // --finish ends a copy of the checkpoints at the last one: the snapshots so
  // far, the time reached recorded as the end time.
  const std::string cut = at("cut.h5");
  fs::copy(out + ".partial", cut + ".partial", fs::copy_options::recursive);
  EXPECT_EQ(sh(bin + "/lsc-shear" + common + " --finish -o " + cut), kExitUsage);  // needs --resume
  // No checkpoint to end at: refused before anything is written.
  { std::ofstream(at("none.h5.log")) << "an earlier run's log"; }
  EXPECT_EQ(sh(bin + "/lsc-shear" + common + " --resume --finish -o " + at("none.h5")), 1);
  EXPECT_NE(last_stderr().find("no checkpoint"), std::string::npos) << last_stderr();
  EXPECT_EQ(file_bytes(at("none.h5.log")), "an earlier run's log");
  EXPECT_FALSE(fs::exists(at("none.h5.partial")));
  // The scene's window (400-500 s) lies after the time reached: refused, checkpoints kept.
  EXPECT_EQ(sh(bin + "/lsc-shear" + common + " --resume --finish -o " + cut), kExitUsage);
  EXPECT_NE(last_stderr().find("coarsegrain.window"), std::string::npos) << last_stderr();
  EXPECT_TRUE(fs::exists(cut + ".partial/seg_00000.h5"));
  ASSERT_EQ(
      sh(bin + "/lsc-shear" + common + " --resume --finish --set coarsegrain.window=[0.1,0.6] -o " + cut), 0)
      << last_stderr();
  EXPECT_FALSE(fs::exists(cut + ".partial"));
  {
    const h5::File fc = open_checked(cut, "snapshots"), fa = open_checked(at("straight.h5"), "snapshots");
    const State end = read_state(fc.open_group("final"));
    const SnapshotReader rc(fc), ra(fa);
    EXPECT_GE(end.time, 0.3 - 1e-9);  // two segments of 0.15 s at least
    EXPECT_LT(end.time, 0.6 - 1e-9);
    const SceneConfig used = parse_config(read_provenance(fc).config_toml, cut);
    EXPECT_NEAR(used.end_time, end.time, 1e-12);
    EXPECT_NEAR(used.window_end, end.time, 1e-12);  // the window cut at the time reached
    EXPECT_NEAR(used.window_begin, 0.1, 1e-12);
    ASSERT_EQ(rc.size(), static_cast<std::size_t>(std::llround(end.time / 0.05)) + 1);
    EXPECT_EQ(rc.read(rc.size() - 1).x, ra.read(rc.size() - 1).x);
  }
  ASSERT_EQ(sh(bin + "/lsc-shear" + common + " --resume -o " + out), 0) << last_stderr();
  EXPECT_NE(last_stderr().find("resuming"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + ".partial"));
  const h5::File a = open_checked(at("straight.h5"), "snapshots"), b = open_checked(out, "snapshots");
  const SnapshotReader ra(a), rb(b);
  ASSERT_EQ(ra.size(), 13u);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t k = 0; k < ra.size(); ++k) {
    const Snapshot sa = ra.read(k), sb = rb.read(k);
    EXPECT_EQ(sa.time, sb.time);
    EXPECT_EQ(sa.x, sb.x) << "snapshot " << k;
    EXPECT_EQ(sa.w, sb.w) << "snapshot " << k;
    EXPECT_EQ(sa.contacts.size(), sb.contacts.size());
  }
}

TEST(Stages, BadInputGivesOneLineErrorAndLeavesOutputsUntouched) {
  make_filled();
  // An existing output that must survive every failed run.
  const std::string out = at("keep.h5");
  { std::ofstream(out) << "precious"; }
  const std::string before = file_bytes(out);
  std::ofstream(at("garbage.h5")) << "not hdf5";
  const std::string fill = bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + out;
  const std::string shear = bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out + " --end-time 0.01";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {bin + "/lsc-fill -q -i " + at("missing.h5") + " -o " + out, "missing.h5"},
      {bin + "/lsc-fill -q -i " + at("garbage.h5") + " -o " + out, "garbage.h5"},
      {bin + "/lsc-shear -q -i " + at("particles.h5") + " -o " + out, "expected 'state'"},
      {fill + " --mu -0.1", "friction"},
      {fill + " --mu nan", "friction"},
      {bin + "/lsc-generate --aspect-ratio 0 -o " + out, "aspect"},
      {shear + " --dt 0.001", "stability"},
      {shear + " --dt -1", "dt"},
      {bin + "/lsc-generate --set particles.spread=2 -o " + out, "spread"},
      {bin + "/lsc-fill -q --set cell.size=[3,3,2] -i " + at("particles.h5") + " -o " + out, "cannot place"},
      // A_n = 0.01 s sheared to 17 km/s before the bound knew the damping.
      {shear + " --set material.damping=0.01", "stability bound"},
      {bin + "/lsc-generate --count 4294967356 -o " + out, "out of range"},
      {bin + "/lsc-generate --aspect-ratio 4294967297 -o " + out, "out of range"},
      {bin + "/lsc-generate --config " + test::workdir().string() + " -o " + out, "not a scene file"},
  };
  for (const auto& [cmd, word] : cases) {
    const int rc = sh(cmd);
    const std::string err = last_stderr();
    EXPECT_NE(rc, 0) << cmd;
    EXPECT_NE(err.find(word), std::string::npos) << cmd << "\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << cmd << "\n" << err;
    EXPECT_EQ(file_bytes(out), before) << cmd;
  }
  // Overlapping initial particles are refused by lsc-shear.
  {
    h5::File f = h5::File::open(at("filled.h5"));
    State s = read_state(f.open_group("state"));
    const SceneConfig c = parse_config(read_provenance(f).config_toml, "filled");
    for (std::size_t b = 0; b < s.num_bodies(); ++b)
      if (!s.bodies.kinematic[b]) {
        s.bodies.x[b + 1] = s.bodies.x[b] + Vec3(1e-3, 0, 0);
        break;
      }
    update_sphere_positions(s);
    h5::AtomicFile bad(at("overlap.h5"));
    write_provenance(bad.file(), "state", {"test", "test", c.to_toml()});
    write_state(bad.file().create_group("state"), s);
    bad.commit();
  }
  // A file of another schema version is refused by name.
  fs::copy_file(at("filled.h5"), at("version.h5"), fs::copy_options::overwrite_existing);
  h5::File::open(at("version.h5"), h5::Mode::ReadWrite).set_attr("schema_version", int64_t(99));
  EXPECT_NE(sh(bin + "/lsc-shear -q -i " + at("version.h5") + " -o " + out), 0);
  EXPECT_NE(last_stderr().find("version"), std::string::npos) << last_stderr();
  EXPECT_EQ(file_bytes(out), before);
  EXPECT_NE(sh(bin + "/lsc-shear -q -i " + at("overlap.h5") + " -o " + out), 0);
  EXPECT_NE(last_stderr().find("overlapping"), std::string::npos) << last_stderr();
  EXPECT_EQ(file_bytes(out), before);
}

// A particle thrown at 50 m/s (above 10 x the largest physical speed) stops
// the shear with one line naming it; nothing is written; a NaN in a
// snapshot is refused by the readers downstream.
TEST(Stages, GuardsStopABrokenRunAndReadersRefuseNaN) {
  make_filled();
  {
    h5::File f = h5::File::open(at("filled.h5"));
    State s = read_state(f.open_group("state"));
    const SceneConfig c = parse_config(read_provenance(f).config_toml, "filled");
    std::size_t b = 0;
    while (s.bodies.kinematic[b]) ++b;
    s.bodies.v[b] = Vec3(0, 0, 50);
    h5::AtomicFile bad(at("thrown.h5"));
    write_provenance(bad.file(), "state", {"test", "test", c.to_toml()});
    write_state(bad.file().create_group("state"), s);
    bad.commit();
  }
  const std::string out = at("guarded.h5");
  EXPECT_EQ(sh(bin + "/lsc-shear -q -i " + at("thrown.h5") + " -o " + out + " --end-time 0.2"), 1);
  const std::string err = last_stderr();
  EXPECT_NE(err.find("guard: body"), std::string::npos) << err;
  EXPECT_NE(err.find("speed"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
  // NaN in one velocity of a snapshot: lsc-coarsegrain refuses the file.
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + at("nan.h5") +
               " --end-time 0.1 --set shear.output_interval=0.05"),
            0);
  if (sh("/usr/bin/python3 -c 'import h5py'") != 0) GTEST_SKIP() << "no h5py to write the NaN";
  ASSERT_EQ(sh("/usr/bin/python3 -c \"import h5py; f = h5py.File('" + at("nan.h5") +
               "', 'r+'); f['snapshots/v'][1, 200, 0] = float('nan')\""),
            0);
  EXPECT_EQ(sh(bin + "/lsc-coarsegrain --window 0 0.1 --input " + at("nan.h5") + " --output " +
               at("nan_fields.h5")),
            1);
  EXPECT_NE(last_stderr().find("snapshots/v"), std::string::npos) << last_stderr();
  EXPECT_NE(last_stderr().find("non-finite"), std::string::npos) << last_stderr();
  EXPECT_FALSE(fs::exists(at("nan_fields.h5")));
}

// Faults that must lose nothing: a full disk (a file-size limit here), a
// stop signal, a second writer, an output that is an input or lies in a
// missing folder, and temporaries left by a killed run.
TEST(Stages, FaultsAreCleanStopsThatKeepTheRun) {
  make_filled();
  const std::string dir = at("faults");
  fs::create_directories(dir);
  const std::string out = dir + "/s.h5", common = " -q -i " + at("filled.h5") + " -o " + out +
                                                  " --end-time 0.6 --set shear.output_interval=0.05"
                                                  " --set shear.checkpoint_interval=0.15";
  auto leftovers = [&] {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n.find(".tmp.") != std::string::npos || n.find(".lock") != std::string::npos) found.push_back(n);
    }
    return found;
  };
  // Full disk: writes fail with EFBIG under a file-size limit, at limits
  // 20 KiB apart, so that the failure falls in different calls (a write, or
  // the close of a dataset that writes its cached chunks; an ignored failed
  // close let later writes crash inside HDF5).
  for (int kib = 40; kib <= 300; kib += 20) {
    EXPECT_EQ(sh("bash -c \"ulimit -f " + std::to_string(kib) + "; trap '' XFSZ; exec " + bin + "/lsc-shear" +
                 common + "\""),
              1)
        << kib << " KiB";
    const std::string full = last_stderr();
    EXPECT_NE(full.find("File too large"), std::string::npos) << full;
    EXPECT_EQ(std::count(full.begin(), full.end(), '\n'), 1) << full;
    EXPECT_FALSE(fs::exists(out));
    ASSERT_TRUE(leftovers().empty()) << leftovers()[0];
    fs::remove_all(out + ".partial");
    fs::remove(out + ".log");
  }
  // A stop signal once a checkpoint is on disk: exit 128 + 15, checkpoints kept.
  const std::string err_file = at("signal.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    if (!std::freopen(err_file.c_str(), "w", stderr)) _exit(126);
    execl((bin + "/lsc-shear").c_str(), "lsc-shear", "-q", "-i", at("filled.h5").c_str(), "-o", out.c_str(),
          "--end-time", "0.6", "--set", "shear.output_interval=0.05", "--set",
          "shear.checkpoint_interval=0.15", static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out + ".partial/seg_00000.h5") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  std::ifstream sig(err_file);
  const std::string msg((std::istreambuf_iterator<char>(sig)), {});
  EXPECT_NE(msg.find("stopped by signal 15"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--resume"), std::string::npos) << msg;
  EXPECT_TRUE(fs::exists(out + ".partial/seg_00000.h5"));
  EXPECT_TRUE(leftovers().empty()) << leftovers()[0];
  // A temporary of a killed run (its process gone) is removed by the next run.
  { std::ofstream(out + ".tmp.4194303") << "left by a SIGKILL"; }
  ASSERT_EQ(sh(bin + "/lsc-shear" + common + " --resume"), 0) << last_stderr();
  EXPECT_NE(last_stderr().find("resuming"), std::string::npos) << last_stderr();
  EXPECT_TRUE(leftovers().empty()) << leftovers()[0];
  // A second writer of the same output is refused at once.
  const int fd = ::open((out + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  EXPECT_EQ(sh(bin + "/lsc-generate -o " + out), 1);
  EXPECT_NE(last_stderr().find("another process"), std::string::npos) << last_stderr();
  ::close(fd);
  // An output that is an input, or in a folder that does not exist.
  const std::string before = file_bytes(out);
  EXPECT_EQ(sh(bin + "/lsc-coarsegrain --input " + out + " --output " + out), kExitUsage);
  EXPECT_NE(last_stderr().find("also an input"), std::string::npos) << last_stderr();
  EXPECT_EQ(file_bytes(out), before);
  EXPECT_EQ(sh(bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + at("no/such/dir/f.h5")), kExitUsage);
  EXPECT_NE(last_stderr().find("does not exist"), std::string::npos) << last_stderr();
}
