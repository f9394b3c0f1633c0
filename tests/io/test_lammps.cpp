// LAMMPS data files and dumps (libcommon/lammps): a state survives the round
// trip through a data file (bodies, radii, velocities, walls, rods across
// the periodic boundary), LIGGGHTS' granular layout is read, bad files are
// refused with the line, and lsc-dump | lsc-import do the same as tools.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "libcommon/analysis/profiles.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/lammps.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#include "scenes.hpp"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

// Rods of 3 spheres in a box periodic in x, with two wall spheres.
State rod_state() {
  State s = lsc::test::random_gas(20, 3, 1e-3, 8e-3, 0.3, 11, {true, false, false});
  add_wall_sphere(s, Vec3(1e-3, 1e-3, -0.6e-3), 0.5e-3, Vec3(0.02, 0, 0));
  add_wall_sphere(s, Vec3(2e-3, 1e-3, -0.6e-3), 0.5e-3, Vec3(0.02, 0, 0));
  // One rod straddling the periodic boundary x = 0 (spheres on both sides).
  s.bodies.x[0].x() = 0.2e-3;
  s.bodies.q[0] = Quat::FromTwoVectors(Vec3::UnitZ(), Vec3::UnitX());
  update_sphere_positions(s);
  return s;
}

State round_trip(const State& s) {
  std::stringstream io;
  write_lammps_data(io, s, "test");
  return read_lammps_data(io, "test.data", s);
}

}  // namespace

TEST(Lammps, DataFileRoundTripKeepsBodiesRadiiAndVelocities) {
  const State a = rod_state(), b = round_trip(a);
  ASSERT_EQ(b.num_bodies(), a.num_bodies());
  ASSERT_EQ(b.num_spheres(), a.num_spheres());
  for (std::size_t k = 0; k < a.num_bodies(); ++k) {
    EXPECT_EQ(b.bodies.kinematic[k], a.bodies.kinematic[k]);
    EXPECT_EQ(b.bodies.count[k], a.bodies.count[k]);
    EXPECT_LT((b.bodies.v[k] - a.bodies.v[k]).norm(), 1e-12 * (1 + a.bodies.v[k].norm())) << k;
    if (a.bodies.kinematic[k]) continue;
    EXPECT_NEAR(b.bodies.mass[k], a.bodies.mass[k], 1e-12 * a.bodies.mass[k]);
    EXPECT_LT((b.bodies.w[k] - a.bodies.w[k]).norm(), 1e-10 * (1 + a.bodies.w[k].norm())) << k;
    // The same axis (up to its sign) on body z, and the same centre
    // (across the periodic boundary: modulo the box).
    EXPECT_NEAR(std::abs(body_axis(b.bodies.q[k]).dot(body_axis(a.bodies.q[k]))), 1, 1e-12) << k;
    Vec3 d = b.bodies.x[k] - a.bodies.x[k];
    d.x() -= std::round(d.x() / 8e-3) * 8e-3;
    EXPECT_LT(d.norm(), 1e-15) << k;
  }
  for (std::size_t i = 0; i < a.num_spheres(); ++i) EXPECT_EQ(b.spheres.r[i], a.spheres.r[i]);
  EXPECT_EQ(b.domain.hi, a.domain.hi);
}

TEST(Lammps, GranularLayoutRoundTripsSpheresAndRefusesRods) {
  State a = lsc::test::random_gas(30, 1, 1e-3, 8e-3, 0.3, 12, {true, false, false});
  add_wall_sphere(a, Vec3(1e-3, 1e-3, -0.6e-3), 0.5e-3, Vec3(0.02, 0, 0));
  std::stringstream io;
  write_lammps_data(io, a, "g", true);
  const State b = read_lammps_data(io, "g.data", a);
  ASSERT_EQ(b.num_bodies(), a.num_bodies());
  for (std::size_t k = 0; k < a.num_bodies(); ++k) {
    EXPECT_LT((b.bodies.x[k] - a.bodies.x[k]).norm(), 1e-18);
    EXPECT_LT((b.bodies.v[k] - a.bodies.v[k]).norm(), 1e-15);
    EXPECT_EQ(b.bodies.kinematic[k], a.bodies.kinematic[k]);
  }
  std::stringstream rods;
  EXPECT_THROW(write_lammps_data(rods, rod_state(), "r", true), Error);
}

