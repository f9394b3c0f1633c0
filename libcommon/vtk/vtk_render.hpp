// Off-screen rendering of one snapshot to PNG with VTK (docs/vtk.md): the
// cell seen along -x (the y-z profile, where the surface depression above
// the shear band shows), every sphere a glyph scaled by its radius, walls
// grey, particles coloured by what the scene has (colour_scheme) on a
// perceptually uniform map (viridis) with its bar, and the time stamped.
// Debian's VTK renders through X11/GLX only: without a reachable X display
// (DISPLAY), render_* throw lsc::Error telling to run under xvfb-run.
#pragma once
#include <string>

#include "libcommon/engine/state.hpp"

namespace lsc::viz {

struct RenderOptions {
  int width = 1200, height = 900;  // PNG size [pixels]
};

// What the particles are coloured by: rods by cos^2(theta_x) in [0, 1] (1:
// along the shear direction x), spheres (no orientation to show) by their
// speed |v| from 0 to the walls' speed (the band shows as the flowing
// region; a bed at rest: to its fastest particle).
struct ColourScheme {
  std::string array;  // point array of sphere_points: "cos2_theta_x" or "velocity" (magnitude)
  std::string title;  // with units
  double lo, hi;      // range of the map
};
ColourScheme colour_scheme(const State& s);

// "" when an X display can be opened, else a one-line reason with the fix.
std::string display_problem();

// Renders `s` (s.spheres.x current) to the PNG `png` (temp + rename).
void render_state(const State& s, const std::string& png, const RenderOptions& o = {});

// Snapshot `snapshot` (-1: the last) of a "snapshots" file, or the State of a
// "state"/"particles" file (snapshot must be -1 or 0), to `png`.
void render_file(const std::string& input, long snapshot, const std::string& png,
                 const RenderOptions& o = {});

}  // namespace lsc::viz
