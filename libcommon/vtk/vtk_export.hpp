// Export of lsc HDF5 files to VTK XML files that open directly in ParaView
// (docs/vtk.md): one .vtp of sphere points per snapshot (particles and wall
// spheres apart), .pvd time series, and the coarse-grained y-z fields as .vtr.
// Every file is written to <file>.tmp.<pid>, fsynced and renamed, and the
// .pvd indexes are written last, so an interrupted export never leaves a
// half-written file.
#pragma once
#include <vtkSmartPointer.h>

#include <string>
#include <vector>

#include "libcommon/engine/state.hpp"
#include "libcommon/io/schema.hpp"

class vtkDataObject;
class vtkPolyData;
class vtkXMLWriter;

namespace lsc::viz {

// Every constituent sphere of the dynamic bodies (walls = false) or of the
// wall bodies (walls = true) as a vertex. Point data: radius, body_id,
// velocity (rigid-body velocity at the sphere centre) and, for particles,
// aspect_ratio (spheres in the body), angular_velocity, axis (q * z),
// theta_x = arccos(|axis . x|) [rad], cos2_theta_x. Field data: TimeValue, step.
// Uses s.spheres.x as the sphere positions.
vtkSmartPointer<vtkPolyData> sphere_points(const State& s, bool walls);

// The State at snapshot `snapshot` (-1: the last) of a "snapshots" file, or
// the State of a "state"/"particles" file (snapshot -1 or 0), sphere
// positions current. Throws lsc::Error for a bad file or index.
State read_frame(const std::string& input, long snapshot = -1);

// Writes `data` with `writer` (zlib-compressed, appended raw) through a
// temporary file + fsync + rename; throws lsc::Error on failure.
void write_atomic(vtkXMLWriter* writer, vtkDataObject* data, const std::string& path);

// A ParaView .pvd collection: one DataSet per (time, file); file names are
// relative to the .pvd. Written atomically.
struct PvdEntry {
  double time;
  std::string file;
  int part = 0;
};
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);

struct ExportResult {
  std::vector<std::string> files;  // paths written, .pvd last
  std::size_t frames = 0;          // snapshots exported
};

// A "state"/"particles" file (one frame) or a "snapshots" file (snapshots
// k = 0, every, 2 every, ...) into out_dir (created if missing):
// particles_<k>.vtp, walls_<k>.vtp (k = snapshot index), particles.pvd, walls.pvd.
ExportResult export_particles(const std::string& input, const std::string& out_dir, int every = 1);

// A "fields" file (lsc-coarsegrain) as vtkRectilinearGrids of the y-z cells,
// one cell thick along x (0 .. /grid@x_length), every dataset shaped
// [ny][nz] or [ny][nz][c] as cell data (phi, v, stress, pressure, ...; the
// 9-component stresses as tensors): the window average /average ->
// fields.vtr, snapshots k = 0, every, ... of /snapshots -> fields_<k>.vtr
// and fields.pvd. Each with the shear band of its group (band/y_c,
// band/width per z row) as polylines y_c and y_c -/+ W on the face
// x = x_length: band.vtp, band_<k>.vtp, band.pvd.
ExportResult export_fields(const std::string& input, const std::string& out_dir, int every = 1);

}  // namespace lsc::viz
