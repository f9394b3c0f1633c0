// HDF5 layer and file schema: round trips, atomic output, validation errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"

namespace fs = std::filesystem;
using namespace lsc;

namespace {

// A fresh directory under /tmp per test, removed afterwards.
class Schema : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path("/tmp") / ("lsc_test_schema_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Runs f, expects an lsc::Error whose message contains every needle.
void expect_error(const std::function<void()>& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no lsc::Error thrown";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const std::string& n : needles) EXPECT_NE(m.find(n), std::string::npos) << m;
    if (std::getenv("LSC_SHOW_ERRORS")) std::printf("  error: %s\n", m.c_str());
  }
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A state with a 3-sphere rod, a single sphere, a wall sphere and a contact history.
State make_state() {
  State s;
  s.domain.lo = Vec3(-0.01, 0, 0.002);
  s.domain.hi = Vec3(0.1, 0.05, 0.08);
  s.domain.periodic = {true, false, true};
  s.material = Material{2.5e7, 0.3, 1100, 0.55, 3e-5};
  s.gravity = Vec3(0.25, 0, -9.81);
  s.time = 1.25;
  s.step = 123456789012LL;
  const Scalar r = 1e-3;
  const Quat q(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  add_body(s, Vec3(0.02, 0.01, 0.03), q, {Vec3(0, 0, -2 * r), Vec3::Zero(), Vec3(0, 0, 2 * r)}, {r, r, r},
           1100);
  add_body(s, Vec3(0.05, 0.02, 0.04), Quat::Identity(), {Vec3::Zero()}, {1.5 * r}, 1100);
  add_wall_sphere(s, Vec3(0.03, 0.0, 0.003), 2 * r, Vec3(0.1, 0, 0));
  s.bodies.v[0] = Vec3(0.1, -0.2, 0.3);
  s.bodies.w[0] = Vec3(5, -6, 7);
  s.bodies.v[1] = Vec3(-1e-3, 2e-3, 0);
  s.bodies.w[1] = Vec3(0, 1, 0);
  update_sphere_positions(s);
  s.history.i = {0, 1, 3};
  s.history.j = {3, 2, 4};
  s.history.spring = {Vec3(1e-3, -2e-3, 5e-4), Vec3(0, 0, 0), Vec3(-7e-5, 1e-9, 3e-3)};
  return s;
}

void expect_same_state(const State& a, const State& b) {
  EXPECT_EQ(a.domain.lo, b.domain.lo);
  EXPECT_EQ(a.domain.hi, b.domain.hi);
  EXPECT_EQ(a.domain.periodic, b.domain.periodic);
  EXPECT_EQ(a.material.youngs, b.material.youngs);
  EXPECT_EQ(a.material.poisson, b.material.poisson);
  EXPECT_EQ(a.material.density, b.material.density);
  EXPECT_EQ(a.material.friction, b.material.friction);
  EXPECT_EQ(a.material.damping, b.material.damping);
  EXPECT_EQ(a.gravity, b.gravity);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.step, b.step);
  ASSERT_EQ(a.num_bodies(), b.num_bodies());
  for (std::size_t i = 0; i < a.num_bodies(); ++i) {
    EXPECT_EQ(a.bodies.x[i], b.bodies.x[i]) << i;
    EXPECT_EQ(a.bodies.v[i], b.bodies.v[i]) << i;
    EXPECT_EQ(a.bodies.w[i], b.bodies.w[i]) << i;
    EXPECT_EQ(a.bodies.q[i].coeffs(), b.bodies.q[i].coeffs()) << i;
    EXPECT_EQ(a.bodies.mass[i], b.bodies.mass[i]) << i;
    EXPECT_EQ(a.bodies.inertia[i], b.bodies.inertia[i]) << i;
  }
  EXPECT_EQ(a.bodies.first, b.bodies.first);
  EXPECT_EQ(a.bodies.count, b.bodies.count);
  EXPECT_EQ(a.bodies.kinematic, b.bodies.kinematic);
  ASSERT_EQ(a.num_spheres(), b.num_spheres());
  for (std::size_t i = 0; i < a.num_spheres(); ++i) {
    EXPECT_EQ(a.spheres.x[i], b.spheres.x[i]) << i;
    EXPECT_EQ(a.spheres.offset[i], b.spheres.offset[i]) << i;
  }
  EXPECT_EQ(a.spheres.r, b.spheres.r);
  EXPECT_EQ(a.spheres.body, b.spheres.body);
  EXPECT_EQ(a.history.i, b.history.i);
  EXPECT_EQ(a.history.j, b.history.j);
  EXPECT_EQ(a.history.spring, b.history.spring);
}

// Contacts that differ per snapshot k, `n` of them.
std::vector<Contact> make_contacts(int k, int n, int n_spheres, int n_bodies) {
  std::vector<Contact> c(n);
  for (int i = 0; i < n; ++i) {
    const double f = k * 1000.0 + i;
    c[i] = Contact{i % n_spheres,
                   (i + 1 + k) % n_spheres,
                   i % n_bodies,
                   (i + k) % n_bodies,
                   Vec3(1e-4 * f, -2e-4, 3e-7 * i),
                   Vec3(std::sin(f), std::cos(f), 1e-3 * f),
                   Vec3(i % 3 == 0 ? 0.11 : 0.0, 0, 0)};
  }
  return c;
}

}  // namespace

TEST_F(Schema, StateRoundTripWithRodWallAndHistory) {
  const State s = make_state();
  ASSERT_EQ(s.bodies.count[0], 3);            // the rod
  ASSERT_TRUE(std::isinf(s.bodies.mass[2]));  // the wall sphere
  {
    h5::File f = h5::File::create(file("state.h5"));
    write_provenance(f, "state", {"lsc-test", "lsc-test --x 1", "[scene]\nname = \"t\"\n"});
    write_state(f.create_group("state"), s);
  }
  h5::File f = h5::File::open(file("state.h5"));
  check_kind(f, "state");
  const State r = read_state(f.open_group("state"));
  expect_same_state(s, r);
  EXPECT_TRUE(std::isinf(r.bodies.mass[2]));
  EXPECT_GT(r.bodies.mass[2], 0);
  EXPECT_TRUE(std::isinf(r.bodies.inertia[2].x()));
  EXPECT_EQ(r.bodies.kinematic[2], 1);
  EXPECT_EQ(r.bodies.kinematic[0], 0);
  // Units travel with the data.
  const h5::Group g = f.open_group("state");
  EXPECT_EQ(g.units("bodies/x"), "m");
  EXPECT_EQ(g.units("bodies/v"), "m/s");
  EXPECT_EQ(g.units("bodies/mass"), "kg");
  EXPECT_EQ(g.units("history/spring"), "N");
  EXPECT_EQ(g.open_group("material").attr_string("youngs_units"), "Pa");
  EXPECT_EQ(g.attr_string("time_units"), "s");
  // Provenance.
  const Provenance p = read_provenance(f);
  EXPECT_EQ(p.program, "lsc-test");
  EXPECT_EQ(p.command_line, "lsc-test --x 1");
  EXPECT_EQ(p.config_toml, "[scene]\nname = \"t\"\n");
  EXPECT_EQ(f.attr_string("program_version"), LSC_VERSION);
  EXPECT_EQ(f.attr_string("created").size(), 20u);  // YYYY-MM-DDTHH:MM:SSZ
  EXPECT_EQ(f.attr_string("kind"), "state");
  EXPECT_EQ(f.attr_string("schema"), "lsc");
  EXPECT_EQ(f.attr_int("schema_version"), kSchemaVersion);
}

TEST_F(Schema, DatasetHelpersRoundTripAndCompress) {
  std::vector<double> big(200000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = 1e-3 * double(i % 977);
  std::vector<int64_t> i64{-5, 0, int64_t(1) << 40};
  std::vector<uint8_t> u8{0, 1, 255};
  std::vector<Quat> q{Quat(0.5, -0.5, 0.5, 0.5), Quat::Identity()};
  {
    h5::File f = h5::File::create(file("h.h5"));
    f.write("a/big", big, "m");
    f.write("a/i64", i64);
    f.write("a/u8", u8);
    f.write("a/q", q);
    f.write("a/empty", std::vector<Vec3>{}, "m");
    f.set_attr("pi", 3.25, "rad");
    f.set_attr("n", int64_t(-7));
    for (int k = 0; k < 3; ++k) f.append_rows("ext", std::vector<double>{1.0 * k, 2.0 * k}, "s");
    f.write_string("text", "hello\nworld");
  }
  const auto size = fs::file_size(file("h.h5"));
  EXPECT_LT(size, big.size() * sizeof(double) / 2) << "gzip + shuffle should shrink this";
  h5::File f = h5::File::open(file("h.h5"));
  EXPECT_EQ(f.read_f64("a/big"), big);
  EXPECT_EQ(f.read_f64("a/big", 1000, 3), (std::vector<double>{big[1000], big[1001], big[1002]}));
  EXPECT_EQ(f.read_i64("a/i64"), i64);
  EXPECT_EQ(f.read_u8("a/u8"), u8);
  const std::vector<Quat> rq = f.read_quat("a/q");
  ASSERT_EQ(rq.size(), 2u);
  EXPECT_EQ(rq[0].coeffs(), q[0].coeffs());
  // Quaternions are stored as w,x,y,z (raw read through the C API).
  EXPECT_EQ(f.shape("a/q"), (std::vector<hsize_t>{2, 4}));
  double raw[8];
  hid_t d = H5Dopen2(f.id(), "a/q", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw), 0);
  H5Dclose(d);
  EXPECT_EQ(raw[0], q[0].w());
  EXPECT_EQ(raw[1], q[0].x());
  EXPECT_EQ(raw[4], 1.0);  // identity: w = 1 first
  EXPECT_EQ(f.units("a/q"), "1");
  EXPECT_EQ(f.shape("a/empty"), (std::vector<hsize_t>{0, 3}));
  EXPECT_TRUE(f.read_vec3("a/empty").empty());
  EXPECT_EQ(f.attr_double("pi"), 3.25);
  EXPECT_EQ(f.attr_string("pi_units"), "rad");
  EXPECT_EQ(f.attr_int("n"), -7);
  EXPECT_EQ(f.read_f64("ext"), (std::vector<double>{0, 0, 1, 2, 2, 4}));
  EXPECT_EQ(f.units("ext"), "s");
  EXPECT_EQ(f.read_string("text"), "hello\nworld");
  // Errors are one line naming the file and the object.
  expect_error([&] { f.read_f64("a/nope"); }, {file("h.h5"), "/a/nope"});
  expect_error([&] { f.read_f64("a/q"); }, {file("h.h5"), "/a/q", "expected shape"});
  expect_error([&] { f.read_f64("a/big", 199999, 5); }, {file("h.h5"), "/a/big", "out of range"});
  expect_error([&] { f.attr_double("missing"); }, {file("h.h5"), "missing"});
  expect_error([&] { f.write("x", big, "m"); }, {file("h.h5"), "/x"});  // read-only file
}

TEST_F(Schema, SnapshotSeriesRoundTrip) {
  State s = make_state();
  const int ns = int(s.num_spheres()), nb = int(s.num_bodies());
  const std::vector<int> counts{7000, 0, 12001, 3};  // crosses chunk boundaries, one empty
  std::vector<State> states;
  std::vector<SeriesRow> rows;
  {
    h5::File f = h5::File::create(file("snap.h5"));
    write_provenance(f, "snapshots", {"lsc-test", "", ""});
    SnapshotWriter w(f, s);
    for (std::size_t k = 0; k < counts.size(); ++k) {
      State sk = s;
      for (int b = 0; b < nb; ++b) {
        sk.bodies.x[b] += Vec3(1e-3 * double(k), 2e-4 * b, -1e-5);
        sk.bodies.v[b] = Vec3(double(k), b, 0.5);
        sk.bodies.w[b] = Vec3(-double(k), 0, b);
        sk.bodies.q[b] = Quat(Eigen::AngleAxisd(0.1 * double(k) + b, Vec3::UnitZ()));
      }
      sk.time = 0.5 * double(k) + 0.125;
      sk.step = 1000 * int64_t(k);
      states.push_back(sk);
      w.append(sk, make_contacts(int(k), counts[k], ns, nb));
      for (int i = 0; i < 700; ++i) {  // 2800 rows: crosses the 1024-row buffer
        SeriesRow r;
        r.time = 1e-4 * double(rows.size());
        r.kinetic_energy = 1e-6 * double(i);
        r.contacts = int64_t(rows.size()) * 3;
        r.mean_overlap = 1e-7 * double(k);
        r.wall_force_lower = Vec3(i, -1.0 * i, 2);
        r.wall_force_upper = Vec3(-1.0 * i, i, -2);
        rows.push_back(r);
        w.append_series(r);
      }
    }
    EXPECT_EQ(w.size(), counts.size());
    w.flush();
  }
  h5::File f = open_checked(file("snap.h5"), "snapshots");
  const SnapshotReader rd(f);
  ASSERT_EQ(rd.size(), counts.size());
  EXPECT_EQ(rd.num_bodies(), s.num_bodies());
  expect_same_state(rd.initial(), s);
  EXPECT_EQ(f.open_group("snapshots").units("x"), "m");
  EXPECT_EQ(f.open_group("snapshots").units("contacts/force"), "N");
  for (std::size_t k = 0; k < counts.size(); ++k) {
    EXPECT_EQ(rd.times()[k], states[k].time);
    EXPECT_EQ(rd.steps()[k], states[k].step);
    const Snapshot sn = rd.read(k);
    EXPECT_EQ(sn.time, states[k].time);
    EXPECT_EQ(sn.step, states[k].step);
    EXPECT_EQ(sn.x, states[k].bodies.x);
    EXPECT_EQ(sn.v, states[k].bodies.v);
    EXPECT_EQ(sn.w, states[k].bodies.w);
    ASSERT_EQ(sn.q.size(), s.num_bodies());
    for (int b = 0; b < nb; ++b) EXPECT_EQ(sn.q[b].coeffs(), states[k].bodies.q[b].coeffs());
    const std::vector<Contact> want = make_contacts(int(k), counts[k], ns, nb);
    ASSERT_EQ(sn.contacts.size(), want.size()) << k;
    for (std::size_t i = 0; i < want.size(); ++i) {
      const Contact &a = sn.contacts[i], &b = want[i];
      ASSERT_TRUE(a.si == b.si && a.sj == b.sj && a.bi == b.bi && a.bj == b.bj) << k << " " << i;
      ASSERT_TRUE(a.point == b.point && a.force == b.force && a.shift == b.shift) << k << " " << i;
    }
  }
  const Series se = rd.series();
  ASSERT_EQ(se.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(se.time[i], rows[i].time) << i;
    ASSERT_EQ(se.kinetic_energy[i], rows[i].kinetic_energy) << i;
    ASSERT_EQ(se.contacts[i], rows[i].contacts) << i;
    ASSERT_EQ(se.mean_overlap[i], rows[i].mean_overlap) << i;
    ASSERT_EQ(se.wall_force_lower[i], rows[i].wall_force_lower) << i;
    ASSERT_EQ(se.wall_force_upper[i], rows[i].wall_force_upper) << i;
  }
  expect_error([&] { rd.read(counts.size()); }, {file("snap.h5"), "out of range"});
}

TEST_F(Schema, SnapshotWriterContinuesAnExistingSeries) {
  const State s = make_state();
  {
    h5::File f = h5::File::create(file("c.h5"));
    SnapshotWriter w(f, s);
    w.append(s, make_contacts(0, 5, int(s.num_spheres()), int(s.num_bodies())));
  }
  {
    h5::File f = h5::File::open(file("c.h5"), h5::Mode::ReadWrite);
    SnapshotWriter w(f, s);
    EXPECT_EQ(w.size(), 1u);
    State s2 = s;
    s2.time = 9;
    w.append(s2, make_contacts(1, 2, int(s.num_spheres()), int(s.num_bodies())));
    State wrong = s;
    add_wall_sphere(wrong, Vec3::Zero(), 1e-3, Vec3::Zero());
    expect_error([&] { w.append(wrong, {}); }, {file("c.h5"), "bodies"});
    for (int i = 0; i < 3; ++i) w.append_series(SeriesRow{0.5 * i, 1.0, i, 0, Vec3::Zero(), Vec3::Ones()});
  }  // the destructor flushes the buffered series rows
  h5::File f = h5::File::open(file("c.h5"));
  const SnapshotReader rd(f);
  ASSERT_EQ(rd.size(), 2u);
  EXPECT_EQ(rd.times()[1], 9);
  EXPECT_EQ(rd.read_contacts(0).size(), 5u);
  EXPECT_EQ(rd.read_contacts(1).size(), 2u);
  EXPECT_EQ(rd.read_contacts(1)[1].sj, make_contacts(1, 2, int(s.num_spheres()), int(s.num_bodies()))[1].sj);
  const Series se = rd.series();
  ASSERT_EQ(se.size(), 3u);
  EXPECT_EQ(se.time[2], 1.0);
  EXPECT_EQ(se.contacts[1], 1);
  EXPECT_EQ(se.wall_force_upper[2], Vec3::Ones());
}

TEST_F(Schema, AtomicFileNotCommittedLeavesNothing) {
  const std::string path = file("out.h5");
  std::string tmp;
  {
    h5::AtomicFile a(path);
    tmp = a.temp_path();
    EXPECT_NE(tmp, path);
    write_provenance(a.file(), "state", {"t", "", ""});
    write_state(a.file().create_group("state"), make_state());
    EXPECT_TRUE(fs::exists(tmp));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(Schema, AtomicFileFailureKeepsExistingFile) {
  const std::string path = file("out.h5");
  { std::ofstream(path) << "previous result"; }
  try {
    h5::AtomicFile a(path);
    write_provenance(a.file(), "state", {"t", "", ""});
    const h5::Group g = a.file().create_group("state");  // still open when the stage fails
    write_state(g, make_state());
    throw std::runtime_error("stage failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(slurp(path), "previous result");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(Schema, AtomicFileCommitReplaces) {
  const std::string path = file("out.h5");
  { std::ofstream(path) << "previous result"; }
  const State s = make_state();
  std::string tmp;
  {
    h5::AtomicFile a(path);
    tmp = a.temp_path();
    write_provenance(a.file(), "state", {"t", "", ""});
    write_state(a.file().create_group("state"), s);
    a.commit();
    EXPECT_TRUE(a.committed());
  }
  EXPECT_FALSE(fs::exists(tmp));
  h5::File f = open_checked(path, "state");
  expect_same_state(read_state(f.open_group("state")), s);
}

TEST_F(Schema, AtomicFileCommitClosesOpenHandles) {
  const std::string path = file("snap.h5");
  const State s = make_state();
  std::string committed;
  {
    h5::AtomicFile a(path);
    write_provenance(a.file(), "snapshots", {"t", "", ""});
    const h5::Group root = a.file();  // a copy of the file handle
    SnapshotWriter w(root, s);
    w.append(s, make_contacts(0, 4, int(s.num_spheres()), int(s.num_bodies())));
    w.append_series(SeriesRow{});
    w.flush();
    a.commit();  // the writer and the copy are still alive
    committed = slurp(path);
    EXPECT_THROW(root.write("late", std::vector<double>{1}, "m"), Error);
  }
  EXPECT_EQ(slurp(path), committed) << "the published file changed after commit";
  h5::File f = open_checked(path, "snapshots");
  const SnapshotReader rd(f);
  EXPECT_EQ(rd.size(), 1u);
  EXPECT_EQ(rd.read_contacts(0).size(), 4u);
  EXPECT_EQ(rd.series().size(), 1u);
}

TEST_F(Schema, CheckKindRejectsBadFiles) {
  const std::string missing = file("missing.h5");
  expect_error([&] { check_kind(missing, "state"); }, {missing, "no such file"});

  const std::string text = file("text.h5");
  { std::ofstream(text) << "not hdf5 at all\n"; }
  expect_error([&] { check_kind(text, "state"); }, {text, "not an HDF5 file"});

  const std::string plain = file("plain.h5");
  { h5::File::create(plain).write("x", std::vector<double>{1}, "m"); }
  expect_error([&] { check_kind(plain, "state"); }, {plain, "not an lsc file"});

  const std::string good = file("good.h5");
  {
    h5::File f = h5::File::create(good);
    write_provenance(f, "profiles", {"t", "", ""});
  }
  EXPECT_NO_THROW(check_kind(good, "profiles"));
  expect_error([&] { check_kind(good, "state"); }, {good, "'profiles'", "'state'"});

  {
    h5::File f = h5::File::open(good, h5::Mode::ReadWrite);
    f.set_attr("schema_version", kSchemaVersion + 1);
  }
  expect_error([&] { check_kind(good, "profiles"); },
               {good, "schema_version " + std::to_string(kSchemaVersion + 1)});

  expect_error([&] { write_provenance(h5::File::create(file("k.h5")), "bogus", {}); },
               {file("k.h5"), "bogus"});
}

TEST_F(Schema, ReadStateRejectsNaNPosition) {
  State s = make_state();
  s.bodies.x[1].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string path = file("nan.h5");
  write_state(h5::File::create(path).create_group("state"), s);
  h5::File f = h5::File::open(path);
  expect_error([&] { read_state(f.open_group("state")); }, {path, "/state/bodies/x", "non-finite", "row 1"});
}

TEST_F(Schema, ReadStateRejectsBodyIndexOutOfRange) {
  State s = make_state();
  s.spheres.body[2] = 99;
  const std::string path = file("idx.h5");
  write_state(h5::File::create(path).create_group("state"), s);
  h5::File f = h5::File::open(path);
  expect_error([&] { read_state(f.open_group("state")); },
               {path, "/state/spheres/body", "99", "out of range"});
}

TEST_F(Schema, ReadStateRejectsOtherDefects) {
  const std::string path = file("bad.h5");
  {
    h5::File f = h5::File::create(path);
    write_state(f.create_group("len"), make_state());
    f.write("len/bodies/v", std::vector<Vec3>(2, Vec3::Zero()), "m/s");  // one row short
    State s = make_state();
    s.bodies.mass[0] = std::numeric_limits<double>::infinity();  // dynamic body, inf mass
    write_state(f.create_group("mass"), s);
    s = make_state();
    s.spheres.r[4] = 0;
    write_state(f.create_group("radius"), s);
    s = make_state();
    s.history.j[1] = 5;  // only 5 spheres
    write_state(f.create_group("hist"), s);
  }
  h5::File f = h5::File::open(path);
  expect_error([&] { read_state(f.open_group("len")); }, {path, "/len/bodies/v", "rows"});
  expect_error([&] { read_state(f.open_group("mass")); }, {path, "/mass/bodies/mass", "row 0"});
  expect_error([&] { read_state(f.open_group("radius")); }, {path, "/radius/spheres/r", "row 4"});
  expect_error([&] { read_state(f.open_group("hist")); }, {path, "/hist/history/j", "out of range"});
}

// A state of the linear law keeps its law and parameters, and stores none
// of the Hertz-Mindlin ones; a file without `law` is Hertz-Mindlin.
TEST_F(Schema, TheMaterialGroupHoldsTheLawAndOnlyItsParameters) {
  State s = make_state();
  s.material.law = ContactLaw::linear;
  s.material.stiffness = 1234.5;
  s.material.restitution = 0.66;
  {
    h5::File f = h5::File::create(file("linear.h5"));
    write_state(f.create_group("state"), s);
  }
  {
    h5::File f = h5::File::open(file("linear.h5"));
    const h5::Group m = f.open_group("state").open_group("material");
    EXPECT_EQ(m.attr_string("law"), "linear");
    EXPECT_EQ(m.attr_string("stiffness_units"), "N/m");
    EXPECT_FALSE(m.has_attr("youngs"));
    EXPECT_FALSE(m.has_attr("damping"));
    const State r = read_state(f.open_group("state"));
    EXPECT_EQ(r.material.law, ContactLaw::linear);
    EXPECT_EQ(r.material.stiffness, 1234.5);
    EXPECT_EQ(r.material.restitution, 0.66);
    EXPECT_EQ(r.material.density, s.material.density);
  }
  s = make_state();
  {
    h5::File f = h5::File::create(file("old.h5"));
    write_state(f.create_group("state"), s);
    ASSERT_GE(H5Adelete(f.open_group("state").open_group("material").id(), "law"), 0);
  }
  h5::File f = h5::File::open(file("old.h5"));
  const State r = read_state(f.open_group("state"));
  EXPECT_EQ(r.material.law, ContactLaw::hertz_mindlin);
  EXPECT_EQ(r.material.youngs, s.material.youngs);
}

// The walls' material round-trips in its own group, with the scene's names
// and without the law and the density, which are the particles'.
TEST_F(Schema, TheWallsMaterialRoundTripsInItsGroup) {
  State s = make_state();
  Material w = s.material;
  w.friction = 0.9;
  w.youngs = 2e7;
  s.wall_material = w;
  {
    h5::File f = h5::File::create(file("walls.h5"));
    write_state(f.create_group("state"), s);
  }
  h5::File f = h5::File::open(file("walls.h5"));
  const h5::Group g = f.open_group("state").open_group("wall_material");
  EXPECT_EQ(g.attr_double("friction"), 0.9);
  EXPECT_EQ(g.attr_string("youngs_units"), "Pa");
  EXPECT_FALSE(g.has_attr("law"));
  EXPECT_FALSE(g.has_attr("density"));
  const State r = read_state(f.open_group("state"));
  ASSERT_TRUE(r.wall_material.has_value());
  EXPECT_EQ(r.walls().friction, 0.9);
  EXPECT_EQ(r.walls().youngs, 2e7);
  EXPECT_EQ(r.walls().poisson, s.material.poisson);
  EXPECT_EQ(r.material.friction, s.material.friction);
  // Walls written equal to the particles read back as none (walls() follows).
  s.wall_material = s.material;
  {
    h5::File e = h5::File::create(file("same.h5"));
    write_state(e.create_group("state"), s);
  }
  EXPECT_FALSE(read_state(h5::File::open(file("same.h5")).open_group("state")).wall_material.has_value());
}

// A file of schema version 1 (the frozen study's tools) is read: its
// material attributes by their old names, one material for walls and particles.
TEST_F(Schema, AVersionOneStateIsReadByItsOldNames) {
  State s = make_state();
  s.material.friction = 0.2;
  {
    h5::File f = h5::File::create(file("v1.h5"));
    write_provenance(f, "state", {"lsc-test", "", ""});
    write_state(f.create_group("state"), s);
    f.set_attr("schema_version", int64_t{1});
    const h5::Group st = f.open_group("state");
    ASSERT_GE(H5Ldelete(st.id(), "wall_material", H5P_DEFAULT), 0);
    const h5::Group mat = st.open_group("material");
    const hid_t m = mat.id();
    for (auto [now, old] : std::vector<std::pair<const char*, const char*>>{
             {"youngs", "E"}, {"poisson", "nu"}, {"density", "rho"}, {"friction", "mu"}, {"damping", "A_n"}})
      ASSERT_GE(H5Arename(m, now, old), 0);
  }
  {
    h5::File f = h5::File::open(file("v1.h5"));
    check_kind(f, "state");
    const State r = read_state(f.open_group("state"));
    EXPECT_EQ(r.material.friction, 0.2);
    EXPECT_EQ(r.material.youngs, s.material.youngs);
    EXPECT_EQ(r.material.damping, s.material.damping);
    EXPECT_EQ(r.walls().friction, 0.2);
  }
  // Read as version 2, the same file lacks the new names.
  {
    h5::File w = h5::File::open(file("v1.h5"), h5::Mode::ReadWrite);
    w.set_attr("schema_version", kSchemaVersion);
  }
  expect_error([&] { read_state(h5::File::open(file("v1.h5")).open_group("state")); }, {"youngs"});
}

// particles.h5's template round-trips, and one the registry would not build
// (an edited file) is refused naming the dataset.
TEST_F(Schema, AParticleTemplateRoundTripsAndAnEditedOneIsRefused) {
  {
    h5::File f = h5::File::create(file("template.h5"));
    write_template(f.create_group("t"), particle_template("chain", 4));
    ParticleTemplate bad = particle_template("chain", 4);
    bad.radii[2] = 0.4;
    write_template(f.create_group("bad"), bad);
  }
  h5::File f = h5::File::open(file("template.h5"));
  const ParticleTemplate t = read_template(f.open_group("t"));
  EXPECT_EQ(t.shape, "chain");
  EXPECT_EQ(t.n, 4);
  EXPECT_EQ(t.offsets, particle_template("chain", 4).offsets);
  try {
    read_template(f.open_group("bad"));
    FAIL() << "an edited template was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("offsets: not the spheres of the registry's chain of 4"),
              std::string::npos)
        << e.what();
  }
}
