#include "libcommon/io/schema.hpp"

#include <cmath>
#include <ctime>

#include "libcommon/engine/material.hpp"

#ifndef LSC_VERSION
#define LSC_VERSION "unknown"
#endif

namespace lsc {

namespace {

constexpr std::size_t kSeriesBuffer = 1024;  // series rows buffered before a write

[[noreturn]] void bad(const h5::Group& g, const std::string& name, const std::string& what) {
  throw Error(g.where(name) + ": " + what);
}

[[noreturn]] void bad_attr(const h5::Group& g, const std::string& name, const std::string& what) {
  throw Error(g.attr_where(name) + ": " + what);
}

std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool valid_kind(const std::string& k) {
  return k == "particles" || k == "state" || k == "snapshots" || k == "fields" || k == "profiles";
}

std::vector<double> to_vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// A (3,) dataset as a Vec3.
Vec3 read_triple(const h5::Group& g, const std::string& name) {
  const std::vector<double> a = g.read_f64(name);
  if (a.size() != 3) bad(g, name, "expected 3 values, found " + std::to_string(a.size()));
  return Vec3(a[0], a[1], a[2]);
}

void need_size(const h5::Group& g, const std::string& name, std::size_t got, std::size_t want,
               const std::string& of) {
  if (got != want)
    bad(g, name, "has " + std::to_string(got) + " rows, expected " + std::to_string(want) + " (" + of + ")");
}

void need_finite(const h5::Group& g, const std::string& name, const std::vector<Vec3>& a,
                 const std::string& where = "") {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!a[i].allFinite()) bad(g, name, "non-finite value in row " + std::to_string(i) + where);
}

void need_index(const h5::Group& g, const std::string& name, const std::vector<int32_t>& a, std::size_t n,
                const std::string& of) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] < 0 || std::size_t(a[i]) >= n)
      bad(g, name,
          "index " + std::to_string(a[i]) + " in row " + std::to_string(i) + " out of range (" +
              std::to_string(n) + " " + of + ")");
}

// Member `name` of g, read with `read`, of n rows like `of`.
template <class T>
std::vector<T> read_rows(const h5::Group& g, const std::string& name,
                         std::vector<T> (h5::Group::*read)(const std::string&) const, std::size_t n,
                         const std::string& of) {
  std::vector<T> v = (g.*read)(name);
  need_size(g, name, v.size(), n, of);
  return v;
}

double positive_attr(const h5::Group& g, const std::string& name, bool allow_zero) {
  const double v = g.attr_double(name);
  if (!std::isfinite(v) || v < 0 || (!allow_zero && v == 0))
    bad_attr(g, name, "must be finite and " + std::string(allow_zero ? ">= 0" : "> 0"));
  return v;
}

}  // namespace

// ---- provenance ----

void write_provenance(const h5::File& f, const std::string& kind, const Provenance& p) {
  if (!valid_kind(kind)) throw Error(f.file_name() + ": unknown file kind '" + kind + "'");
  f.set_attr("schema", kSchemaName);
  f.set_attr("schema_version", kSchemaVersion);
  f.set_attr("kind", kind);
  f.set_attr("program", p.program);
  f.set_attr("program_version", LSC_VERSION);
  f.set_attr("command_line", p.command_line);
  f.set_attr("created", iso_now());
  f.write_string("config", p.config_toml);
}

void write_continuation(const h5::File& f, const Continuation& c) {
  if (c.continues.empty()) return;
  f.set_attr("continues", c.continues);
  f.set_attr("changes", c.changes);
}

Continuation read_continuation(const h5::File& f) {
  if (!f.has_attr("continues")) return {};
  return {f.attr_string("continues"), f.attr_string("changes")};
}

Provenance read_provenance(const h5::File& f) {
  Provenance p;
  p.program = f.attr_string("program");
  p.command_line = f.attr_string("command_line");
  p.config_toml = f.exists("config") ? f.read_string("config") : "";
  return p;
}

