#include "libcommon/io/h5.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <utility>

#include "libcommon/base/output_claim.hpp"

namespace lsc::h5 {

namespace {

constexpr hsize_t kChunkBytes = 128 * 1024;   // target chunk size
constexpr hsize_t kCompressFrom = 64 * 1024;  // Compress::Auto threshold
constexpr unsigned kGzipLevel = 4;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be 3 packed doubles");

// The most specific message on the HDF5 error stack (then cleared).
std::string hdf5_reason() {
  std::string msg;
  auto cb = [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
    if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, cb, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

[[noreturn]] void fail(const std::string& where, const std::string& what, bool hdf5 = true) {
  const int err = errno;  // the system's reason, when a write failed
  std::string m = where + ": " + what;
  if (hdf5 && (err == ENOSPC || err == EDQUOT || err == EFBIG))
    m += ": " + std::error_code(err, std::generic_category()).message() +
         " (free space, then rerun; a shear resumes with --resume)";
  else if (hdf5) {
    const std::string r = hdf5_reason();
    if (!r.empty()) m += " (HDF5: " + r + ")";
  }
  for (char& c : m)
    if (c == '\n') c = ' ';
  throw Error(m);
}

hid_t check(hid_t id, const std::string& where, const std::string& what) {
  if (id < 0) fail(where, what);
  return id;
}

void check_status(herr_t st, const std::string& where, const std::string& what) {
  if (st < 0) fail(where, what);
}

std::string shape_str(const std::vector<hsize_t>& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i) s += ",";
    s += std::to_string(d[i]);
  }
  return s + (d.size() == 1 ? ",)" : ")");
}

hsize_t product(const std::vector<hsize_t>& d, std::size_t from = 0) {
  hsize_t p = 1;
  for (std::size_t i = from; i < d.size(); ++i) p *= d[i];
  return p;
}

// Link creation list that makes missing intermediate groups.
Handle lcpl_intermediate() {
  Handle p(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(p.id(), 1);
  return p;
}

// A variable-length UTF-8 string type.
Handle vstring_type() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.id(), H5T_VARIABLE);
  H5Tset_cset(t.id(), H5T_CSET_UTF8);
  return t;
}

// Reads a one-element string attribute or dataset (variable or fixed length).
std::string read_string_obj(hid_t obj, bool attr, const std::string& where) {
  Handle ft(check(attr ? H5Aget_type(obj) : H5Dget_type(obj), where, "cannot get type"));
  if (H5Tget_class(ft.id()) != H5T_STRING) fail(where, "is not a string", false);
  Handle sp(check(attr ? H5Aget_space(obj) : H5Dget_space(obj), where, "cannot get dataspace"));
  if (H5Sget_simple_extent_npoints(sp.id()) != 1) fail(where, "is not a single string", false);
  if (H5Tis_variable_str(ft.id()) > 0) {
    Handle mt = vstring_type();
    char* p = nullptr;
    herr_t st = attr ? H5Aread(obj, mt.id(), &p) : H5Dread(obj, mt.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p);
    check_status(st, where, "cannot read string");
    std::string s = p ? p : "";
    if (p) H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(ft.id());
  Handle mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt.id(), n);
  std::string buf(n, '\0');
  herr_t st = attr ? H5Aread(obj, mt.id(), buf.data())
                   : H5Dread(obj, mt.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  check_status(st, where, "cannot read string");
  buf.resize(buf.find('\0') == std::string::npos ? n : buf.find('\0'));
  return buf;
}

// Replaces attribute `name` of object `obj` by a scalar of the given type.
void write_attr(hid_t obj, const std::string& name, hid_t ftype, hid_t mtype, const void* v,
                const std::string& where) {
  if (H5Aexists(obj, name.c_str()) > 0)
    check_status(H5Adelete(obj, name.c_str()), where, "cannot replace attribute");
  Handle sp(H5Screate(H5S_SCALAR));
  Handle a(check(H5Acreate2(obj, name.c_str(), ftype, sp.id(), H5P_DEFAULT, H5P_DEFAULT), where,
                 "cannot create attribute"));
  check_status(H5Awrite(a.id(), mtype, v), where, "cannot write attribute");
}

void write_string_attr(hid_t obj, const std::string& name, const std::string& v, const std::string& where) {
  Handle t = vstring_type();
  const char* p = v.c_str();
  write_attr(obj, name, t.id(), t.id(), &p, where);
}

// Chunk shape for rows of shape `row`: about kChunkBytes, at least one element.
std::vector<hsize_t> chunk_shape(const std::vector<hsize_t>& row, hsize_t elem_size) {
  std::vector<hsize_t> c(row.size() + 1);
  for (std::size_t i = 0; i < row.size(); ++i) c[i + 1] = row[i];
  const hsize_t row_bytes = product(row) * elem_size;
  if (row_bytes <= kChunkBytes) {
    c[0] = std::max<hsize_t>(1, kChunkBytes / row_bytes);
  } else {
    // One row per chunk, its first dimension split evenly.
    c[0] = 1;
    const hsize_t parts = (row_bytes + kChunkBytes - 1) / kChunkBytes;
    c[1] = std::max<hsize_t>(1, (row[0] + parts - 1) / parts);
  }
  return c;
}

// A dataset of shape `dims`, replacing one of the same name; chunked with
// gzip + shuffle when `chunks` is not empty.
Handle create_dataset(const Group& g, const std::string& name, hid_t ftype, const std::vector<hsize_t>& dims,
                      const std::vector<hsize_t>& chunks) {
  const std::string w = g.where(name);
  if (g.exists(name)) g.remove(name);
  Handle sp(check(H5Screate_simple(int(dims.size()), dims.data(), nullptr), w, "cannot create dataspace"));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (!chunks.empty()) {
    check_status(H5Pset_chunk(dcpl.id(), int(chunks.size()), chunks.data()), w, "cannot set chunks");
    H5Pset_shuffle(dcpl.id());
    H5Pset_deflate(dcpl.id(), kGzipLevel);
  }
  Handle lcpl = lcpl_intermediate();
  return Handle(check(H5Dcreate2(g.id(), name.c_str(), ftype, sp.id(), lcpl.id(), dcpl.id(), H5P_DEFAULT), w,
                      "cannot create dataset"));
}

// Writes a whole dataset of shape `dims`.
void write_block(const Group& g, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                 const std::vector<hsize_t>& dims, const std::string& units, Compress c) {
  const std::string w = g.where(name);
  const hsize_t n = product(dims);
  const hsize_t bytes = n * H5Tget_size(ftype);
  std::vector<hsize_t> ch;
  if (n > 0 && (c == Compress::Yes || (c == Compress::Auto && bytes >= kCompressFrom))) {
    ch = chunk_shape(std::vector<hsize_t>(dims.begin() + 1, dims.end()), H5Tget_size(ftype));
    ch[0] = std::min(ch[0], dims[0]);
  }
  Handle d = create_dataset(g, name, ftype, dims, ch);
  if (n > 0)
    check_status(H5Dwrite(d.id(), mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), w, "cannot write dataset");
  if (!units.empty()) write_string_attr(d.id(), "units", units, w);
  check_status(d.close(), w, "cannot write dataset");
}

// Appends `rows` rows of shape `row` to an extendible dataset (made on first use).
void append_block(const Group& g, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                  hsize_t rows, const std::vector<hsize_t>& row, const std::string& units) {
  const std::string w = g.where(name);
  const std::size_t rank = row.size() + 1;
  Handle d;
  std::vector<hsize_t> dims(rank);
  if (!g.exists(name)) {
    for (hsize_t r : row)
      if (r == 0) fail(w, "cannot make an extendible dataset with zero-width rows", false);
    std::vector<hsize_t> max(rank);
    dims[0] = 0;
    max[0] = H5S_UNLIMITED;
    for (std::size_t i = 0; i < row.size(); ++i) dims[i + 1] = max[i + 1] = row[i];
    Handle sp(check(H5Screate_simple(int(rank), dims.data(), max.data()), w, "cannot create dataspace"));
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    const std::vector<hsize_t> ch = chunk_shape(row, H5Tget_size(ftype));
    check_status(H5Pset_chunk(dcpl.id(), int(rank), ch.data()), w, "cannot set chunks");
    H5Pset_shuffle(dcpl.id());
    H5Pset_deflate(dcpl.id(), kGzipLevel);
    Handle lcpl = lcpl_intermediate();
    d = Handle(check(H5Dcreate2(g.id(), name.c_str(), ftype, sp.id(), lcpl.id(), dcpl.id(), H5P_DEFAULT), w,
                     "cannot create dataset"));
    if (!units.empty()) write_string_attr(d.id(), "units", units, w);
  } else {
    d = Handle(check(H5Dopen2(g.id(), name.c_str(), H5P_DEFAULT), w, "cannot open dataset"));
    Handle sp(check(H5Dget_space(d.id()), w, "cannot get dataspace"));
    if (H5Sget_simple_extent_ndims(sp.id()) != int(rank)) fail(w, "wrong rank to append to", false);
    H5Sget_simple_extent_dims(sp.id(), dims.data(), nullptr);
    for (std::size_t i = 0; i < row.size(); ++i)
      if (dims[i + 1] != row[i])
        fail(w, "cannot append rows of shape " + shape_str(row) + " to shape " + shape_str(dims), false);
  }
  if (rows == 0) return;
  std::vector<hsize_t> off(rank, 0), cnt(rank), grown(dims);
  off[0] = dims[0];
  cnt[0] = rows;
  for (std::size_t i = 0; i < row.size(); ++i) cnt[i + 1] = row[i];
  grown[0] = dims[0] + rows;
  check_status(H5Dset_extent(d.id(), grown.data()), w, "cannot extend dataset");
  Handle fs(check(H5Dget_space(d.id()), w, "cannot get dataspace"));
  check_status(H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, off.data(), nullptr, cnt.data(), nullptr), w,
               "cannot select rows");
  Handle ms(H5Screate_simple(int(rank), cnt.data(), nullptr));
  check_status(H5Dwrite(d.id(), mtype, ms.id(), fs.id(), H5P_DEFAULT, data), w, "cannot write rows");
  check_status(d.close(), w, "cannot write rows");
}

// Reads rows [start, start+count) (all when `all`) of a dataset whose trailing
// dimensions must equal `row`; returns the elements flat, row-major.
template <class T>
std::vector<T> read_block(const Group& g, const std::string& name, hid_t mtype,
                          const std::vector<hsize_t>& row, hsize_t start, hsize_t count, bool all) {
  const std::string w = g.where(name);
  Handle d(check(H5Dopen2(g.id(), name.c_str(), H5P_DEFAULT), w, "cannot open dataset"));
  Handle fs(check(H5Dget_space(d.id()), w, "cannot get dataspace"));
  const int rank = H5Sget_simple_extent_ndims(fs.id());
  std::vector<hsize_t> dims(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(fs.id(), dims.data(), nullptr);
  bool ok = rank == int(row.size()) + 1;
  for (std::size_t i = 0; ok && i < row.size(); ++i) ok = dims[i + 1] == row[i];
  if (!ok) {
    std::vector<hsize_t> want{0};
    want.insert(want.end(), row.begin(), row.end());
    std::string ws = shape_str(want);
    ws.replace(1, 1, "N");
    fail(w, "expected shape " + ws + ", found " + shape_str(dims), false);
  }
  if (all) {
    start = 0;
    count = dims[0];
  }
  if (start + count > dims[0])
    fail(w,
         "rows " + std::to_string(start) + ".." + std::to_string(start + count) + " out of range (" +
             std::to_string(dims[0]) + " rows)",
         false);
  std::vector<T> out(count * product(dims, 1));
  if (out.empty()) return out;
  std::vector<hsize_t> off(rank, 0), cnt(dims);
  off[0] = start;
  cnt[0] = count;
  check_status(H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, off.data(), nullptr, cnt.data(), nullptr), w,
               "cannot select rows");
  Handle ms(H5Screate_simple(rank, cnt.data(), nullptr));
  check_status(H5Dread(d.id(), mtype, ms.id(), fs.id(), H5P_DEFAULT, out.data()), w, "cannot read dataset");
  return out;
}

std::vector<Vec3> to_vec3(const std::vector<double>& f) {
  std::vector<Vec3> v(f.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  return v;
}

std::vector<Quat> to_quat(const std::vector<double>& f) {
  std::vector<Quat> q(f.size() / 4);
  for (std::size_t i = 0; i < q.size(); ++i)
    q[i] = Quat(f[4 * i], f[4 * i + 1], f[4 * i + 2], f[4 * i + 3]);  // w,x,y,z
  return q;
}

std::vector<double> from_quat(const std::vector<Quat>& q) {
  std::vector<double> f(4 * q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    f[4 * i] = q[i].w();
    f[4 * i + 1] = q[i].x();
    f[4 * i + 2] = q[i].y();
    f[4 * i + 3] = q[i].z();
  }
  return f;
}

// Closes every identifier into the file of `fid` (all references, all copies),
// so that the file is closed on disk now; stale Handles then skip their close.
void close_everything(hid_t fid, bool files = true) {
  const ssize_t n = H5Fget_obj_count(fid, H5F_OBJ_ALL);
  std::vector<hid_t> ids(n > 0 ? std::size_t(n) : 0);
  if (n > 0) H5Fget_obj_ids(fid, H5F_OBJ_ALL, std::size_t(n), ids.data());
  // Objects first, file identifiers last.
  std::stable_partition(ids.begin(), ids.end(), [](hid_t id) { return H5Iget_type(id) != H5I_FILE; });
  for (hid_t id : ids)
    while ((files || H5Iget_type(id) != H5I_FILE) && H5Iis_valid(id) > 0 && H5Idec_ref(id) > 0) {
    }
  H5Eclear2(H5E_DEFAULT);
}

// Files left open on purpose (~AtomicFile after a failure) must not be
// flushed when the process ends: the library's own exit handler is off.
const int kNoExitHandler = (H5dont_atexit(), 0);

const void* vdata(const std::vector<Vec3>& a) {
  return a.empty() ? nullptr : static_cast<const void*>(a[0].data());
}

}  // namespace

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// ---- Handle ----

Handle::Handle(const Handle& o) : id_(o.id_) {
  if (id_ >= 0) H5Iinc_ref(id_);
}

Handle& Handle::operator=(Handle o) noexcept {
  std::swap(id_, o.id_);
  return *this;
}

herr_t Handle::close() {
  if (id_ < 0) return 0;
  const hid_t id = std::exchange(id_, -1);
  if (H5Iis_valid(id) <= 0) {  // already closed by AtomicFile
    H5Eclear2(H5E_DEFAULT);
    return 0;
  }
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      return H5Fclose(id);
    case H5I_GROUP:
      return H5Gclose(id);
    case H5I_DATASET:
      return H5Dclose(id);
    case H5I_DATATYPE:
      return H5Tclose(id);
    case H5I_DATASPACE:
      return H5Sclose(id);
    case H5I_ATTR:
      return H5Aclose(id);
    case H5I_GENPROP_LST:
      return H5Pclose(id);
    default:
      return H5Idec_ref(id) < 0 ? -1 : 0;
  }
}

