// The files of the profiles stage: reading what compute_profiles works on
// from fields.h5 and the snapshot series, and writing profiles.h5 and
// summary.json (docs/hdf5-schema.md, sections "profiles.h5" and
// "summary.json").
#pragma once
#include <string>

#include "libcommon/analysis/profiles.hpp"
#include "libcommon/io/h5.hpp"

namespace lsc {

// Coarse-grained fields (kind "fields") and the snapshot series they came
// from (kind "snapshots"), both open; the paths name them in error messages.
struct ProfilesInput {
  h5::Group fields, snapshots;
  std::string fields_path, snapshots_path;
};

// The grid, snapshot times, bed heights, band widths and window average of
// fields.h5 and the initial state and series of the snapshots, with a frame
// reader over both files (which it keeps open). Throws lsc::Error naming the
// file when the grid's edges and centres or the datasets' shapes disagree,
// or when the series is not the one coarse-grained (snapshot count, times).
ProfilesData read_profiles_data(const ProfilesInput& in);

// Writes the groups of profiles.h5 (grid, layers, positions, window,
// time_series, window_average, slices, profiles_y, steady, band, field,
// voronoi) and the root attributes fields_file and snapshots_file under
// `out`; the provenance is the caller's.
void write_profiles(const h5::Group& out, const Profiles& p);

// What window_estimates and summary_json need, read back from a profiles.h5
// `f` (its config, times, A/B series, window, end surface, P0, band fit and
// steady state); the window estimates are left to window_estimates. Throws
// lsc::Error naming `path` when a part is missing.
Profiles read_profiles_series(const h5::Group& f, const std::string& path);

// The case's summary.json (docs/hdf5-schema.md, "summary.json"): the
// window averages the study reports, each with its "<key>_se".
std::string summary_json(const Profiles& p);

}  // namespace lsc