void check_kind(const h5::File& f, const std::string& kind) {
  const std::string& n = f.file_name();
  if (!f.has_attr("schema") || f.attr_string("schema") != kSchemaName)
    throw Error(n + ": not an lsc file (no root attribute schema = \"lsc\")");
  if (!f.has_attr("schema_version")) throw Error(n + ": lsc file without schema_version");
  const int64_t v = f.attr_int("schema_version");
  if (v < 1 || v > kSchemaVersion)
    throw Error(n + ": schema_version " + std::to_string(v) + " is not supported (this " +
                "program reads versions 1 to " + std::to_string(kSchemaVersion) + ")");
  const std::string k = f.has_attr("kind") ? f.attr_string("kind") : "";
  if (k != kind) throw Error(n + ": is a '" + k + "' file, expected '" + kind + "'");
}

void check_kind(const std::string& path, const std::string& kind) {
  check_kind(h5::File::open(path, h5::Mode::ReadOnly), kind);
}

std::string kind_of(const std::string& path) {
  const h5::File f = h5::File::open(path, h5::Mode::ReadOnly);
  return f.has_attr("kind") ? f.attr_string("kind") : "";
}

h5::File open_checked(const std::string& path, const std::string& kind) {
  h5::File f = h5::File::open(path, h5::Mode::ReadOnly);
  check_kind(f, kind);
  return f;
}

// ---- state ----

void write_template(const h5::Group& g, const ParticleTemplate& t) {
  g.set_attr("shape", t.shape);
  g.set_attr("n", int64_t{t.n});
  g.set_attr("equivalent", t.equivalent);
  g.write("offsets", t.offsets, "1");
  g.write("radii", t.radii, "1");
}

ParticleTemplate read_template(const h5::Group& g) {
  ParticleTemplate t;
  t.shape = g.attr_string("shape");
  t.n = static_cast<int>(g.attr_int("n"));
  t.equivalent = g.attr_double("equivalent");
  t.offsets = g.read_vec3("offsets");
  t.radii = g.read_f64("radii");
  ParticleTemplate built;
  try {
    built = particle_template(t.shape, t.n);
  } catch (const Error& e) {
    bad_attr(g, "shape", e.what());
  }
  if (t.offsets != built.offsets || t.radii != built.radii || t.equivalent != built.equivalent)
    bad(g, "offsets", "not the spheres of the registry's " + t.shape + " of " + std::to_string(t.n));
  return t;
}

namespace {
// The law and its own parameters (material_keys: the scene's names); the
// walls' group without the law and the density, which are the particles'.
void write_material(const h5::Group& mat, const Material& m, bool walls) {
  if (!walls) mat.set_attr("law", law_name(m.law));
  for (const MaterialKey& k : material_keys())
    if ((!k.law || *k.law == m.law) && (!walls || k.wall)) mat.set_attr(k.name, m.*k.member, k.unit);
}
}  // namespace

void write_state(const h5::Group& g, const State& s) {
  const Bodies& b = s.bodies;
  const Spheres& sp = s.spheres;
  const ContactHistory& h = s.history;
  const std::size_t n = b.size(), m = sp.size();
  if (b.v.size() != n || b.w.size() != n || b.q.size() != n || b.mass.size() != n || b.inertia.size() != n ||
      b.first.size() != n || b.count.size() != n || b.kinematic.size() != n)
    bad(g, "bodies", "write_state: body arrays differ in length");
  if (sp.r.size() != m || sp.body.size() != m || sp.offset.size() != m)
    bad(g, "spheres", "write_state: sphere arrays differ in length");
  if (h.j.size() != h.i.size() || h.spring.size() != h.i.size())
    bad(g, "history", "write_state: history arrays differ in length");

  g.set_attr("time", s.time, "s");
  g.set_attr("step", s.step);
  g.write("gravity", to_vec(s.gravity), "m/s^2");

  const h5::Group d = g.require_group("domain");
  d.write("lo", to_vec(s.domain.lo), "m");
  d.write("hi", to_vec(s.domain.hi), "m");
  const auto& per = s.domain.periodic;
  d.write("periodic", std::vector<uint8_t>{uint8_t(per[0]), uint8_t(per[1]), uint8_t(per[2])});

  write_material(g.require_group("material"), s.material, false);
  write_material(g.require_group("wall_material"), s.walls(), true);

  const h5::Group bg = g.require_group("bodies");
  bg.write("x", b.x, "m");
  bg.write("v", b.v, "m/s");
  bg.write("w", b.w, "1/s");
  bg.write("q", b.q);
  bg.write("mass", b.mass, "kg");
  bg.write("inertia", b.inertia, "kg m^2");
  bg.write("first", b.first);
  bg.write("count", b.count);
  bg.write("kinematic", b.kinematic);

  const h5::Group sg = g.require_group("spheres");
  sg.write("x", sp.x, "m");
  sg.write("r", sp.r, "m");
  sg.write("body", sp.body);
  sg.write("offset", sp.offset, "m");

  const h5::Group hg = g.require_group("history");
  hg.write("i", h.i);
  hg.write("j", h.j);
  hg.write("spring", h.spring, "N");
}

