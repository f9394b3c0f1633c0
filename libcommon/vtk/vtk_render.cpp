#include "libcommon/vtk/vtk_render.hpp"

#include <X11/Xlib.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkPolyData.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "libcommon/vtk/vtk_export.hpp"
#include "libcommon/vtk/vtk_util.hpp"

namespace lsc::viz {

namespace {

constexpr const char* kXvfbHint =
    "run under a virtual X server: xvfb-run -a lsc-render ... (install it with apt-get install "
    "xvfb)";

vtkSmartPointer<vtkActor> glyphs(vtkPolyData* pd, vtkSphereSource* sphere) {
  auto m = vtkSmartPointer<vtkGlyph3DMapper>::New();
  m->SetInputData(pd);
  m->SetSourceConnection(sphere->GetOutputPort());
  m->SetScaleArray("radius");  // unit sphere scaled by the radius
  m->SetScaleModeToScaleByMagnitude();
  m->OrientOff();
  auto a = vtkSmartPointer<vtkActor>::New();
  a->SetMapper(m);
  return a;
}

// What the camera frames: every sphere across y, in z from the lowest sphere
// to a margin above the highest particle (the tall side walls are cut).
std::array<double, 6> frame_bounds(const State& s) {
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  double top = -1e300;
  for (std::size_t i = 0; i < s.num_spheres(); ++i) {
    const Vec3& x = s.spheres.x[i];
    const double r = s.spheres.r[i];
    for (int a = 0; a < 3; ++a) {
      b[2 * a] = std::min(b[2 * a], x[a] - r);
      b[2 * a + 1] = std::max(b[2 * a + 1], x[a] + r);
    }
    if (!s.bodies.kinematic[s.spheres.body[i]]) top = std::max(top, x.z() + r);
  }
  if (s.num_spheres() == 0) {
    for (int a = 0; a < 3; ++a) b[2 * a] = s.domain.lo[a], b[2 * a + 1] = s.domain.hi[a];
  } else if (top > b[4]) {
    b[5] = std::min(b[5], top + 0.15 * (b[3] - b[2]));
  }
  return b;
}

}  // namespace

ColourScheme colour_scheme(const State& s) {
  bool rods = false;
  double walls = 0, fastest = 0;
  for (std::size_t k = 0; k < s.num_bodies(); ++k) {
    const double v = s.bodies.v[k].norm();
    if (s.bodies.kinematic[k]) {
      walls = std::max(walls, v);
    } else {
      rods = rods || s.bodies.count[k] > 1;
      fastest = std::max(fastest, v);
    }
  }
  if (rods) return {"cos2_theta_x", "cos^2 theta_x", 0, 1};
  const double hi = walls > 0 ? walls : fastest > 0 ? fastest : 1e-3;
  return {"velocity", "speed |v| [m/s]", 0, hi};
}

std::string display_problem() {
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d)
    return std::string(
               "no X display (DISPLAY is not set) and this VTK renders only through "
               "X11/OpenGL; ") +
           kXvfbHint;
  Display* dpy = XOpenDisplay(nullptr);
  if (!dpy) return "cannot open the X display DISPLAY=" + std::string(d) + "; " + kXvfbHint;
  int op = 0, ev = 0, err = 0;
  const bool glx = XQueryExtension(dpy, "GLX", &op, &ev, &err);
  XCloseDisplay(dpy);
  if (!glx) return "the X display DISPLAY=" + std::string(d) + " has no OpenGL (GLX); " + kXvfbHint;
  return "";
}

namespace {

// Viridis (matplotlib's perceptually uniform map), sampled at 9 points
// from 0 to 1 and interpolated linearly into 256 entries over [lo, hi].
vtkSmartPointer<vtkLookupTable> viridis(double lo, double hi) {
  static const double kAnchors[9][3] = {{0.267, 0.005, 0.329}, {0.279, 0.175, 0.483}, {0.230, 0.322, 0.546},
                                        {0.173, 0.449, 0.558}, {0.128, 0.567, 0.551}, {0.153, 0.683, 0.502},
                                        {0.369, 0.789, 0.383}, {0.678, 0.864, 0.190}, {0.993, 0.906, 0.144}};
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetNumberOfTableValues(256);
  lut->SetTableRange(lo, hi);
  for (int i = 0; i < 256; ++i) {
    const double u = 8.0 * i / 255;
    const int k = std::min(7, static_cast<int>(u));
    const double f = u - k;
    lut->SetTableValue(i, kAnchors[k][0] + f * (kAnchors[k + 1][0] - kAnchors[k][0]),
                       kAnchors[k][1] + f * (kAnchors[k + 1][1] - kAnchors[k][1]),
                       kAnchors[k][2] + f * (kAnchors[k + 1][2] - kAnchors[k][2]), 1.0);
  }
  return lut;
}

// The time of the state at the top left, in the bar's font size.
vtkSmartPointer<vtkTextActor> time_stamp(const State& s, int height) {
  char text[64];
  std::snprintf(text, sizeof text, "t = %.4g s", s.time);
  auto a = vtkSmartPointer<vtkTextActor>::New();
  a->SetInput(text);
  a->SetPosition(0.02 * height, 0.93 * height);
  a->GetTextProperty()->SetFontSize(std::max(10, height / 40));
  a->GetTextProperty()->SetColor(0, 0, 0);
  return a;
}

// The colour bar at the right edge, fonts scaled with the image height.
vtkSmartPointer<vtkScalarBarActor> colour_bar(vtkLookupTable* lut, const std::string& title, int height) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(3);
  bar->SetPosition(0.88, 0.3);
  bar->SetWidth(0.1);
  bar->SetHeight(0.5);
  bar->UnconstrainedFontSizeOn();
  bar->GetTitleTextProperty()->SetFontSize(std::max(10, height / 45));
  bar->GetLabelTextProperty()->SetFontSize(std::max(9, height / 55));
  bar->GetTitleTextProperty()->SetColor(0, 0, 0);
  bar->GetLabelTextProperty()->SetColor(0, 0, 0);
  return bar;
}