// ---- Group ----

Group::Group(Handle h, std::string file, std::string path)
    : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)) {}

std::string Group::full(const std::string& name) const {
  if (!name.empty() && name[0] == '/') return name;
  if (name.empty() || name == ".") return path_;
  return (path_ == "/" ? "/" : path_ + "/") + name;
}

std::string Group::where(const std::string& name) const { return file_ + ": " + full(name); }

std::string Group::attr_where(const std::string& name) const {
  return where(".") + ": attribute '" + name + "'";
}

bool Group::exists(const std::string& name) const {
  if (!h_.valid()) fail(where(name), "file or group is not open", false);
  if (name.empty() || name == "." || name == "/") return true;
  // H5Lexists needs every parent to exist: test the path one component at a time.
  std::string prefix = name[0] == '/' ? "/" : "";
  std::size_t pos = prefix.size();
  while (pos <= name.size()) {
    std::size_t next = name.find('/', pos);
    if (next == std::string::npos) next = name.size();
    if (next > pos) {
      prefix += name.substr(pos, next - pos);
      const htri_t e = H5Lexists(h_.id(), prefix.c_str(), H5P_DEFAULT);
      if (e <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
      prefix += "/";
    }
    pos = next + 1;
  }
  return true;
}

bool Group::is_group(const std::string& name) const {
  if (!exists(name)) return false;
  Handle o(check(H5Oopen(h_.id(), name.c_str(), H5P_DEFAULT), where(name), "cannot open object"));
  return H5Iget_type(o.id()) == H5I_GROUP;
}

Group Group::open_group(const std::string& name) const {
  const std::string w = where(name);
  if (!exists(name)) fail(w, "missing group", false);
  Handle g(check(H5Gopen2(h_.id(), name.c_str(), H5P_DEFAULT), w, "cannot open group"));
  return Group(std::move(g), file_, full(name));
}

Group Group::create_group(const std::string& name) const {
  Handle lcpl = lcpl_intermediate();
  Handle g(check(H5Gcreate2(h_.id(), name.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), where(name),
                 "cannot create group"));
  return Group(std::move(g), file_, full(name));
}

Group Group::require_group(const std::string& name) const {
  return exists(name) ? open_group(name) : create_group(name);
}

void Group::remove(const std::string& name) const {
  check_status(H5Ldelete(h_.id(), name.c_str(), H5P_DEFAULT), where(name), "cannot delete");
}

std::vector<hsize_t> Group::shape(const std::string& name) const {
  const std::string w = where(name);
  if (!exists(name)) fail(w, "missing dataset", false);
  Handle d(check(H5Dopen2(h_.id(), name.c_str(), H5P_DEFAULT), w, "cannot open dataset"));
  Handle sp(check(H5Dget_space(d.id()), w, "cannot get dataspace"));
  const int rank = H5Sget_simple_extent_ndims(sp.id());
  std::vector<hsize_t> dims(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(sp.id(), dims.data(), nullptr);
  return dims;
}

// ---- whole datasets ----

void Group::write(const std::string& name, const std::vector<double>& a, const std::string& units,
                  Compress c) const {
  write_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a.data(), {a.size()}, units, c);
}
void Group::write(const std::string& name, const std::vector<int32_t>& a, Compress c) const {
  write_block(*this, name, H5T_STD_I32LE, H5T_NATIVE_INT32, a.data(), {a.size()}, "", c);
}
void Group::write(const std::string& name, const std::vector<int64_t>& a, Compress c) const {
  write_block(*this, name, H5T_STD_I64LE, H5T_NATIVE_INT64, a.data(), {a.size()}, "", c);
}
void Group::write(const std::string& name, const std::vector<uint8_t>& a, Compress c) const {
  write_block(*this, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, a.data(), {a.size()}, "", c);
}
void Group::write(const std::string& name, const std::vector<Vec3>& a, const std::string& units,
                  Compress c) const {
  write_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vdata(a), {a.size(), 3}, units, c);
}
void Group::write(const std::string& name, const std::vector<Quat>& a, Compress c) const {
  const std::vector<double> f = from_quat(a);
  write_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, f.data(), {a.size(), 4}, "1", c);
}