namespace {

// The schema version of the file holding g (kSchemaVersion for a group
// of a file without one: a state written alone, as tests do).
int64_t file_version(const h5::Group& g) {
  const h5::Group root = g.open_group("/");
  return root.has_attr("schema_version") ? root.attr_int("schema_version") : kSchemaVersion;
}

// The parameters of m's law (and the walls': those they may set) from
// their attributes, by the names of material_keys (version 1: its legacy ones).
void read_material(const h5::Group& mat, Material& m, bool v1, bool walls) {
  for (const MaterialKey& k : material_keys()) {
    if ((k.law && *k.law != m.law) || (walls && !k.wall)) continue;
    const std::string name = v1 ? k.legacy : k.name;
    const bool may_be_zero = k.member == &Material::friction || k.member == &Material::damping;
    m.*k.member =
        k.member == &Material::poisson ? mat.attr_double(name) : positive_attr(mat, name, may_be_zero);
  }
  if (m.law == ContactLaw::hertz_mindlin && !(m.poisson > -1 && m.poisson < 0.5))
    bad_attr(mat, v1 ? "nu" : "poisson", "must be in (-1, 0.5)");
  if (m.law == ContactLaw::linear && !(m.restitution <= 1))
    bad_attr(mat, v1 ? "e" : "restitution", "must be in (0, 1]");
}

// Time, step, gravity, domain and material of a state group.
void read_scene(const h5::Group& g, State& s) {
  s.time = g.attr_double("time");
  if (!std::isfinite(s.time)) bad_attr(g, "time", "not finite");
  s.step = g.attr_int("step");
  if (s.step < 0) bad_attr(g, "step", "negative");
  s.gravity = read_triple(g, "gravity");
  if (!s.gravity.allFinite()) bad(g, "gravity", "not finite");

  const h5::Group d = g.open_group("domain");
  s.domain.lo = read_triple(d, "lo");
  s.domain.hi = read_triple(d, "hi");
  if (!s.domain.lo.allFinite() || !s.domain.hi.allFinite() ||
      !(s.domain.lo.array() < s.domain.hi.array()).all())
    bad(d, "hi", "domain must be finite with lo < hi");
  const std::vector<uint8_t> per = d.read_u8("periodic");
  need_size(d, "periodic", per.size(), 3, "one per axis");
  for (int k = 0; k < 3; ++k) s.domain.periodic[k] = per[k] != 0;

  // (Files without `law` are Hertz-Mindlin: all files before the linear law.)
  const h5::Group mat = g.open_group("material");
  Material& m = s.material;
  if (mat.has_attr("law")) {
    const std::string law = mat.attr_string("law");
    if (law != law_name(ContactLaw::hertz_mindlin) && law != law_name(ContactLaw::linear))
      bad_attr(mat, "law", "\"" + law + "\" is not a contact law (hertz_mindlin or linear)");
    m.law = law == law_name(ContactLaw::linear) ? ContactLaw::linear : ContactLaw::hertz_mindlin;
  }
  const bool v1 = file_version(g) == 1;
  read_material(mat, m, v1, false);
  // Version 1 had one material for particles and walls.
  s.wall_material.reset();
  if (!v1) {
    Material w = m;
    read_material(g.open_group("wall_material"), w, false, true);
    s.wall_material = walls_if_different(m, w);
  }
}

void read_bodies(const h5::Group& bg, Bodies& b) {
  using G = h5::Group;
  b.x = bg.read_vec3("x");
  const std::size_t n = b.x.size();
  const std::string of = "bodies/x";
  b.v = read_rows(bg, "v", &G::read_vec3, n, of);
  b.w = read_rows(bg, "w", &G::read_vec3, n, of);
  b.q = read_rows(bg, "q", &G::read_quat, n, of);
  b.mass = read_rows(bg, "mass", &G::read_f64, n, of);
  b.inertia = read_rows(bg, "inertia", &G::read_vec3, n, of);
  b.first = read_rows(bg, "first", &G::read_i32, n, of);
  b.count = read_rows(bg, "count", &G::read_i32, n, of);
  b.kinematic = read_rows(bg, "kinematic", &G::read_u8, n, of);
  need_finite(bg, "x", b.x);
  need_finite(bg, "v", b.v);
  need_finite(bg, "w", b.w);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row = " in row " + std::to_string(i);
    if (!b.q[i].coeffs().allFinite() || std::abs(b.q[i].norm() - 1) > 1e-6)
      bad(bg, "q", "not a finite unit quaternion" + row);
    if (b.kinematic[i] > 1) bad(bg, "kinematic", "must be 0 or 1" + row);
    // Walls (kinematic) carry mass and inertia +inf; dynamic bodies finite > 0.
    const bool wall = b.kinematic[i] == 1;
    if (!(b.mass[i] > 0) || (!wall && !std::isfinite(b.mass[i])))
      bad(bg, "mass", std::string(wall ? "must be > 0" : "must be finite and > 0") + row);
    if (!(b.inertia[i].array() > 0).all() || (!wall && !b.inertia[i].allFinite()))
      bad(bg, "inertia", std::string(wall ? "must be > 0" : "must be finite and > 0") + row);
  }
}