TEST(Lammps, ReadsLiggghtsGranularDataFiles) {
  State base;
  base.material.density = 2500;
  std::istringstream in(R"(LIGGGHTS data file
3 atoms
2 atom types
0 0.01 xlo xhi
0 0.01 ylo yhi
0 0.02 zlo zhi

Atoms # granular

1 1 0.002 2500 0.005 0.005 0.005
2 1 0.002 2500 0.005 0.005 0.008 0 0 0
3 2 0.004 2500 0.005 0.005 0.001

Velocities

1 0.1 0 0 0 0 5
2 0 0 0
3 0.02 0 0
)");
  const State s = read_lammps_data(in, "g.data", base);
  ASSERT_EQ(s.num_bodies(), 3u);
  EXPECT_FALSE(s.bodies.kinematic[0]);
  EXPECT_TRUE(s.bodies.kinematic[2]);
  EXPECT_EQ(s.spheres.r[2], 0.002);
  EXPECT_EQ(s.bodies.v[0], Vec3(0.1, 0, 0));
  EXPECT_EQ(s.bodies.w[0], Vec3(0, 0, 5));
  EXPECT_NEAR(s.bodies.mass[0], 2500 * kPi / 6 * 8e-9, 1e-18);
}

TEST(Lammps, BadDataFilesAreRefusedWithTheLine) {
  State base;
  base.material.density = 2500;
  const std::string head = "t\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\nAtoms # granular\n\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "1 1 0.1 2500 0.5 0.5 0.5\n", "ends after 1 of 2 atoms"},
      {head + "1 1 0.1 2500 0.5 0.5 nan\n2 1 0.1 2500 0.5 0.5 0.8\n", "line 8: non-finite"},
      {head + "1 1 0.1 2500 0.5 0.5 0.5\n1 1 0.1 2500 0.5 0.5 0.8\n", "appears twice"},
      {head + "1 1 0.1 1000 0.5 0.5 0.5\n2 1 0.1 2500 0.5 0.5 0.8\n", "material.density"},
      {head + "1 1 0.1 2500 0.5 x 0.5\n2 1 0.1 2500 0.5 0.5 0.8\n", "'x' is not a number"},
      {head + "1 1 0.1 2500 0.5 0.5\n", "expected id type diameter"},
      {head + "1 1 0.1 2500 0.5 0.5 0.5\n2 1 0.1 2500 0.5 0.5 0.8\nVelocities\n\n1 0 0 0\n",
       "Velocities section ends after 1 of 2"},
      {"t\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n0 0 0 xy xz yz\nAtoms # granular\n\n1 1 0.1 2500 "
       "0.5 0.5 0.5\n",
       "triclinic"},
      {"t\n0 1 xlo xhi\n", "no atom count"},
      {"t\n3 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\nAtoms # hybrid\n\n"
       "1 1 0.1 0.1 0.1 0.1 2500 7\n2 1 0.2 0.1 0.1 0.1 2500 7\n3 1 0.2 0.3 0.1 0.1 2500 7\n",
       "is not a rod"},
  };
  for (const auto& [text, message] : cases) {
    std::istringstream in(text);
    try {
      (void)read_lammps_data(in, "bad.data", base);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.data"), std::string::npos) << e.what();
    }
  }
}

TEST(Lammps, DumpsHaveOneRowPerSphereOrParticle) {
  const State s = rod_state();
  std::stringstream sp, pa;
  write_lammps_dump_spheres(sp, s, 7);
  write_lammps_dump_particles(pa, s, 7);
  auto rows_after_header = [](std::stringstream& in, const std::string& columns) {
    std::string line;
    int rows = -1;
    while (std::getline(in, line)) {
      if (rows >= 0) ++rows;
      if (line == "ITEM: ATOMS " + columns) rows = 0;
    }
    return rows;
  };
  EXPECT_EQ(rows_after_header(sp, "id mol type x y z vx vy vz radius"), int(s.num_spheres()));
  EXPECT_EQ(rows_after_header(pa, "id type x y z vx vy vz quatw quati quatj quatk shapex shapey shapez"),
            int(s.num_bodies()));
}