void Group::write_string(const std::string& name, const std::string& text) const {
  const std::string w = where(name);
  if (exists(name)) remove(name);
  Handle t = vstring_type();
  Handle sp(H5Screate(H5S_SCALAR));
  Handle lcpl = lcpl_intermediate();
  Handle d(check(H5Dcreate2(h_.id(), name.c_str(), t.id(), sp.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), w,
                 "cannot create dataset"));
  const char* p = text.c_str();
  check_status(H5Dwrite(d.id(), t.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), w, "cannot write string");
  check_status(d.close(), w, "cannot write string");
}

std::vector<double> Group::read_f64(const std::string& name) const {
  return read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {}, 0, 0, true);
}
std::vector<int32_t> Group::read_i32(const std::string& name) const {
  return read_block<int32_t>(*this, name, H5T_NATIVE_INT32, {}, 0, 0, true);
}
std::vector<int64_t> Group::read_i64(const std::string& name) const {
  return read_block<int64_t>(*this, name, H5T_NATIVE_INT64, {}, 0, 0, true);
}
std::vector<uint8_t> Group::read_u8(const std::string& name) const {
  return read_block<uint8_t>(*this, name, H5T_NATIVE_UINT8, {}, 0, 0, true);
}
std::vector<Vec3> Group::read_vec3(const std::string& name) const {
  return to_vec3(read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {3}, 0, 0, true));
}
std::vector<Quat> Group::read_quat(const std::string& name) const {
  return to_quat(read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {4}, 0, 0, true));
}