void read_spheres(const h5::Group& sg, std::size_t n_bodies, Spheres& sp) {
  using G = h5::Group;
  sp.x = sg.read_vec3("x");
  const std::size_t m = sp.x.size();
  sp.r = read_rows(sg, "r", &G::read_f64, m, "spheres/x");
  sp.body = read_rows(sg, "body", &G::read_i32, m, "spheres/x");
  sp.offset = read_rows(sg, "offset", &G::read_vec3, m, "spheres/x");
  need_finite(sg, "x", sp.x);
  need_finite(sg, "offset", sp.offset);
  for (std::size_t i = 0; i < m; ++i)
    if (!std::isfinite(sp.r[i]) || !(sp.r[i] > 0))
      bad(sg, "r", "radius must be finite and > 0 in row " + std::to_string(i));
  need_index(sg, "body", sp.body, n_bodies, "bodies");
}

// Each body owns the contiguous spheres first .. first+count-1, all spheres owned once.
void check_ownership(const h5::Group& bg, const h5::Group& sg, const Bodies& b, const Spheres& sp) {
  const std::size_t n = b.x.size(), m = sp.x.size();
  int64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row = " in row " + std::to_string(i);
    if (b.count[i] < 1) bad(bg, "count", "must be >= 1" + row);
    if (b.first[i] < 0 || int64_t(b.first[i]) + b.count[i] > int64_t(m))
      bad(bg, "first", "sphere range out of range (" + std::to_string(m) + " spheres)" + row);
    for (int32_t k = b.first[i]; k < b.first[i] + b.count[i]; ++k)
      if (sp.body[k] != int32_t(i))
        bad(sg, "body",
            "sphere " + std::to_string(k) + " is in the range of body " + std::to_string(i) +
                " but names body " + std::to_string(sp.body[k]));
    total += b.count[i];
  }
  if (total != int64_t(m))
    bad(bg, "count", "sums to " + std::to_string(total) + ", expected " + std::to_string(m));
}

void read_history(const h5::Group& hg, std::size_t m, ContactHistory& h) {
  h.i = hg.read_i32("i");
  h.j = read_rows(hg, "j", &h5::Group::read_i32, h.i.size(), "history/i");
  h.spring = read_rows(hg, "spring", &h5::Group::read_vec3, h.i.size(), "history/i");
  need_index(hg, "i", h.i, m, "spheres");
  need_index(hg, "j", h.j, m, "spheres");
  for (std::size_t k = 0; k < h.i.size(); ++k)
    if (h.i[k] >= h.j[k]) bad(hg, "j", "expected i < j in row " + std::to_string(k));
  need_finite(hg, "spring", h.spring);
}

}  // namespace

