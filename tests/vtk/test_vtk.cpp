// VTK export and rendering: files read back with VTK's readers and compared
// with values computed here; off-screen rendering under a private Xvfb.
#include <gtest/gtest.h>

#ifdef LSC_NO_VTK
TEST(Vtk, Skipped) { GTEST_SKIP() << "built with -DLSC_WITH_VTK=OFF"; }
#else

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLRectilinearGridReader.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/vtk/vtk_export.hpp"
#include "libcommon/vtk/vtk_render.hpp"

namespace fs = std::filesystem;
using namespace lsc;

namespace {

constexpr double kR = 1e-3;  // sphere radius [m]

// Three single spheres, a 3-sphere rod along q0 * z, two wall spheres.
struct Scene {
  State s;
  Quat q0 = Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()));
  int32_t rod = -1;
};

Scene make_scene() {
  Scene c;
  State& s = c.s;
  s.domain.lo = Vec3(0, -0.01, 0);
  s.domain.hi = Vec3(0.02, 0.01, 0.02);
  s.time = 1.25;
  s.step = 125;
  for (int k = 0; k < 3; ++k) {
    const int32_t b = add_body(s, Vec3(0.004 + 0.005 * k, -0.004, 0.003), Quat::Identity(), {Vec3::Zero()},
                               {kR * (1 + 0.1 * k)}, 850);
    s.bodies.v[b] = Vec3(0.01 * k, -0.02, 0.03);
    s.bodies.w[b] = Vec3(1, 2, 3 * k);
  }
  c.rod = add_body(s, Vec3(0.01, 0.003, 0.008), c.q0, {Vec3(0, 0, -2 * kR), Vec3::Zero(), Vec3(0, 0, 2 * kR)},
                   {kR, kR, kR}, 850);
  s.bodies.v[c.rod] = Vec3(0.05, -0.01, 0.02);
  s.bodies.w[c.rod] = Vec3(3, -7, 11);
  add_wall_sphere(s, Vec3(0.005, -0.009, 0), 1.5 * kR, Vec3(0.019, 0, 0));
  add_wall_sphere(s, Vec3(0.005, 0.009, 0), 1.5 * kR, Vec3(-0.019, 0, 0));
  update_sphere_positions(s);
  return c;
}

