// The generate, fill and shear programs on a small cell: statistics of the
// sizes, a settled bed, walls dragging their neighbours, bitwise resume after
// a kill, and the one-line errors that leave existing outputs untouched.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include <algorithm>
#include <thread>

#include "libcommon/h5.hpp"
#include "libcommon/rigid_body.hpp"
#include "libcommon/schema.hpp"
#include "libcommon/shear_cell.hpp"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

const std::string bin = LSC_BIN_DIR;
const std::string kCell = " --set cell.size=[6,7,8] --count 150 ";

fs::path workdir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("lsc_stages_" + std::to_string(getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}
std::string at(const std::string& name) { return (workdir() / name).string(); }

int sh(const std::string& cmd) {
  const int rc = std::system((cmd + " 2>" + at("stderr.txt")).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string last_stderr() {
  std::ifstream in(at("stderr.txt"));
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return all;
}

// particles.h5 and filled.h5 of the small cell, made once.
void make_filled() {
  static bool done = false;
  if (done) return;
  ASSERT_EQ(sh(bin + "/lsc-generate" + kCell + "-o " + at("particles.h5")), 0) << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + at("filled.h5") + " --mu 0.3"), 0)
      << last_stderr();
  done = true;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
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

TEST(Shear, ExtendContinuesAPreviousRun) {
  make_filled();
  const std::string first = at("extend_a.h5"), second = at("extend_b.h5");
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + first +
               " --end-time 0.2 --set shear.output_interval=0.1"),
            0)
      << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-shear -q --extend " + first + " -o " + second + " --end-time 0.4"), 0) << last_stderr();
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
}

TEST(Shear, ResumeAfterAKillEqualsAnUninterruptedRun) {
  make_filled();
  const std::string common = " -q -i " + at("filled.h5") +
                             " --end-time 0.6 --set shear.output_interval=0.05 --set shear.checkpoint_interval=0.15";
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
