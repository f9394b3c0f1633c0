// Thin RAII layer over the HDF5 C API: files, groups, whole and extendible
// datasets, attributes. Every HDF5 failure becomes a one-line lsc::Error
// "<file>: <object>: <what> (<HDF5 reason>)". Not thread-safe (serial HDF5).
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "libcommon/base/types.hpp"

namespace lsc::h5 {

// Owns one HDF5 identifier; copies share it through HDF5's reference count.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(const Handle& o);
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle o) noexcept;
  ~Handle() { reset(); }
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes (drops this reference); close() returns HDF5's status, which for
  // a dataset includes writing its cached chunks: a write can fail there.
  void reset() { close(); }
  herr_t close();
  void abandon() { id_ = -1; }  // forgets the id without closing it

 private:
  hid_t id_ = -1;
};

// Whole-dataset compression: Auto = chunked gzip(4) + shuffle from 64 KiB up.
enum class Compress { Auto, No, Yes };

// An open group (or a file's root group). Paths may be nested ("a/b/c");
// missing intermediate groups are created on write.
class Group {
 public:
  Group() = default;
  Group(Handle h, std::string file, std::string path);

  hid_t id() const { return h_.id(); }
  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; }       // "/" or "/a/b"
  std::string full(const std::string& name) const;        // absolute path of a member
  std::string where(const std::string& name) const;       // "<file>: <full path>"
  std::string attr_where(const std::string& name) const;  // "<file>: <path>: attribute '<name>'"

  bool exists(const std::string& name) const;  // link exists
  bool is_group(const std::string& name) const;
  Group open_group(const std::string& name) const;
  Group create_group(const std::string& name) const;          // fails if it exists
  Group require_group(const std::string& name) const;         // open or create
  void remove(const std::string& name) const;                 // unlinks a member
  std::vector<hsize_t> shape(const std::string& name) const;  // dataset dims

  // Whole datasets; an existing dataset of the same name is replaced.
  // Physical data requires SI units ("m", "m/s", "1" for dimensionless).
  void write(const std::string& name, const std::vector<double>& a, const std::string& units,
             Compress c = Compress::Auto) const;
  void write(const std::string& name, const std::vector<int32_t>& a, Compress c = Compress::Auto) const;
  void write(const std::string& name, const std::vector<int64_t>& a, Compress c = Compress::Auto) const;
  void write(const std::string& name, const std::vector<uint8_t>& a, Compress c = Compress::Auto) const;
  void write(const std::string& name, const std::vector<Vec3>& a, const std::string& units,
             Compress c = Compress::Auto) const;  // (N,3)
  void write(const std::string& name, const std::vector<Quat>& a,
             Compress c = Compress::Auto) const;                              // (N,4) as w,x,y,z, units "1"
  void write_string(const std::string& name, const std::string& text) const;  // scalar UTF-8
  // A whole dataset of any shape `dims` from flat, row-major data.
  void write(const std::string& name, const std::vector<double>& a, const std::vector<hsize_t>& dims,
             const std::string& units, Compress c = Compress::Auto) const;
  void write(const std::string& name, const std::vector<int32_t>& a, const std::vector<hsize_t>& dims,
             Compress c = Compress::Auto) const;

  // Whole datasets (any stored numeric type is converted) ...
  std::vector<double> read_f64(const std::string& name) const;
  std::vector<int32_t> read_i32(const std::string& name) const;
  std::vector<int64_t> read_i64(const std::string& name) const;
  std::vector<uint8_t> read_u8(const std::string& name) const;
  std::vector<Vec3> read_vec3(const std::string& name) const;
  std::vector<Quat> read_quat(const std::string& name) const;
  std::string read_string(const std::string& name) const;
  // ... or rows [start, start + count) along the first dimension.
  std::vector<double> read_f64(const std::string& name, hsize_t start, hsize_t count) const;
  std::vector<int32_t> read_i32(const std::string& name, hsize_t start, hsize_t count) const;
  std::vector<int64_t> read_i64(const std::string& name, hsize_t start, hsize_t count) const;
  std::vector<Vec3> read_vec3(const std::string& name, hsize_t start, hsize_t count) const;
  // Row k along the first dimension of a dataset of any rank, flat (e.g. one
  // snapshot, ny * nz * 9 values, of fields.h5's /snapshots/stress).
  std::vector<double> read_row_f64(const std::string& name, hsize_t k) const;
  // A whole dataset of any rank (a scalar too), flat, row-major.
  std::vector<double> read_flat_f64(const std::string& name) const;
  // The names of the members, in name order.
  std::vector<std::string> members() const;

  // Extendible datasets (unlimited first dimension, chunked, gzip(4) + shuffle),
  // created on first append. append_rows adds a.size() rows of (), (3).
  void append_rows(const std::string& name, const std::vector<double>& a, const std::string& units) const;
  void append_rows(const std::string& name, const std::vector<int32_t>& a) const;
  void append_rows(const std::string& name, const std::vector<int64_t>& a) const;
  void append_rows(const std::string& name, const std::vector<Vec3>& a, const std::string& units) const;
  // append_frame adds one row of shape (N,3) / (N,4) to a (k,N,3) / (k,N,4) dataset.
  void append_frame(const std::string& name, const std::vector<Vec3>& a, const std::string& units) const;
  void append_frame(const std::string& name, const std::vector<Quat>& a) const;
  std::vector<Vec3> read_frame_vec3(const std::string& name, hsize_t k) const;
  std::vector<Quat> read_frame_quat(const std::string& name, hsize_t k) const;

  // Scalar attributes of this group; an existing attribute is replaced.
  void set_attr(const std::string& name, double v) const;
  void set_attr(const std::string& name, double v, const std::string& units) const;  // + <name>_units
  void set_attr(const std::string& name, int64_t v) const;
  void set_attr(const std::string& name, int v) const { set_attr(name, int64_t{v}); }
  void set_attr(const std::string& name, const std::string& v) const;
  void set_attr(const std::string& name, const char* v) const { set_attr(name, std::string(v)); }
  bool has_attr(const std::string& name) const;
  double attr_double(const std::string& name) const;
  int64_t attr_int(const std::string& name) const;
  std::string attr_string(const std::string& name) const;

  // The `units` string attribute of member `name` ("" when absent).
  void set_units(const std::string& name, const std::string& units) const;
  std::string units(const std::string& name) const;

 protected:
  Handle h_;
  std::string file_, path_;
};

