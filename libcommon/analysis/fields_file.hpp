// The file of the coarse-graining stage, fields.h5 (docs/hdf5-schema.md,
// section "fields.h5"): every snapshot of a series coarse-grained
// (coarsegrain.hpp), with its band fit and bed height, and the window
// average and standard deviation.
#pragma once
#include <string>
#include <vector>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"

namespace lsc {

// A snapshot series set up for coarse-graining (setup_fields), before any
// output is opened: the grid of the first snapshot (the filled state) and the
// snapshots of the averaging window.
struct FieldsSetup {
  State statics;                   // /initial, with the motion of snapshot 0
  Scalar cell_size = 0;            // default_cell_size(cfg)
  Grid grid;                       // default_grid(statics, cfg, cell_size)
  std::vector<int64_t> in_window;  // window_snapshots
};
// With coarsegrain.window = "run": the window the run in `snapshots` gives
// (run_window over reader's times and series, with the file's /final
// steady_from), put into cfg as numbers, and a line on stdout saying how it
// was found. Otherwise nothing.
void resolve_window(SceneConfig& cfg, const h5::File& snapshots, const SnapshotReader& reader,
                    const std::string& where);
// The snapshots of the window, for the log: "#i-#j of n (t = a-b s)", and
// the longest gap between them where one exceeds 1.5 of their median step.
std::string describe_window(const std::vector<Scalar>& times, const std::vector<int64_t>& in_window);

// Throws lsc::Error, starting with `input` (the series' file), when the
// series has no snapshot or none in the window.
FieldsSetup setup_fields(const SnapshotReader& reader, const SceneConfig& cfg, const std::string& input);

// What write_fields reports: the window count, the window mean of the bed
// height H and the band width of the window average over H/3 .. 2H/3.
struct FieldsSummary {
  std::size_t count = 0;
  Scalar bed_height = 0;
  BandWidth band;
};

// Coarse-grains every snapshot of the series and writes the groups /grid,
// /snapshots and /average of fields.h5 under `out` (docs/hdf5-schema.md,
// section "fields.h5"): per snapshot the fields, the shear-band fit per
// height (fit_band, v0 = cfg.shear_speed) and the bed height (bed_height of
// the state, the fill stage's definition), then the window average and
// standard deviation with their band fit.
FieldsSummary write_fields(const h5::Group& out, const SnapshotReader& reader, const SceneConfig& cfg,
                           const FieldsSetup& setup);

}  // namespace lsc
