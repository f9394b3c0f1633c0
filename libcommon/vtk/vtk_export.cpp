#include "libcommon/vtk/vtk_export.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLRectilinearGridWriter.h>
#include <vtkXMLWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "libcommon/engine/particle_template.hpp"
#include "libcommon/vtk/vtk_util.hpp"

namespace fs = std::filesystem;

namespace lsc::viz {

namespace {

vtkSmartPointer<vtkDoubleArray> darray(const char* name, int comps) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(comps);
  return a;
}

void add_scalar_field(vtkDataObject* d, const char* name, double v) {
  auto a = darray(name, 1);
  a->InsertNextValue(v);
  d->GetFieldData()->AddArray(a);
}

// "<stem>_<k, 4 digits>.<ext>"
std::string indexed(const char* stem, std::size_t k, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%04zu.%s", stem, k, ext);
  return buf;
}

}  // namespace

vtkSmartPointer<vtkPolyData> sphere_points(const State& s, bool walls) {
  const Bodies& b = s.bodies;
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  auto radius = darray("radius", 1), vel = darray("velocity", 3);
  auto omega = darray("angular_velocity", 3), axis = darray("axis", 3);
  auto theta = darray("theta_x", 1), cos2 = darray("cos2_theta_x", 1);
  auto body = vtkSmartPointer<vtkIntArray>::New(), ar = vtkSmartPointer<vtkIntArray>::New();
  body->SetName("body_id");
  ar->SetName("aspect_ratio");
  for (std::size_t k = 0; k < b.size(); ++k) {
    if ((b.kinematic[k] == 1) != walls) continue;
    const Vec3 p = body_axis(b.q[k]);
    const double c = std::min(1.0, std::abs(p.x()));
    for (int32_t i = b.first[k]; i < b.first[k] + b.count[k]; ++i) {
      const Vec3& x = s.spheres.x[i];
      const Vec3 v = b.v[k] + b.w[k].cross(x - b.x[k]);
      verts->InsertNextCell(1);
      verts->InsertCellPoint(points->InsertNextPoint(x.data()));
      radius->InsertNextValue(s.spheres.r[i]);
      body->InsertNextValue(static_cast<int>(k));
      vel->InsertNextTuple(v.data());
      if (walls) continue;
      ar->InsertNextValue(b.count[k]);
      omega->InsertNextTuple(b.w[k].data());
      axis->InsertNextTuple(p.data());
      theta->InsertNextValue(std::acos(c));
      cos2->InsertNextValue(c * c);
    }
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  pd->SetVerts(verts);
  vtkPointData* d = pd->GetPointData();
  d->AddArray(radius);
  d->AddArray(body);
  d->AddArray(vel);
  if (!walls) {
    d->AddArray(ar);
    for (vtkDataArray* a : {omega.Get(), axis.Get(), theta.Get(), cos2.Get()}) d->AddArray(a);
  }
  d->SetActiveScalars("radius");
  d->SetActiveVectors("velocity");
  add_scalar_field(pd, "TimeValue", s.time);
  add_scalar_field(pd, "step", static_cast<double>(s.step));
  return pd;
}

void write_atomic(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path) {
  const std::string tmp = temp_name(path);
  ErrorCatcher err(writer);
  writer->SetInputData(data);
  writer->SetFileName(tmp.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0 || !err.message().empty()) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path + ": cannot write VTK file (" +
                (err.message().empty() ? std::string("VTK writer failed") : err.message()) + ")");
  }
  publish(tmp, path);
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  const std::string tmp = temp_name(path);
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    char buf[64];
    for (const PvdEntry& e : entries) {
      std::snprintf(buf, sizeof buf, "%.17g", e.time);
      out << "    <DataSet timestep=\"" << buf << "\" group=\"\" part=\"" << e.part << "\" file=\"" << e.file
          << "\"/>\n";
    }
    out << "  </Collection>\n</VTKFile>\n";
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(path + ": cannot write");
    }
  }
  publish(tmp, path);
}

namespace {

void prepare_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error(dir + ": cannot create the output directory" +
                (ec ? " (" + ec.message() + ")" : std::string()));
}