class Vtk : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path("/tmp") / ("lsc_test_vtk_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

void write_state_file(const std::string& path, const State& s) {
  h5::AtomicFile a(path);
  write_provenance(a.file(), "state", {"test_vtk", "", ""});
  write_state(a.file().create_group("state"), s);
  a.commit();
}

vtkSmartPointer<vtkPolyData> read_vtp(const std::string& path) {
  EXPECT_TRUE(fs::exists(path)) << path;
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(path.c_str());
  r->Update();
  return r->GetOutput();
}

vtkDataArray* array(vtkPolyData* pd, const char* name) {
  vtkDataArray* a = pd->GetPointData()->GetArray(name);
  EXPECT_NE(a, nullptr) << name;
  return a;
}

Vec3 tuple3(vtkDataArray* a, vtkIdType i) {
  double t[3];
  a->GetTuple(i, t);
  return Vec3(t[0], t[1], t[2]);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// (timestep, file) of every DataSet of a .pvd.
std::vector<std::pair<double, std::string> > pvd_entries(const std::string& path) {
  const std::string text = slurp(path);
  const std::regex re("<DataSet timestep=\"([^\"]+)\"[^>]* file=\"([^\"]+)\"");
  std::vector<std::pair<double, std::string> > out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stod((*it)[1]), (*it)[2]);
  return out;
}

void expect_no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(Vtk, StateExportCarriesRadiiVelocitiesAndAlignment) {
  const Scene c = make_scene();
  const State& s = c.s;
  write_state_file(file("filled.h5"), s);
  const viz::ExportResult r = viz::export_particles(file("filled.h5"), file("out"));
  EXPECT_EQ(r.frames, 1u);
  EXPECT_EQ(r.files.size(), 4u);
  expect_no_temporaries(file("out"));

  auto pd = read_vtp(file("out/particles_0000.vtp"));
  ASSERT_EQ(pd->GetNumberOfPoints(), 6);  // 3 spheres + 3 rod spheres
  EXPECT_EQ(pd->GetNumberOfVerts(), 6);
  vtkDataArray *rad = array(pd, "radius"), *vel = array(pd, "velocity"), *body = array(pd, "body_id"),
               *ar = array(pd, "aspect_ratio"), *omega = array(pd, "angular_velocity"),
               *axis = array(pd, "axis"), *theta = array(pd, "theta_x"), *cos2 = array(pd, "cos2_theta_x");
  ASSERT_TRUE(rad && vel && body && ar && omega && axis && theta && cos2);

  // Expected values computed independently of the exporter: the rod's axis
  // is the direction we built it with, sphere k of the rod sits at
  // x_b + q0 (0, 0, 2R (k - 1)), and v_s = v_b + w_b x (x_s - x_b).
  const Vec3 p = c.q0 * Vec3::UnitZ();
  const double theta_rod = std::acos(std::abs(p.x()));
  int rod_points = 0;
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
    const int b = static_cast<int>(body->GetTuple1(i));
    const Vec3 x(pd->GetPoint(i));
    ASSERT_GE(b, 0);
    ASSERT_LT(b, 4);
    if (b == c.rod) {
      const int k = rod_points++;
      const Vec3 xs = s.bodies.x[b] + c.q0 * Vec3(0, 0, 2 * kR * (k - 1));
      EXPECT_LT((x - xs).norm(), 1e-12);
      const Vec3 vs = Vec3(0.05, -0.01, 0.02) + Vec3(3, -7, 11).cross(xs - s.bodies.x[b]);
      EXPECT_LT((tuple3(vel, i) - vs).norm(), 1e-12) << "rod sphere " << k;
      if (k != 1) {
        EXPECT_GT((vs - Vec3(0.05, -0.01, 0.02)).norm(), 1e-3);  // w x r counts
      }
      EXPECT_EQ(ar->GetTuple1(i), 3);
      EXPECT_NEAR(rad->GetTuple1(i), kR, 1e-15);
      EXPECT_NEAR(theta->GetTuple1(i), theta_rod, 1e-12);
      EXPECT_NEAR(cos2->GetTuple1(i), p.x() * p.x(), 1e-12);
      EXPECT_LT((tuple3(axis, i) - p).norm(), 1e-12);
      EXPECT_LT((tuple3(omega, i) - Vec3(3, -7, 11)).norm(), 1e-12);
    } else {
      EXPECT_NEAR(rad->GetTuple1(i), kR * (1 + 0.1 * b), 1e-15);
      EXPECT_LT((x - Vec3(0.004 + 0.005 * b, -0.004, 0.003)).norm(), 1e-12);
      EXPECT_LT((tuple3(vel, i) - Vec3(0.01 * b, -0.02, 0.03)).norm(), 1e-12);
      EXPECT_EQ(ar->GetTuple1(i), 1);
      EXPECT_NEAR(theta->GetTuple1(i), kPi / 2, 1e-12);  // identity: body z across x
    }
  }
  EXPECT_EQ(rod_points, 3);
  vtkDataArray* t = pd->GetFieldData()->GetArray("TimeValue");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->GetTuple1(0), 1.25);

  auto walls = read_vtp(file("out/walls_0000.vtp"));
  ASSERT_EQ(walls->GetNumberOfPoints(), 2);
  EXPECT_NEAR(array(walls, "radius")->GetTuple1(0), 1.5 * kR, 1e-15);
  EXPECT_EQ(array(walls, "body_id")->GetTuple1(1), 5);
  EXPECT_LT((tuple3(array(walls, "velocity"), 1) - Vec3(-0.019, 0, 0)).norm(), 1e-15);

  const auto e = pvd_entries(file("out/particles.pvd"));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].first, 1.25);
  EXPECT_EQ(e[0].second, "particles_0000.vtp");
}