// The particle dump's values: centre, quaternion (w i j k, body to world)
// and the shape as full lengths (LAMMPS's convention, which OVITO halves):
// diameter, diameter, tip-to-tip length = count * diameter for a chain of
// touching spheres.
TEST(Lammps, ParticleDumpHoldsOrientationAndFullLengths) {
  const State s = rod_state();
  std::stringstream pa;
  write_lammps_dump_particles(pa, s, 7);
  std::string line;
  while (std::getline(pa, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
  }
  for (std::size_t b = 0; b < s.num_bodies(); ++b) {
    ASSERT_TRUE(std::getline(pa, line));
    std::istringstream row(line);
    std::vector<double> v(15);
    for (double& x : v) row >> x;
    ASSERT_TRUE(row) << line;
    const Scalar d = 2 * s.spheres.r[s.bodies.first[b]];
    EXPECT_EQ(v[0], double(b + 1));
    EXPECT_NEAR(v[5], s.bodies.v[b].x(), 1e-9 * (1 + std::abs(s.bodies.v[b].x())));
    const Quat& q = s.bodies.q[b];
    EXPECT_NEAR(v[8], q.w(), 1e-8);
    EXPECT_NEAR(v[9], q.x(), 1e-8);
    EXPECT_NEAR(v[10], q.y(), 1e-8);
    EXPECT_NEAR(v[11], q.z(), 1e-8);
    EXPECT_NEAR(v[12], d, 1e-9 * d);
    EXPECT_NEAR(v[13], d, 1e-9 * d);
    EXPECT_NEAR(v[14], s.bodies.count[b] * d, 1e-8 * d) << "body " << b;
  }
  // Body 0 lies along x: its quaternion turns body z onto world x.
  EXPECT_NEAR((s.bodies.q[0] * Vec3::UnitZ() - Vec3::UnitX()).norm(), 0, 1e-12);
}

TEST(Lammps, DumpAndImportToolsRoundTripAStateFile) {
  // A filled tiny cell of rods, through lsc-dump and lsc-import.
  const fs::path dir = fs::temp_directory_path() / ("lsc_lammps_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bin = LSC_BIN_DIR, d = dir.string(),
                    scene = std::string(LSC_SOURCE_DIR) + "/pipelines/tiny.toml";
  auto sh = [](const std::string& c) {
    const int rc = std::system(c.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  ASSERT_EQ(sh(bin + "/lsc-generate --config " + scene + " --aspect-ratio 3 --count 30 -o " + d + "/p.h5"),
            0);
  ASSERT_EQ(sh(bin + "/lsc-fill -q -i " + d + "/p.h5 -o " + d + "/a.h5"), 0);
  ASSERT_EQ(sh(bin + "/lsc-dump --input " + d + "/a.h5 --data " + d + "/a.data --dump " + d + "/a.dump"), 0);
  ASSERT_EQ(sh(bin + "/lsc-import --data " + d + "/a.data -o " + d + "/b.h5 --config " + scene), 0);
  const State s = read_state(open_checked(d + "/a.h5", "state").open_group("state"));
  const State b = read_state(open_checked(d + "/b.h5", "state").open_group("state"));
  ASSERT_EQ(b.num_spheres(), s.num_spheres());
  for (std::size_t i = 0; i < s.num_spheres(); ++i) {
    EXPECT_EQ(b.spheres.r[i], s.spheres.r[i]);
    Vec3 dx = b.spheres.x[i] - s.spheres.x[i];
    const Scalar lx = s.domain.hi[0] - s.domain.lo[0];
    dx.x() -= std::round(dx.x() / lx) * lx;
    EXPECT_LT(dx.norm(), 1e-12) << i;
  }
  const SceneConfig imported =
      parse_config(read_provenance(open_checked(d + "/b.h5", "state")).config_toml, "b");
  EXPECT_EQ(imported.count, 30);
  EXPECT_EQ(imported.aspect_ratio, 3);
  // Refused: the input as output, a file that is not a data file, a box
  // that is not the scene's cell.
  EXPECT_EQ(sh(bin + "/lsc-dump --input " + d + "/a.h5 --data " + d + "/a.h5 2>/dev/null"), 2);
  EXPECT_EQ(sh(bin + "/lsc-import --data " + d + "/a.h5 -o " + d + "/c.h5 2>/dev/null"), 1);
  EXPECT_EQ(sh(bin + "/lsc-import --data " + d + "/a.data -o " + d + "/c.h5 2>/dev/null"),
            2);  // built-in cell
  EXPECT_FALSE(fs::exists(dir / "c.h5"));
  fs::remove_all(dir);
}