State read_state(const h5::Group& g) {
  State s;
  read_scene(g, s);
  const h5::Group bg = g.open_group("bodies"), sg = g.open_group("spheres");
  read_bodies(bg, s.bodies);
  read_spheres(sg, s.bodies.x.size(), s.spheres);
  check_ownership(bg, sg, s.bodies, s.spheres);
  read_history(g.open_group("history"), s.spheres.x.size(), s.history);
  return s;
}

// ---- snapshot series ----

SnapshotWriter::SnapshotWriter(const h5::Group& root, const State& initial)
    : n_bodies_(initial.num_bodies()) {
  if (n_bodies_ == 0) bad(root, "snapshots", "cannot record a state without bodies");
  if (!root.exists("initial")) write_state(root.create_group("initial"), initial);
  snap_ = root.require_group("snapshots");
  series_ = root.require_group("series");
  if (snap_.exists("time")) {
    // Continue an existing series.
    n_ = snap_.shape("time")[0];
    const std::vector<int64_t> off = snap_.read_i64("contacts/offset");
    need_size(snap_, "contacts/offset", off.size(), n_ + 1, "snapshots + 1");
    n_contacts_ = off.back();
    if (n_ > 0 && snap_.shape("x")[1] != n_bodies_)
      bad(snap_, "x",
          "existing series has " + std::to_string(snap_.shape("x")[1]) + " bodies, state has " +
              std::to_string(n_bodies_));
    return;
  }
  snap_.set_attr("bodies", "all");
  snap_.append_rows("time", std::vector<double>{}, "s");
  snap_.append_rows("step", std::vector<int64_t>{});
  for (const char* k : {"contacts/si", "contacts/sj", "contacts/bi", "contacts/bj"})
    snap_.append_rows(k, std::vector<int32_t>{});
  snap_.append_rows("contacts/point", std::vector<Vec3>{}, "m");
  snap_.append_rows("contacts/force", std::vector<Vec3>{}, "N");
  snap_.append_rows("contacts/shift", std::vector<Vec3>{}, "m");
  snap_.append_rows("contacts/offset", std::vector<int64_t>{0});
}

SnapshotWriter::~SnapshotWriter() {
  try {
    flush();
  } catch (...) {
  }
}

void SnapshotWriter::append(const State& s, const std::vector<Contact>& contacts) {
  if (s.num_bodies() != n_bodies_)
    bad(snap_, "x",
        "snapshot has " + std::to_string(s.num_bodies()) + " bodies, the series has " +
            std::to_string(n_bodies_));
  flush();
  const std::size_t c = contacts.size();
  std::vector<int32_t> si(c), sj(c), bi(c), bj(c);
  std::vector<Vec3> point(c), force(c), shift(c);
  for (std::size_t k = 0; k < c; ++k) {
    const Contact& ct = contacts[k];
    si[k] = ct.si;
    sj[k] = ct.sj;
    bi[k] = ct.bi;
    bj[k] = ct.bj;
    point[k] = ct.point;
    force[k] = ct.force;
    shift[k] = ct.shift;
  }
  // Contacts and bodies first; offset, step and time last (time's length is the count).
  snap_.append_rows("contacts/si", si);
  snap_.append_rows("contacts/sj", sj);
  snap_.append_rows("contacts/bi", bi);
  snap_.append_rows("contacts/bj", bj);
  snap_.append_rows("contacts/point", point, "m");
  snap_.append_rows("contacts/force", force, "N");
  snap_.append_rows("contacts/shift", shift, "m");
  snap_.append_frame("x", s.bodies.x, "m");
  snap_.append_frame("v", s.bodies.v, "m/s");
  snap_.append_frame("w", s.bodies.w, "1/s");
  snap_.append_frame("q", s.bodies.q);
  n_contacts_ += int64_t(c);
  snap_.append_rows("contacts/offset", std::vector<int64_t>{n_contacts_});
  snap_.append_rows("step", std::vector<int64_t>{s.step});
  snap_.append_rows("time", std::vector<double>{s.time}, "s");
  ++n_;
}

void SnapshotWriter::append_series(const SeriesRow& row) {
  pending_.push_back(row);
  if (pending_.size() >= kSeriesBuffer) flush();
}