void Group::write(const std::string& name, const std::vector<double>& a, const std::vector<hsize_t>& dims,
                  const std::string& units, Compress c) const {
  if (product(dims) != a.size()) fail(where(name), "data size does not match the shape", false);
  write_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a.data(), dims, units, c);
}
void Group::write(const std::string& name, const std::vector<int32_t>& a, const std::vector<hsize_t>& dims,
                  Compress c) const {
  if (product(dims) != a.size()) fail(where(name), "data size does not match the shape", false);
  write_block(*this, name, H5T_STD_I32LE, H5T_NATIVE_INT32, a.data(), dims, "", c);
}

std::vector<double> Group::read_row_f64(const std::string& name, hsize_t k) const {
  const std::vector<hsize_t> dims = shape(name);
  if (dims.empty()) fail(where(name), "no rows to read (a scalar dataset)", false);
  return read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {dims.begin() + 1, dims.end()}, k, 1, false);
}

std::vector<double> Group::read_flat_f64(const std::string& name) const {
  const std::vector<hsize_t> dims = shape(name);
  if (!dims.empty())
    return read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {dims.begin() + 1, dims.end()}, 0, 0, true);
  const std::string w = where(name);
  Handle d(check(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), w, "cannot open dataset"));
  std::vector<double> v(1);
  check_status(H5Dread(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), w,
               "cannot read dataset");
  return v;
}