// Opens an lsc file of kind state, particles or snapshots; returns the kind.
std::string open_particle_file(const std::string& input, h5::File& f) {
  f = h5::File::open(input, h5::Mode::ReadOnly);
  std::string kind = f.has_attr("kind") ? f.attr_string("kind") : "";
  if (kind == "fields")
    throw Error(input + ": is a 'fields' file, not particles (lsc-vtk --fields exports fields)");
  if (kind != "snapshots" && kind != "particles") kind = "state";
  check_kind(f, kind);
  if (kind == "particles" && !f.exists("state"))
    throw Error(input +
                ": a 'particles' file without /state (no positions yet): give a state "
                "(filled.h5) or snapshots (sheared.h5) file");
  return kind;
}

}  // namespace

State read_frame(const std::string& input, long snapshot) {
  h5::File f;
  if (open_particle_file(input, f) != "snapshots") {
    if (snapshot != -1 && snapshot != 0)
      throw Error(input + ": holds one state, snapshot " + std::to_string(snapshot) + " does not exist");
    State s = read_state(f.open_group("state"));
    update_sphere_positions(s);
    return s;
  }
  SnapshotReader r(f);
  const long n = static_cast<long>(r.size());
  if (n == 0) throw Error(input + ": no snapshots in /snapshots");
  if (snapshot < -1 || snapshot >= n)
    throw Error(input + ": snapshot " + std::to_string(snapshot) + " out of range (the file has " +
                std::to_string(n) + ", 0.." + std::to_string(n - 1) + ")");
  return snapshot_state(r.initial(), r.read_bodies(std::size_t(snapshot < 0 ? n - 1 : snapshot)));
}

ExportResult export_particles(const std::string& input, const std::string& out_dir, int every) {
  if (every < 1) throw Error("--every must be >= 1 (got " + std::to_string(every) + ")");
  h5::File f;
  const bool series = open_particle_file(input, f) == "snapshots";

  prepare_dir(out_dir);
  ExportResult res;
  std::vector<PvdEntry> pvd_p, pvd_w;
  auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  auto write_frame = [&](std::size_t k, const State& s) {
    for (const bool walls : {false, true}) {
      const std::string name = indexed(walls ? "walls" : "particles", k, "vtp");
      const std::string path = (fs::path(out_dir) / name).string();
      write_atomic(writer, sphere_points(s, walls), path);
      (walls ? pvd_w : pvd_p).push_back({s.time, name});
      res.files.push_back(path);
    }
    ++res.frames;
  };
  if (series) {
    SnapshotReader r(f);
    if (r.size() == 0) throw Error(input + ": no snapshots in /snapshots");
    const State initial = r.initial();
    for (std::size_t k = 0; k < r.size(); k += static_cast<std::size_t>(every))
      write_frame(k, snapshot_state(initial, r.read_bodies(k)));
  } else {
    State s = read_state(f.open_group("state"));
    update_sphere_positions(s);
    write_frame(0, s);
  }
  // The indexes last: they only ever name complete files.
  for (const bool walls : {false, true}) {
    const std::string path = (fs::path(out_dir) / (walls ? "walls.pvd" : "particles.pvd")).string();
    write_pvd(path, walls ? pvd_w : pvd_p);
    res.files.push_back(path);
  }
  return res;
}

// ---- fields ----