// A float64 or int32 dataset of shape [rows, row_dims...] made at once
// (chunked one row per chunk, gzip + shuffle) and written one leading row at
// a time, in any order.
class RowDataset {
 public:
  RowDataset(const Group& g, const std::string& name, hsize_t rows, const std::vector<hsize_t>& row_dims,
             const std::string& units);
  static RowDataset int32(const Group& g, const std::string& name, hsize_t rows,
                          const std::vector<hsize_t>& row_dims);
  void write(hsize_t row, const std::vector<double>& data) const;
  void write(hsize_t row, const std::vector<int32_t>& data) const;
  // Closes the dataset, writing its cached chunks: throws if that fails.
  void close();

 private:
  RowDataset() = default;
  void write_raw(hsize_t row, hid_t mtype, const void* data, std::size_t n) const;
  Handle d_;
  std::string where_;
  std::vector<hsize_t> dims_;
};

enum class Mode { ReadOnly, ReadWrite };

// An open HDF5 file; as a Group it is the root group "/". The file is closed
// when the last File/Group/dataset handle into it goes away.
class File : public Group {
 public:
  File() = default;
  static File create(const std::string& path);  // truncates an existing file
  static File open(const std::string& path, Mode mode = Mode::ReadOnly);
  void flush() const;
  void close();                     // drops this handle (the file closes once no Group into it is left)
  void abandon() { h_.abandon(); }  // forgets the file without closing (see ~AtomicFile)
  bool is_open() const { return h_.valid(); }
};

// Writes <path> atomically: the data goes to <path>.tmp.<pid>, which commit()
// flushes, closes, fsyncs and renames onto <path>. Without commit (an error,
// an exception) the destructor deletes the temporary; <path> is never touched.
// A <path> that is a symbolic link is written through (output_target).
// Both close every handle into the file, Group copies and writers included
// (they become unusable): flush writers (SnapshotWriter::flush) before commit.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  File& file() { return file_; }
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return tmp_; }
  bool committed() const { return committed_; }
  void commit();

 private:
  std::string path_, tmp_;
  File file_;
  bool committed_ = false;
};

// Turns off HDF5's own error printing (done by File and AtomicFile too).
void silence_errors();

}  // namespace lsc::h5