std::vector<std::string> Group::members() const {
  H5G_info_t info;
  check_status(H5Gget_info(id(), &info), where(""), "cannot list the group");
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) fail(where(""), "cannot list the group", false);
    std::string name(std::size_t(n), '\0');
    H5Lget_name_by_idx(id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), n + 1, H5P_DEFAULT);
    out.push_back(name);
  }
  return out;
}

// ---- RowDataset ----

namespace {
// One leading row per chunk.
Handle create_rows(const Group& g, const std::string& name, hid_t ftype, const std::vector<hsize_t>& dims) {
  std::vector<hsize_t> ch;
  if (product(dims) > 0) {
    ch = dims;
    ch[0] = 1;
  }
  return create_dataset(g, name, ftype, dims, ch);
}
}  // namespace

RowDataset::RowDataset(const Group& g, const std::string& name, hsize_t rows,
                       const std::vector<hsize_t>& row_dims, const std::string& units)
    : where_(g.where(name)) {
  dims_ = {rows};
  dims_.insert(dims_.end(), row_dims.begin(), row_dims.end());
  d_ = create_rows(g, name, H5T_IEEE_F64LE, dims_);
  g.set_units(name, units);
}

RowDataset RowDataset::int32(const Group& g, const std::string& name, hsize_t rows,
                             const std::vector<hsize_t>& row_dims) {
  RowDataset r;
  r.where_ = g.where(name);
  r.dims_ = {rows};
  r.dims_.insert(r.dims_.end(), row_dims.begin(), row_dims.end());
  r.d_ = create_rows(g, name, H5T_STD_I32LE, r.dims_);
  return r;
}