TEST_F(Vtk, SnapshotSeriesGivesTimeSeriesWithStrideAndMovingWalls) {
  const Scene c = make_scene();
  const State& s0 = c.s;
  {
    h5::AtomicFile a(file("sheared.h5"));
    write_provenance(a.file(), "snapshots", {"test_vtk", "", ""});
    SnapshotWriter w(a.file(), s0);
    for (int k = 0; k < 5; ++k) {
      State sk = s0;
      sk.time = 10 + 0.5 * k;
      sk.step = 100 * k;
      for (std::size_t b = 0; b < sk.num_bodies(); ++b) sk.bodies.x[b] += sk.bodies.v[b] * (0.5 * k);
      sk.bodies.q[c.rod] = Quat(Eigen::AngleAxisd(0.3 * k, Vec3::UnitY()));
      update_sphere_positions(sk);
      w.append(sk, {});
    }
    w.flush();
    a.commit();
  }
  const viz::ExportResult r = viz::export_particles(file("sheared.h5"), file("out"), 2);
  EXPECT_EQ(r.frames, 3u);  // snapshots 0, 2, 4
  expect_no_temporaries(file("out"));
  for (const char* stem : {"particles", "walls"}) {
    const auto e = pvd_entries(file(std::string("out/") + stem + ".pvd"));
    ASSERT_EQ(e.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(e[i].first, 10 + 0.5 * (2 * i));
      EXPECT_EQ(e[i].second, std::string(stem) + "_000" + std::to_string(2 * i) + ".vtp");
    }
  }
  EXPECT_FALSE(fs::exists(file("out/particles_0001.vtp")));
  // Walls move with their walls: x = x0 + v t' with t' = 0.5 k.
  auto walls = read_vtp(file("out/walls_0004.vtp"));
  ASSERT_EQ(walls->GetNumberOfPoints(), 2);
  EXPECT_LT((Vec3(walls->GetPoint(0)) - Vec3(0.005 + 0.019 * 2, -0.009, 0)).norm(), 1e-12);
  EXPECT_LT((Vec3(walls->GetPoint(1)) - Vec3(0.005 - 0.019 * 2, 0.009, 0)).norm(), 1e-12);
  // The rod of snapshot 4 is tilted by 1.2 rad about y: theta_x = pi/2 - 1.2.
  auto pd = read_vtp(file("out/particles_0004.vtp"));
  ASSERT_EQ(pd->GetNumberOfPoints(), 6);
  vtkDataArray* body = array(pd, "body_id");
  int found = 0;
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
    if (body->GetTuple1(i) != c.rod) continue;
    ++found;
    EXPECT_NEAR(array(pd, "theta_x")->GetTuple1(i), kPi / 2 - 1.2, 1e-12);
  }
  EXPECT_EQ(found, 3);
  EXPECT_EQ(pd->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 12.0);

  // A snapshot index out of range is one line.
  try {
    viz::read_frame(file("sheared.h5"), 5);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
  EXPECT_EQ(viz::read_frame(file("sheared.h5")).time, 12.0);  // default: the last
}

