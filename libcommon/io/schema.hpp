// The project's HDF5 file schema (docs/hdf5-schema.md): provenance, the full
// State, snapshot series of body states and contacts, per-step time series.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/state.hpp"
#include "libcommon/io/h5.hpp"

namespace lsc {

inline constexpr const char* kSchemaName = "lsc";
// Version 2: the material attributes take the scene's names
// (material_keys) and the walls' material has its group. Version 1 files
// are read too.
inline constexpr int64_t kSchemaVersion = 2;

// Who made a file and from what scene (program_version and created are the
// root attributes written by write_provenance; read them with attr_string).
struct Provenance {
  std::string program, command_line, config_toml;
};
// A run that continues another file's (lsc-shear --extend, or a sheared
// file as input): that file, and the settings that changed from its
// ("section.key = old -> new", "; "-separated): root attributes continues
// and changes. Nothing is written for an empty `continues`; read gives
// empty strings for a file without them.
struct Continuation {
  std::string continues, changes;
};
void write_continuation(const h5::File& f, const Continuation& c);
Continuation read_continuation(const h5::File& f);

// Root attributes schema, schema_version, kind, program, program_version,
// command_line, created (UTC, ISO 8601) and the /config string dataset.
// kind: "particles" | "state" | "snapshots" | "fields" | "profiles".
void write_provenance(const h5::File& f, const std::string& kind, const Provenance& p);
Provenance read_provenance(const h5::File& f);

// The root attribute kind of an lsc file ("" when it has none); throws
// lsc::Error when the file cannot be opened as HDF5.
std::string kind_of(const std::string& path);

// One-line lsc::Error naming the file unless `f` is an lsc file of schema
// version 1 to kSchemaVersion and of the given kind.
void check_kind(const h5::File& f, const std::string& kind);
// Same for the file at `path`; also rejects a missing or non-HDF5 file.
void check_kind(const std::string& path, const std::string& kind);
// Opens `path` read-only after check_kind.
h5::File open_checked(const std::string& path, const std::string& kind);

// The full State under group g (domain, material, gravity, time, step,
// bodies, spheres, contact history). read_state validates lengths, finiteness,
// positivity and index ranges and throws lsc::Error naming the dataset.
// The particles' template (particles.h5: /particles/template): attributes
// shape, n and equivalent, datasets offsets (n x 3) and radii (n) in units
// of its length (ParticleTemplate). read_template refuses a template the
// registry would not build.
void write_template(const h5::Group& g, const ParticleTemplate& t);
ParticleTemplate read_template(const h5::Group& g);

void write_state(const h5::Group& g, const State& s);
State read_state(const h5::Group& g);

// One row of the per-step series (/series).
struct SeriesRow {
  Scalar time = 0;            // [s]
  Scalar kinetic_energy = 0;  // [J]
  int64_t contacts = 0;
  Scalar mean_overlap = 0;                                                // [m]
  Vec3 wall_force_lower = Vec3::Zero(), wall_force_upper = Vec3::Zero();  // on each wall [N]
};

struct Series {
  std::vector<Scalar> time, kinetic_energy, mean_overlap;
  std::vector<int64_t> contacts;
  std::vector<Vec3> wall_force_lower, wall_force_upper;
  std::size_t size() const { return time.size(); }
  void append(const Series& later);  // concatenates the rows of `later`
};

// Appends snapshots to /snapshots and series rows to /series under `root`.
// The constructor writes the static parts as /initial (write_state) unless
// present; snapshots store all bodies (walls included), in body order.
// Series rows are buffered: call flush() before AtomicFile::commit().
class SnapshotWriter {
 public:
  SnapshotWriter(const h5::Group& root, const State& initial);
  ~SnapshotWriter();  // flushes; errors are lost, so flush() explicitly
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  void append(const State& s, const std::vector<Contact>& contacts);  // also flushes series
  void append_series(const SeriesRow& row);
  void flush();
  std::size_t size() const { return n_; }  // snapshots written

 private:
  h5::Group snap_, series_;
  std::size_t n_ = 0, n_bodies_ = 0;
  int64_t n_contacts_ = 0;
  std::vector<SeriesRow> pending_;
};

struct Snapshot {
  Scalar time = 0;
  int64_t step = 0;
  std::vector<Vec3> x, v, w;  // per body [m], [m/s], [1/s]
  std::vector<Quat> q;
  std::vector<Contact> contacts;
};

// Reads a snapshot series written by SnapshotWriter (validated on open).
class SnapshotReader {
 public:
  explicit SnapshotReader(const h5::Group& root);
  std::size_t size() const { return time_.size(); }
  std::size_t num_bodies() const { return n_bodies_; }
  const std::vector<Scalar>& times() const { return time_; }
  const std::vector<int64_t>& steps() const { return step_; }
  // Snapshot k; NaN/Inf in any dataset read, or a quaternion that is not
  // a unit one, is an error naming the dataset and the snapshot.
  Snapshot read(std::size_t k) const;
  // The bodies of snapshot k without its contacts (faster).
  Snapshot read_bodies(std::size_t k) const;
  // Only the centres and orientations of snapshot k (checked the same way).
  std::vector<Vec3> positions(std::size_t k) const;
  std::vector<Quat> orientations(std::size_t k) const;
  std::vector<Contact> read_contacts(std::size_t k) const;
  State initial() const;  // /initial
  Series series() const;  // /series (empty when absent)

 private:
  h5::Group root_, snap_;
  std::vector<Scalar> time_;
  std::vector<int64_t> step_, offset_;
  std::size_t n_bodies_ = 0, n_spheres_ = 0;
};

// The full State at snapshot `snap`: the static parts from `initial`, the
// motion from the snapshot; sphere positions recomputed.
State snapshot_state(const State& initial, const Snapshot& snap);

}  // namespace lsc