void RowDataset::write_raw(hsize_t row, hid_t mtype, const void* data, std::size_t n) const {
  if (row >= dims_[0] || n != product(dims_, 1)) fail(where_, "row out of range or of the wrong size", false);
  Handle fs(H5Dget_space(d_.id()));
  std::vector<hsize_t> start(dims_.size(), 0), count = dims_;
  start[0] = row;
  count[0] = 1;
  check_status(H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
               where_, "cannot select row");
  Handle ms(H5Screate_simple(int(count.size()), count.data(), nullptr));
  check_status(H5Dwrite(d_.id(), mtype, ms.id(), fs.id(), H5P_DEFAULT, data), where_, "cannot write row");
}

void RowDataset::close() { check_status(d_.close(), where_, "cannot write rows"); }

void RowDataset::write(hsize_t row, const std::vector<double>& data) const {
  write_raw(row, H5T_NATIVE_DOUBLE, data.data(), data.size());
}
void RowDataset::write(hsize_t row, const std::vector<int32_t>& data) const {
  write_raw(row, H5T_NATIVE_INT32, data.data(), data.size());
}

std::vector<double> Group::read_f64(const std::string& name, hsize_t start, hsize_t count) const {
  return read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {}, start, count, false);
}
std::vector<int32_t> Group::read_i32(const std::string& name, hsize_t start, hsize_t count) const {
  return read_block<int32_t>(*this, name, H5T_NATIVE_INT32, {}, start, count, false);
}
std::vector<int64_t> Group::read_i64(const std::string& name, hsize_t start, hsize_t count) const {
  return read_block<int64_t>(*this, name, H5T_NATIVE_INT64, {}, start, count, false);
}
std::vector<Vec3> Group::read_vec3(const std::string& name, hsize_t start, hsize_t count) const {
  return to_vec3(read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {3}, start, count, false));
}