// An n-D float64 dataset written with the HDF5 C API (the layout of lsc-coarsegrain).
void write_nd(const h5::Group& g, const std::string& name, const std::vector<hsize_t>& dims,
              const std::vector<double>& data, const std::string& units) {
  h5::Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  h5::Handle d(
      H5Dcreate2(g.id(), name.c_str(), H5T_IEEE_F64LE, space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  ASSERT_TRUE(d.valid()) << name;
  ASSERT_GE(H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
  g.set_units(name, units);
}

// A synthetic fields file: ny x nz cells, values that encode (iy, iz, component).
constexpr int kNy = 4, kNz = 3;
double value(int snap, int iy, int iz, int c) { return 1000 * snap + 100 * iy + 10 * iz + c + 0.5; }

void write_fields_file(const std::string& path) {
  h5::AtomicFile a(path);
  h5::File& f = a.file();
  write_provenance(f, "fields", {"test_vtk", "", ""});
  const h5::Group grid = f.create_group("grid");
  grid.write("y_edges", std::vector<double>{-0.02, -0.01, 0, 0.01, 0.02}, "m");
  grid.write("z_edges", std::vector<double>{0, 0.004, 0.01, 0.02}, "m");  // non-uniform
  grid.set_attr("x_length", 0.05, "m");
  const hsize_t ny = kNy, nz = kNz;
  auto cells = [](int snap, int nc) {
    std::vector<double> v;
    for (int iy = 0; iy < kNy; ++iy)
      for (int iz = 0; iz < kNz; ++iz)
        for (int c = 0; c < nc; ++c) v.push_back(value(snap, iy, iz, c));
    return v;
  };
  const h5::Group avg = f.create_group("average");
  write_nd(avg, "phi", {ny, nz}, cells(9, 1), "1");
  write_nd(avg, "v", {ny, nz, 3}, cells(9, 3), "m/s");
  write_nd(avg, "stress", {ny, nz, 9}, cells(9, 9), "Pa");
  write_nd(avg, "pressure", {ny, nz}, cells(9, 1), "Pa");
  avg.write("snapshots", std::vector<int64_t>{0, 1});  // not a grid field: left out
  const h5::Group band = avg.create_group("band");
  // Row 1: a fit the data could not pin down (status 3), with the kind of
  // numbers such a fit gives (a rod run's y_c = -1.15e12 m hid the cell).
  band.write("y_c", std::vector<double>{0.001, -1.15e12, 0.003}, "m");
  band.write("width", std::vector<double>{0.004, 7e5, 0.006}, "m");
  band.write("status", std::vector<int32_t>{0, 3, 0});
  const h5::Group snap = f.create_group("snapshots");
  snap.write("time", std::vector<double>{400, 401.5}, "s");
  std::vector<double> phi = cells(0, 1), v = cells(0, 3);
  for (const double x : cells(1, 1)) phi.push_back(x);
  for (const double x : cells(1, 3)) v.push_back(x);
  write_nd(snap, "phi", {2, ny, nz}, phi, "1");
  write_nd(snap, "v", {2, ny, nz, 3}, v, "m/s");
  const h5::Group sband = snap.create_group("band");
  write_nd(sband, "y_c", {2, nz}, {0, 0, 0, 0.001, 0.002, 0.003}, "m");
  write_nd(sband, "width", {2, nz}, {0.001, 0.001, 0.001, 0.002, 0.002, 0.002}, "m");
  a.commit();
}

TEST_F(Vtk, FieldsExportAsRectilinearGridsWithBandLines) {
  write_fields_file(file("fields.h5"));
  const viz::ExportResult r = viz::export_fields(file("fields.h5"), file("out"));
  EXPECT_EQ(r.frames, 2u);
  expect_no_temporaries(file("out"));

  auto reader = vtkSmartPointer<vtkXMLRectilinearGridReader>::New();
  reader->SetFileName(file("out/fields.vtr").c_str());
  reader->Update();
  vtkRectilinearGrid* g = reader->GetOutput();
  int dims[3];
  g->GetDimensions(dims);
  EXPECT_EQ(dims[0], 2);
  EXPECT_EQ(dims[1], kNy + 1);
  EXPECT_EQ(dims[2], kNz + 1);
  EXPECT_EQ(g->GetXCoordinates()->GetTuple1(1), 0.05);
  EXPECT_EQ(g->GetYCoordinates()->GetTuple1(0), -0.02);
  EXPECT_EQ(g->GetZCoordinates()->GetTuple1(2), 0.01);
  vtkCellData* cd = g->GetCellData();
  EXPECT_EQ(cd->GetArray("snapshots"), nullptr);
  vtkDataArray *phi = cd->GetArray("phi"), *v = cd->GetArray("v"), *st = cd->GetArray("stress"),
               *p = cd->GetArray("pressure");
  ASSERT_TRUE(phi && v && st && p);
  EXPECT_EQ(v->GetNumberOfComponents(), 3);
  EXPECT_EQ(st->GetNumberOfComponents(), 9);
  for (int iy = 0; iy < kNy; ++iy)
    for (int iz = 0; iz < kNz; ++iz) {
      int ijk[3] = {0, iy, iz};
      const vtkIdType c = g->ComputeCellId(ijk);
      double centre[3], pc[3], w[8];
      int sub = 0;
      g->GetCell(c)->GetParametricCenter(pc);
      g->GetCell(c)->EvaluateLocation(sub, pc, centre, w);
      EXPECT_NEAR(centre[1], -0.015 + 0.01 * iy, 1e-12);  // the cell sits where it should
      EXPECT_EQ(phi->GetTuple1(c), value(9, iy, iz, 0));
      EXPECT_EQ(p->GetTuple1(c), value(9, iy, iz, 0));
      EXPECT_EQ(v->GetComponent(c, 2), value(9, iy, iz, 2));
      EXPECT_EQ(st->GetComponent(c, 7), value(9, iy, iz, 7));
    }

  // Band of the average: rows 0 and 2 (row 1, undetermined, breaks each line).
  auto band = read_vtp(file("out/band.vtp"));
  EXPECT_EQ(band->GetNumberOfPoints(), 6);
  EXPECT_EQ(band->GetNumberOfLines(), 0);  // single points do not make lines
  // Snapshot 1: all rows fitted, three lines y_c - W, y_c, y_c + W.
  auto b1 = read_vtp(file("out/band_0001.vtp"));
  ASSERT_EQ(b1->GetNumberOfPoints(), 9);
  EXPECT_EQ(b1->GetNumberOfLines(), 3);
  std::set<double> ys;
  for (vtkIdType i = 0; i < 9; ++i) {
    const Vec3 x(b1->GetPoint(i));
    EXPECT_EQ(x.x(), 0.05);
    if (std::abs(x.z() - 0.015) < 1e-12) ys.insert(std::round(x.y() * 1e6));
  }
  EXPECT_EQ(ys, (std::set<double>{1000, 3000, 5000}));  // 0.003 -/+ 0.002

  reader->SetFileName(file("out/fields_0001.vtr").c_str());
  reader->Update();
  g = reader->GetOutput();
  int ijk[3] = {0, 3, 1};
  EXPECT_EQ(g->GetCellData()->GetArray("phi")->GetTuple1(g->ComputeCellId(ijk)), value(1, 3, 1, 0));
  EXPECT_EQ(g->GetCellData()->GetArray("v")->GetComponent(g->ComputeCellId(ijk), 1), value(1, 3, 1, 1));
  EXPECT_EQ(g->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), 401.5);
  const auto e = pvd_entries(file("out/fields.pvd"));
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[1].first, 401.5);
  EXPECT_EQ(e[1].second, "fields_0001.vtr");

  // A state file is not a fields file: one line, nothing written.
  write_state_file(file("filled.h5"), make_scene().s);
  EXPECT_THROW(viz::export_fields(file("filled.h5"), file("bad")), Error);
  EXPECT_FALSE(fs::exists(file("bad/fields.vtr")));
}

// Runs a command, returns its exit status; stdout+stderr go to `out`.
int run_tool(const std::string& cmd, std::string& out, const std::string& log) {
  const int st = std::system((cmd + " > " + log + " 2>&1").c_str());
  out = slurp(log);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST_F(Vtk, ToolReportsBadInputOnOneLine) {
  std::string out;
  const std::string bin = std::string(LSC_BIN_DIR) + "/lsc-vtk";
  EXPECT_NE(run_tool(bin + " --input " + file("missing.h5") + " --output-dir " + file("o"), out, file("log")),
            0);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("missing.h5"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(file("o/particles.pvd")));

  { std::ofstream(file("junk.h5")) << "not hdf5\n"; }
  EXPECT_NE(run_tool(bin + " --input " + file("junk.h5") + " --output-dir " + file("o"), out, file("log")),
            0);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;

  write_state_file(file("filled.h5"), make_scene().s);
  EXPECT_EQ(run_tool(bin + " --input " + file("filled.h5") + " --output-dir " + file("o") + " --every 0", out,
                     file("log")),
            2)
      << out;
  EXPECT_EQ(run_tool(bin + " --input " + file("filled.h5") + " --output-dir " + file("o"), out, file("log")),
            0)
      << out;
  EXPECT_TRUE(fs::exists(file("o/particles.pvd")));
  EXPECT_EQ(run_tool(bin + " --version", out, file("log")), 0);
}

// A private X server for the rendering tests (DISPLAY is set for this process).
class Xvfb {
 public:
  Xvfb() {
    if (const char* d = std::getenv("DISPLAY"); d && *d) return;  // use the one we have
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(fds[0]);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string fd = std::to_string(fds[1]);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "640x480x24", "-nolisten", "tcp",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string num;
    char ch;
    while (::read(fds[0], &ch, 1) == 1 && ch != '\n') num += ch;  // the display number
    ::close(fds[0]);
    if (num.empty()) return;
    ::setenv("DISPLAY", (":" + num).c_str(), 1);
    ok_ = true;
  }
  ~Xvfb() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool available() const { return ok_ || (std::getenv("DISPLAY") && pid_ < 0); }

 private:
  pid_t pid_ = -1;
  bool ok_ = false;
};

// Distinct colours and non-background pixels of an RGB(A) PNG, left 80 % only.
struct ImageStats {
  int width = 0, height = 0;
  std::size_t colours = 0, foreground = 0, grey = 0;
};

ImageStats image_stats(const std::string& png) {
  auto r = vtkSmartPointer<vtkPNGReader>::New();
  r->SetFileName(png.c_str());
  r->Update();
  vtkImageData* im = r->GetOutput();
  ImageStats st;
  int dims[3];
  im->GetDimensions(dims);
  st.width = dims[0];
  st.height = dims[1];
  vtkDataArray* px = im->GetPointData()->GetScalars();
  const int nc = px->GetNumberOfComponents();
  std::set<long> colours;
  for (vtkIdType i = 0; i < px->GetNumberOfTuples(); ++i) {
    if (i % st.width >= st.width * 4 / 5) continue;  // the scalar bar's side: not the scene
    const int rr = int(px->GetComponent(i, 0)), g = int(px->GetComponent(i, nc > 2 ? 1 : 0)),
              b = int(px->GetComponent(i, nc > 2 ? 2 : 0));
    colours.insert((long(rr) << 16) | (g << 8) | b);
    if (rr < 250 || g < 250 || b < 250) ++st.foreground;      // background is white
    if (rr == g && g == b && rr > 60 && rr < 200) ++st.grey;  // the walls
  }
  st.colours = colours.size();
  return st;
}

// Spheres have no orientation to show (the rods' cos^2 theta_x coloured them
// all alike): they are coloured by their speed up to the walls'.
TEST_F(Vtk, RenderColoursByWhatTheSceneHas) {
  const Scene c = make_scene();
  const viz::ColourScheme rods = viz::colour_scheme(c.s);
  EXPECT_EQ(rods.array, "cos2_theta_x");
  EXPECT_EQ(rods.lo, 0);
  EXPECT_EQ(rods.hi, 1);
  State spheres = c.s;  // the same bed without the rod's two outer spheres: all single spheres
  spheres.bodies.count[c.rod] = 1;
  const viz::ColourScheme sp = viz::colour_scheme(spheres);
  EXPECT_EQ(sp.array, "velocity");
  EXPECT_NE(sp.title.find("[m/s]"), std::string::npos) << sp.title;
  EXPECT_DOUBLE_EQ(sp.hi, 0.019);  // the walls' speed
  for (std::size_t k = 0; k < spheres.num_bodies(); ++k)
    if (spheres.bodies.kinematic[k]) spheres.bodies.v[k] = Vec3::Zero();
  EXPECT_DOUBLE_EQ(viz::colour_scheme(spheres).hi, Vec3(0.05, -0.01, 0.02).norm());  // at rest: the fastest
}

TEST_F(Vtk, RenderOffScreenIsNotBlank) {
  Xvfb x;
  if (!x.available()) GTEST_SKIP() << "no X display and Xvfb could not be started";
  const Scene c = make_scene();
  viz::render_state(c.s, file("scene.png"), {200, 150});
  expect_no_temporaries(dir_);
  const ImageStats st = image_stats(file("scene.png"));
  EXPECT_EQ(st.width, 200);
  EXPECT_EQ(st.height, 150);
  EXPECT_GT(st.colours, 20u);                     // shaded, coloured spheres
  EXPECT_GT(st.foreground, 200u);                 // spheres cover a part of the image
  EXPECT_LT(st.foreground, 160u * 150u * 3 / 4);  // but not all of it
  EXPECT_GT(st.grey, 10u);                        // grey walls

  // The tool, on a snapshot file, with --snapshot and --size.
  write_state_file(file("filled.h5"), c.s);
  std::string out;
  EXPECT_EQ(run_tool(std::string(LSC_BIN_DIR) + "/lsc-render --input " + file("filled.h5") + " --output " +
                         file("tool.png") + " --size 120 90 --snapshot 0",
                     out, file("log")),
            0)
      << out;
  const ImageStats t = image_stats(file("tool.png"));
  EXPECT_EQ(t.width, 120);
  EXPECT_GT(t.colours, 20u);
}

TEST_F(Vtk, RenderWithoutDisplayExplainsXvfb) {
  ::unsetenv("DISPLAY");
  try {
    viz::render_state(make_scene().s, file("x.png"));
    ADD_FAILURE() << "rendered without a display";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("xvfb-run -a lsc-render"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(file("x.png")));
  write_state_file(file("filled.h5"), make_scene().s);
  std::string out;
  EXPECT_EQ(run_tool("env -u DISPLAY " + std::string(LSC_BIN_DIR) + "/lsc-render --input " +
                         file("filled.h5") + " --output " + file("x.png"),
                     out, file("log")),
            1);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("xvfb-run"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(file("x.png")));
  // Refused before any rendering: the input as output, a missing folder.
  const auto before = fs::file_size(file("filled.h5"));
  EXPECT_EQ(run_tool(std::string(LSC_BIN_DIR) + "/lsc-render --input " + file("filled.h5") + " --output " +
                         file("filled.h5"),
                     out, file("log")),
            2);
  EXPECT_NE(out.find("the output is also an input"), std::string::npos) << out;
  EXPECT_EQ(fs::file_size(file("filled.h5")), before);
  EXPECT_EQ(run_tool(std::string(LSC_BIN_DIR) + "/lsc-render --input " + file("filled.h5") + " --output " +
                         file("missing/x.png"),
                     out, file("log")),
            2);
  EXPECT_NE(out.find("does not exist"), std::string::npos) << out;
}

}  // namespace

#endif  // LSC_NO_VTK