void SnapshotWriter::flush() {
  if (pending_.empty()) return;
  Series s;
  for (const SeriesRow& r : pending_) {
    s.time.push_back(r.time);
    s.kinetic_energy.push_back(r.kinetic_energy);
    s.contacts.push_back(r.contacts);
    s.mean_overlap.push_back(r.mean_overlap);
    s.wall_force_lower.push_back(r.wall_force_lower);
    s.wall_force_upper.push_back(r.wall_force_upper);
  }
  pending_.clear();
  series_.append_rows("kinetic_energy", s.kinetic_energy, "J");
  series_.append_rows("contacts", s.contacts);
  series_.append_rows("mean_overlap", s.mean_overlap, "m");
  series_.append_rows("wall_force_lower", s.wall_force_lower, "N");
  series_.append_rows("wall_force_upper", s.wall_force_upper, "N");
  series_.append_rows("time", s.time, "s");
}

SnapshotReader::SnapshotReader(const h5::Group& root) : root_(root), snap_(root.open_group("snapshots")) {
  time_ = snap_.read_f64("time");
  const std::size_t n = time_.size();
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(time_[k])) bad(snap_, "time", "non-finite value in row " + std::to_string(k));
  step_ = snap_.read_i64("step");
  need_size(snap_, "step", step_.size(), n, "snapshots/time");
  offset_ = snap_.read_i64("contacts/offset");
  need_size(snap_, "contacts/offset", offset_.size(), n + 1, "snapshots + 1");
  if (offset_[0] != 0) bad(snap_, "contacts/offset", "must start at 0");
  for (std::size_t k = 0; k < n; ++k)
    if (offset_[k + 1] < offset_[k])
      bad(snap_, "contacts/offset", "decreases at row " + std::to_string(k + 1));
  const hsize_t rows = hsize_t(offset_.back());
  for (const char* c : {"contacts/si", "contacts/sj", "contacts/bi", "contacts/bj", "contacts/point",
                        "contacts/force", "contacts/shift"})
    need_size(snap_, c, snap_.shape(c).at(0), rows, "contacts/offset[-1]");
  if (n > 0) {
    const std::vector<hsize_t> xs = snap_.shape("x");
    if (xs.size() != 3 || xs[0] != n || xs[2] != 3)
      bad(snap_, "x", "expected shape (" + std::to_string(n) + ",N,3)");
    n_bodies_ = xs[1];
    for (const char* c : {"v", "w"})
      if (snap_.shape(c) != xs) bad(snap_, c, "shape differs from snapshots/x");
    const std::vector<hsize_t> qs = snap_.shape("q");
    if (qs.size() != 3 || qs[0] != n || qs[1] != n_bodies_ || qs[2] != 4)
      bad(snap_, "q", "expected shape (" + std::to_string(n) + "," + std::to_string(n_bodies_) + ",4)");
  }
  if (root_.exists("initial/bodies/x")) {
    const std::size_t nb = root_.shape("initial/bodies/x").at(0);
    if (n > 0 && nb != n_bodies_)
      bad(snap_, "x", "has " + std::to_string(n_bodies_) + " bodies, /initial has " + std::to_string(nb));
    n_bodies_ = nb;
    n_spheres_ = root_.shape("initial/spheres/r").at(0);
  }
}

Snapshot SnapshotReader::read(std::size_t k) const {
  Snapshot s = read_bodies(k);
  s.contacts = read_contacts(k);
  return s;
}

Snapshot SnapshotReader::read_bodies(std::size_t k) const {
  if (k >= size())
    bad(snap_, "time",
        "snapshot " + std::to_string(k) + " out of range (" + std::to_string(size()) + " snapshots)");
  Snapshot s;
  s.time = time_[k];
  s.step = step_[k];
  s.x = positions(k);
  s.v = snap_.read_frame_vec3("v", k);
  s.w = snap_.read_frame_vec3("w", k);
  const std::string at = " (snapshot " + std::to_string(k) + ")";
  need_finite(snap_, "v", s.v, at);
  need_finite(snap_, "w", s.w, at);
  s.q = orientations(k);
  return s;
}

std::vector<Vec3> SnapshotReader::positions(std::size_t k) const {
  if (k >= size()) bad(snap_, "x", "snapshot " + std::to_string(k) + " out of range");
  std::vector<Vec3> x = snap_.read_frame_vec3("x", k);
  need_finite(snap_, "x", x, " (snapshot " + std::to_string(k) + ")");
  return x;
}