std::string Group::read_string(const std::string& name) const {
  const std::string w = where(name);
  Handle d(check(H5Dopen2(h_.id(), name.c_str(), H5P_DEFAULT), w, "cannot open dataset"));
  return read_string_obj(d.id(), false, w);
}

// ---- extendible datasets ----

void Group::append_rows(const std::string& name, const std::vector<double>& a,
                        const std::string& units) const {
  append_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a.data(), a.size(), {}, units);
}
void Group::append_rows(const std::string& name, const std::vector<int32_t>& a) const {
  append_block(*this, name, H5T_STD_I32LE, H5T_NATIVE_INT32, a.data(), a.size(), {}, "");
}
void Group::append_rows(const std::string& name, const std::vector<int64_t>& a) const {
  append_block(*this, name, H5T_STD_I64LE, H5T_NATIVE_INT64, a.data(), a.size(), {}, "");
}
void Group::append_rows(const std::string& name, const std::vector<Vec3>& a, const std::string& units) const {
  append_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vdata(a), a.size(), {3}, units);
}
void Group::append_frame(const std::string& name, const std::vector<Vec3>& a,
                         const std::string& units) const {
  append_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vdata(a), 1, {a.size(), 3}, units);
}
void Group::append_frame(const std::string& name, const std::vector<Quat>& a) const {
  const std::vector<double> f = from_quat(a);
  append_block(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, f.data(), 1, {a.size(), 4}, "1");
}

std::vector<Vec3> Group::read_frame_vec3(const std::string& name, hsize_t k) const {
  const std::vector<hsize_t> s = shape(name);
  if (s.size() != 3) fail(where(name), "expected shape (k,N,3), found " + shape_str(s), false);
  return to_vec3(read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {s[1], 3}, k, 1, false));
}
std::vector<Quat> Group::read_frame_quat(const std::string& name, hsize_t k) const {
  const std::vector<hsize_t> s = shape(name);
  if (s.size() != 3) fail(where(name), "expected shape (k,N,4), found " + shape_str(s), false);
  return to_quat(read_block<double>(*this, name, H5T_NATIVE_DOUBLE, {s[1], 4}, k, 1, false));
}

// ---- attributes ----