namespace {

// Members of group g that are datasets, in name order.
std::vector<std::string> datasets(const h5::Group& g) {
  std::vector<std::string> out;
  for (const std::string& name : g.members())
    if (!g.is_group(name)) out.push_back(name);
  return out;
}

// Dataset `name` of g as doubles (any numeric type), whole or (row >= 0) one
// row of its leading dimension, which is then dropped from dims.
struct NdArray {
  std::vector<hsize_t> dims;
  std::vector<double> data;
};
NdArray read_nd(const h5::Group& g, const std::string& name, long row = -1) {
  NdArray a;
  a.dims = g.shape(name);
  if (row < 0) {
    a.data = g.read_flat_f64(name);
    return a;
  }
  a.data = g.read_row_f64(name, hsize_t(row));
  a.dims.erase(a.dims.begin());
  return a;
}

bool has_shape(const h5::Group& g, const std::string& name, std::size_t lead,
               const std::vector<hsize_t>& want) {
  const std::vector<hsize_t> s = g.shape(name);
  if (s.size() < lead + want.size()) return false;
  return std::equal(want.begin(), want.end(), s.begin() + long(lead));
}

// The y-z grid of a fields file, one cell thick along x (0 .. x_length).
struct YzGrid {
  std::vector<double> y, z;  // edges
  double x_length = 0;
  int ny() const { return int(y.size()) - 1; }
  int nz() const { return int(z.size()) - 1; }
};

YzGrid read_grid(const h5::File& f) {
  const h5::Group g = f.open_group("grid");
  YzGrid grid{g.read_f64("y_edges"), g.read_f64("z_edges"), g.attr_double("x_length")};
  if (grid.ny() < 1 || grid.nz() < 1 || !(grid.x_length > 0))
    throw Error(f.file_name() + ": /grid: needs y_edges, z_edges with >= 2 values and x_length > 0");
  for (const auto* e : {&grid.y, &grid.z})
    for (std::size_t i = 1; i < e->size(); ++i)
      if (!((*e)[i] > (*e)[i - 1])) throw Error(f.file_name() + ": /grid: edges not increasing");
  return grid;
}

vtkSmartPointer<vtkDoubleArray> coords(const std::vector<double>& v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  for (const double x : v) a->InsertNextValue(x);
  return a;
}

// Every dataset of `g` shaped [ny][nz] or [ny][nz][c] (after the leading
// snapshot dimension when row >= 0) as cell data; flat h5 index iy * nz + iz
// becomes VTK's iy + ny * iz (x is the single fastest cell index).
vtkSmartPointer<vtkRectilinearGrid> field_grid(const YzGrid& grid, const h5::Group& g, long row) {
  auto rg = vtkSmartPointer<vtkRectilinearGrid>::New();
  rg->SetDimensions(2, grid.ny() + 1, grid.nz() + 1);
  rg->SetXCoordinates(coords({0.0, grid.x_length}));
  rg->SetYCoordinates(coords(grid.y));
  rg->SetZCoordinates(coords(grid.z));
  const hsize_t ny = hsize_t(grid.ny()), nz = hsize_t(grid.nz());
  for (const std::string& name : datasets(g)) {
    if (!has_shape(g, name, row >= 0, {ny, nz})) continue;
    const NdArray a = read_nd(g, name, row);
    if (a.dims.size() > 3) continue;
    const int nc = a.dims.size() == 3 ? int(a.dims[2]) : 1;
    auto arr = darray(name.c_str(), nc);
    arr->SetNumberOfTuples(vtkIdType(ny * nz));
    for (hsize_t iy = 0; iy < ny; ++iy)
      for (hsize_t iz = 0; iz < nz; ++iz)
        for (int c = 0; c < nc; ++c)
          arr->SetComponent(vtkIdType(iy + ny * iz), c, a.data[(iy * nz + iz) * nc + c]);
    static const char* const xyz[] = {"x", "y", "z"};
    static const char* const tensor[] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};
    for (int c = 0; c < nc && (nc == 3 || nc == 9); ++c)
      arr->SetComponentName(c, nc == 3 ? xyz[c] : tensor[c]);
    rg->GetCellData()->AddArray(arr);
  }
  return rg;
}