std::vector<Quat> SnapshotReader::orientations(std::size_t k) const {
  if (k >= size()) bad(snap_, "q", "snapshot " + std::to_string(k) + " out of range");
  std::vector<Quat> q = snap_.read_frame_quat("q", k);
  for (std::size_t i = 0; i < q.size(); ++i)
    if (!q[i].coeffs().allFinite() || std::abs(q[i].norm() - 1) > 1e-6)
      bad(snap_, "q",
          "not a finite unit quaternion in row " + std::to_string(i) + " (snapshot " + std::to_string(k) +
              ")");
  return q;
}

std::vector<Contact> SnapshotReader::read_contacts(std::size_t k) const {
  if (k >= size())
    bad(snap_, "contacts",
        "snapshot " + std::to_string(k) + " out of range (" + std::to_string(size()) + " snapshots)");
  const hsize_t start = hsize_t(offset_[k]), count = hsize_t(offset_[k + 1] - offset_[k]);
  const std::vector<int32_t> si = snap_.read_i32("contacts/si", start, count);
  const std::vector<int32_t> sj = snap_.read_i32("contacts/sj", start, count);
  const std::vector<int32_t> bi = snap_.read_i32("contacts/bi", start, count);
  const std::vector<int32_t> bj = snap_.read_i32("contacts/bj", start, count);
  const std::vector<Vec3> point = snap_.read_vec3("contacts/point", start, count);
  const std::vector<Vec3> force = snap_.read_vec3("contacts/force", start, count);
  const std::vector<Vec3> shift = snap_.read_vec3("contacts/shift", start, count);
  if (n_spheres_ > 0) {
    need_index(snap_, "contacts/si", si, n_spheres_, "spheres");
    need_index(snap_, "contacts/sj", sj, n_spheres_, "spheres");
  }
  need_index(snap_, "contacts/bi", bi, n_bodies_, "bodies");
  need_index(snap_, "contacts/bj", bj, n_bodies_, "bodies");
  const std::string at = " (snapshot " + std::to_string(k) + ")";
  need_finite(snap_, "contacts/point", point, at);
  need_finite(snap_, "contacts/force", force, at);
  need_finite(snap_, "contacts/shift", shift, at);
  std::vector<Contact> c(count);
  for (std::size_t i = 0; i < count; ++i)
    c[i] = Contact{si[i], sj[i], bi[i], bj[i], point[i], force[i], shift[i]};
  return c;
}

void Series::append(const Series& o) {
  auto cat = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
  cat(time, o.time);
  cat(kinetic_energy, o.kinetic_energy);
  cat(mean_overlap, o.mean_overlap);
  cat(contacts, o.contacts);
  cat(wall_force_lower, o.wall_force_lower);
  cat(wall_force_upper, o.wall_force_upper);
}

State SnapshotReader::initial() const { return read_state(root_.open_group("initial")); }

Series SnapshotReader::series() const {
  Series s;
  if (!root_.exists("series/time")) return s;
  const h5::Group g = root_.open_group("series");
  s.time = g.read_f64("time");
  const std::size_t n = s.time.size();
  using G = h5::Group;
  s.kinetic_energy = read_rows(g, "kinetic_energy", &G::read_f64, n, "series/time");
  s.contacts = read_rows(g, "contacts", &G::read_i64, n, "series/time");
  s.mean_overlap = read_rows(g, "mean_overlap", &G::read_f64, n, "series/time");
  s.wall_force_lower = read_rows(g, "wall_force_lower", &G::read_vec3, n, "series/time");
  s.wall_force_upper = read_rows(g, "wall_force_upper", &G::read_vec3, n, "series/time");
  return s;
}

State snapshot_state(const State& initial, const Snapshot& snap) {
  State s = initial;
  if (snap.x.size() != s.num_bodies())
    throw Error("snapshot has " + std::to_string(snap.x.size()) + " bodies, /initial has " +
                std::to_string(s.num_bodies()));
  s.bodies.x = snap.x;
  s.bodies.v = snap.v;
  s.bodies.w = snap.w;
  s.bodies.q = snap.q;
  s.time = snap.time;
  s.step = snap.step;
  update_sphere_positions(s);
  return s;
}

}  // namespace lsc