void Group::set_attr(const std::string& name, double v) const {
  write_attr(h_.id(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, attr_where(name));
}
void Group::set_attr(const std::string& name, double v, const std::string& units) const {
  set_attr(name, v);
  set_attr(name + "_units", units);
}
void Group::set_attr(const std::string& name, int64_t v) const {
  write_attr(h_.id(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, attr_where(name));
}
void Group::set_attr(const std::string& name, const std::string& v) const {
  write_string_attr(h_.id(), name, v, attr_where(name));
}

bool Group::has_attr(const std::string& name) const {
  if (!h_.valid()) fail(attr_where(name), "file or group is not open", false);
  const htri_t e = H5Aexists(h_.id(), name.c_str());
  if (e < 0) H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

namespace {
// Opens attribute `name` of `obj` and checks that it holds one value.
Handle open_attr(hid_t obj, const std::string& name, const std::string& w) {
  if (H5Aexists(obj, name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    fail(w, "not found", false);
  }
  Handle a(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), w, "cannot open attribute"));
  Handle sp(check(H5Aget_space(a.id()), w, "cannot get dataspace"));
  if (H5Sget_simple_extent_npoints(sp.id()) != 1) fail(w, "is not a scalar attribute", false);
  return a;
}
}  // namespace

double Group::attr_double(const std::string& name) const {
  const std::string w = attr_where(name);
  Handle a = open_attr(h_.id(), name, w);
  double v = 0;
  check_status(H5Aread(a.id(), H5T_NATIVE_DOUBLE, &v), w, "cannot read as a number");
  return v;
}

int64_t Group::attr_int(const std::string& name) const {
  const std::string w = attr_where(name);
  Handle a = open_attr(h_.id(), name, w);
  Handle t(H5Aget_type(a.id()));
  if (H5Tget_class(t.id()) != H5T_INTEGER) fail(w, "is not an integer", false);
  int64_t v = 0;
  check_status(H5Aread(a.id(), H5T_NATIVE_INT64, &v), w, "cannot read as an integer");
  return v;
}

std::string Group::attr_string(const std::string& name) const {
  const std::string w = attr_where(name);
  Handle a = open_attr(h_.id(), name, w);
  return read_string_obj(a.id(), true, w);
}

void Group::set_units(const std::string& name, const std::string& units) const {
  const std::string w = where(name);
  Handle o(check(H5Oopen(h_.id(), name.c_str(), H5P_DEFAULT), w, "cannot open object"));
  write_string_attr(o.id(), "units", units, w);
}

std::string Group::units(const std::string& name) const {
  const std::string w = where(name);
  Handle o(check(H5Oopen(h_.id(), name.c_str(), H5P_DEFAULT), w, "cannot open object"));
  if (H5Aexists(o.id(), "units") <= 0) return "";
  Handle a(check(H5Aopen(o.id(), "units", H5P_DEFAULT), w, "cannot open attribute units"));
  return read_string_obj(a.id(), true, w + ": attribute 'units'");
}

// ---- File ----

File File::create(const std::string& path) {
  silence_errors();
  Handle f(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), path,
                 "cannot create HDF5 file"));
  File file;
  file.h_ = std::move(f);
  file.file_ = path;
  file.path_ = "/";
  return file;
}

File File::open(const std::string& path, Mode mode) {
  silence_errors();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "no such file", false);
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file", false);
  const unsigned flags = mode == Mode::ReadOnly ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  Handle f(check(H5Fopen(path.c_str(), flags, H5P_DEFAULT), path, "cannot open HDF5 file"));
  File file;
  file.h_ = std::move(f);
  file.file_ = path;
  file.path_ = "/";
  return file;
}

void File::flush() const { check_status(H5Fflush(h_.id(), H5F_SCOPE_GLOBAL), file_, "cannot flush"); }

void File::close() { h_.reset(); }

// ---- AtomicFile ----

AtomicFile::AtomicFile(const std::string& path)
    : path_(output_target(path)), tmp_(path_ + ".tmp." + std::to_string(::getpid())) {
  file_ = File::create(tmp_);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  // Something failed. The temporary goes; its objects are closed, but not
  // the file itself: HDF5 1.10 can crash closing a file whose writes failed
  // (a full disk), and nothing of it is wanted. The file id is abandoned
  // to the end of the process, which does not flush it (H5dont_atexit).
  if (file_.is_open()) close_everything(file_.id(), false);
  file_.abandon();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void AtomicFile::commit() {
  if (committed_) return;
  if (!file_.is_open()) fail(tmp_, "file already closed", false);
  file_.flush();
  close_everything(file_.id());
  file_.close();
  // Make the data durable before the rename publishes it.
  const int fd = ::open(tmp_.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    fail(tmp_, "cannot fsync", false);
  }
  ::close(fd);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::error_code(errno, std::generic_category()).message();
    fail(path_, "cannot rename " + tmp_ + " onto it: " + why, false);
  }
  committed_ = true;
}

}  // namespace lsc::h5