// Side view along -x: y to the right, z up, the y-z profile of the cell,
// fitted tightly (parallel projection: the scale is half the image height).
// The scene fills the left 85 % (the scalar bar takes the right), the bed
// sits at the bottom.
void side_view(vtkRenderer* ren, const State& s, const RenderOptions& o) {
  const std::array<double, 6> f = frame_bounds(s);
  const double aspect = double(o.width) / o.height;
  const double scale = 1.04 * std::max(0.5 * (f[5] - f[4]), 0.5 * (f[3] - f[2]) / (0.85 * aspect));
  const Vec3 c(0.5 * (f[0] + f[1]), 0.5 * (f[2] + f[3]) + 0.075 * 2 * scale * aspect,
               f[4] - 0.02 * scale + scale);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(c.data());
  cam->SetPosition(c.x() + 2 * (f[1] - f[0]) + 1, c.y(), c.z());
  cam->SetViewUp(0, 0, 1);
  cam->SetParallelScale(scale);
  ren->ResetCameraClippingRange();
}

// The window's back buffer as a PNG, written to a temporary file and renamed.
void write_png(vtkRenderWindow* win, const std::string& png) {
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->Update();
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  ErrorCatcher png_err(writer);
  const std::string tmp = temp_name(png);
  writer->SetFileName(tmp.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !png_err.message().empty()) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(png + ": cannot write PNG (" + png_err.message() + ")");
  }
  publish(tmp, png);
}

}  // namespace

void render_state(const State& s, const std::string& png, const RenderOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
    throw Error("--size must be two integers in [16, 16384] (got " + std::to_string(o.width) + " " +
                std::to_string(o.height) + ")");
  if (const std::string p = display_problem(); !p.empty()) throw Error(p);

  auto sphere = vtkSmartPointer<vtkSphereSource>::New();
  sphere->SetRadius(1.0);
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(12);

  const ColourScheme cs = colour_scheme(s);
  auto lut = viridis(cs.lo, cs.hi);
  if (cs.array == "velocity") lut->SetVectorModeToMagnitude();
  auto particles = glyphs(sphere_points(s, false), sphere);
  auto* pm = static_cast<vtkGlyph3DMapper*>(particles->GetMapper());
  pm->SetScalarModeToUsePointFieldData();
  pm->SelectColorArray(cs.array.c_str());
  pm->SetLookupTable(lut);
  pm->SetScalarRange(cs.lo, cs.hi);
  pm->UseLookupTableScalarRangeOn();
  auto walls = glyphs(sphere_points(s, true), sphere);
  walls->GetMapper()->ScalarVisibilityOff();
  walls->GetProperty()->SetColor(0.55, 0.55, 0.55);

  auto ren = vtkSmartPointer<vtkRenderer>::New();
  ren->SetBackground(1, 1, 1);
  ren->AddActor(particles);
  ren->AddActor(walls);
  ren->AddActor2D(colour_bar(lut, cs.title, o.height));
  ren->AddActor2D(time_stamp(s, o.height));
  side_view(ren, s, o);

  auto win = vtkSmartPointer<vtkRenderWindow>::New();
  ErrorCatcher win_err(win);
  win->SetOffScreenRendering(1);
  win->SetMultiSamples(4);
  win->SetSize(o.width, o.height);
  win->AddRenderer(ren);
  win->Render();
  if (!win_err.message().empty())
    throw Error("off-screen rendering failed (" + win_err.message() + "); " + kXvfbHint);
  write_png(win, png);
}

void render_file(const std::string& input, long snapshot, const std::string& png, const RenderOptions& o) {
  render_state(read_frame(input, snapshot), png, o);
}

}  // namespace lsc::viz