// The shear band of one fit set (group with y_c and width per z row): three
// polylines, centre y_c and edges y_c -/+ W, on the grid's front face
// x = x_length; rows without a finite fit, or (with a status) without a fit
// the data determine (status != 0: its y_c and W can be anything, e.g.
// -1e12 m), break the lines. Cell data "edge": -1, 0, +1; point data width
// (and r2, status where present).
vtkSmartPointer<vtkPolyData> band_lines(const YzGrid& grid, const h5::Group& band, long row) {
  const std::vector<double> z = [&] {
    std::vector<double> c;
    for (int i = 0; i < grid.nz(); ++i) c.push_back(0.5 * (grid.z[i] + grid.z[i + 1]));
    return c;
  }();
  const NdArray yc = read_nd(band, "y_c", row), w = read_nd(band, "width", row);
  if (yc.data.size() != z.size() || w.data.size() != z.size())
    throw Error(band.where("y_c") + ": expected one value per z row (" + std::to_string(z.size()) + ")");
  NdArray r2, status;
  if (band.exists("r2")) r2 = read_nd(band, "r2", row);
  if (band.exists("status")) status = read_nd(band, "status", row);
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  auto edge = vtkSmartPointer<vtkIntArray>::New();
  edge->SetName("edge");
  auto width = darray("width", 1), fit_r2 = darray("r2", 1), fit_status = darray("status", 1);
  for (const int e : {-1, 0, 1}) {
    std::vector<vtkIdType> ids;
    auto flush = [&] {
      if (ids.size() >= 2) {
        lines->InsertNextCell(vtkIdType(ids.size()), ids.data());
        edge->InsertNextValue(e);
      }
      ids.clear();
    };
    for (std::size_t i = 0; i < z.size(); ++i) {
      const bool undetermined = status.data.size() == z.size() && status.data[i] != 0;
      if (!std::isfinite(yc.data[i]) || !std::isfinite(w.data[i]) || undetermined) {
        flush();
        continue;
      }
      ids.push_back(pts->InsertNextPoint(grid.x_length, yc.data[i] + e * w.data[i], z[i]));
      width->InsertNextValue(w.data[i]);
      fit_r2->InsertNextValue(r2.data.size() == z.size() ? r2.data[i] : NAN);
      fit_status->InsertNextValue(status.data.size() == z.size() ? status.data[i] : NAN);
    }
    flush();
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetLines(lines);
  pd->GetCellData()->AddArray(edge);
  for (auto* a : {width.Get(), fit_r2.Get(), fit_status.Get()}) pd->GetPointData()->AddArray(a);
  return pd;
}

}  // namespace

ExportResult export_fields(const std::string& input, const std::string& out_dir, int every) {
  if (every < 1) throw Error("--every must be >= 1 (got " + std::to_string(every) + ")");
  const h5::File f = open_checked(input, "fields");
  const YzGrid grid = read_grid(f);
  const bool avg = f.is_group("average"), snaps = f.is_group("snapshots");
  if (!avg && !snaps) throw Error(input + ": neither /average nor /snapshots");
  prepare_dir(out_dir);
  ExportResult res;
  auto gw = vtkSmartPointer<vtkXMLRectilinearGridWriter>::New();
  auto pw = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  auto out = [&](const std::string& name) { return (fs::path(out_dir) / name).string(); };
  // Writes the grid and, where the group has a band fit, the band; true if the band was.
  auto write_set = [&](const h5::Group& g, long row, const std::string& vtr, const std::string& vtp,
                       double time) {
    auto rg = field_grid(grid, g, row);
    if (std::isfinite(time)) add_scalar_field(rg, "TimeValue", time);
    write_atomic(gw, rg, out(vtr));
    res.files.push_back(out(vtr));
    if (g.is_group("band") && g.exists("band/y_c") && g.exists("band/width")) {
      auto band = band_lines(grid, g.open_group("band"), row);
      if (std::isfinite(time)) add_scalar_field(band, "TimeValue", time);
      write_atomic(pw, band, out(vtp));
      res.files.push_back(out(vtp));
      return true;
    }
    return false;
  };
  if (snaps) {
    const h5::Group s = f.open_group("snapshots");
    const std::vector<double> t = s.read_f64("time");
    std::vector<PvdEntry> pf, pb;
    for (std::size_t k = 0; k < t.size(); k += std::size_t(every)) {
      const std::string vtr = indexed("fields", k, "vtr"), vtp = indexed("band", k, "vtp");
      if (write_set(s, long(k), vtr, vtp, t[k])) pb.push_back({t[k], vtp});
      pf.push_back({t[k], vtr});
      ++res.frames;
    }
    write_pvd(out("fields.pvd"), pf);
    res.files.push_back(out("fields.pvd"));
    if (!pb.empty()) {
      write_pvd(out("band.pvd"), pb);
      res.files.push_back(out("band.pvd"));
    }
  }
  if (avg) write_set(f.open_group("average"), -1, "fields.vtr", "band.vtp", NAN);
  return res;
}

}  // namespace lsc::viz
