#include "libcommon/io/lammps.hpp"

#include <fmt/format.h>

#include <cmath>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <vector>

namespace lsc {

namespace {

// Position wrapped into the box on periodic axes, with LAMMPS image flags.
Vec3 wrapped(const Vec3& x, const Domain& d, Eigen::Vector3i& image) {
  Vec3 w = x;
  image.setZero();
  for (int a = 0; a < 3; ++a) {
    if (!d.periodic[a]) continue;
    const Scalar len = d.hi[a] - d.lo[a];
    image[a] = static_cast<int>(std::floor((x[a] - d.lo[a]) / len));
    w[a] = x[a] - image[a] * len;
  }
  return w;
}

void box_lines(std::ostream& out, const State& s) {
  const char* ax[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    out << fmt::format("{:.17g} {:.17g} {}lo {}hi\n", s.domain.lo[a], s.domain.hi[a], ax[a], ax[a]);
}

Vec3 sphere_velocity(const State& s, std::size_t i) {
  const int32_t b = s.spheres.body[i];
  return s.bodies.v[b] + s.bodies.w[b].cross(s.spheres.x[i] - s.bodies.x[b]);
}

}  // namespace

void write_lammps_data(std::ostream& out, const State& s, const std::string& title, bool granular) {
  if (granular && s.num_spheres() != s.num_bodies())
    throw Error("the granular data layout holds spheres only; this state has rods (use the hybrid one)");
  out << "LAMMPS data file: " << title << "\n\n" << s.num_spheres() << " atoms\n2 atom types\n\n";
  box_lines(out, s);
  out << (granular ? "\nAtoms # granular\n\n" : "\nAtoms # hybrid\n\n");
  for (std::size_t i = 0; i < s.num_spheres(); ++i) {
    const int32_t b = s.spheres.body[i];
    const bool wall = s.bodies.kinematic[b];
    Eigen::Vector3i im;
    const Vec3 x = wrapped(s.spheres.x[i], s.domain, im);
    if (granular) {
      out << fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {}\n", i + 1,
                         wall ? kWallType : kParticleType, 2 * s.spheres.r[i], s.material.density, x[0], x[1],
                         x[2], im[0], im[1], im[2]);
      continue;
    }
    out << fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {} {} {}\n", i + 1,
                       wall ? kWallType : kParticleType, x[0], x[1], x[2], 2 * s.spheres.r[i],
                       s.material.density, s.bodies.count[b] > 1 ? b + 1 : 0, im[0], im[1], im[2]);
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < s.num_spheres(); ++i) {
    const Vec3 v = sphere_velocity(s, i), w = s.bodies.w[s.spheres.body[i]];
    out << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, v[0], v[1], v[2], w[0],
                       w[1], w[2]);
  }
}

namespace {

struct Atom {
  int type = 0;
  int64_t mol = 0;
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  Scalar diameter = 0, density = 0;
};

struct DataFile {
  int64_t natoms = -1;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  std::map<int64_t, Atom> atoms;  // by ID, in ID order
};

std::vector<double> numbers(const std::string& line, const std::string& where) {
  std::istringstream ls(line.substr(0, line.find('#')));
  std::vector<double> v;
  std::string tok;
  while (ls >> tok) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size()) throw Error(where + ": '" + tok + "' is not a number");
    if (!std::isfinite(x)) throw Error(where + ": non-finite value " + tok);
    v.push_back(x);
  }
  return v;
}

int64_t as_id(double x, const std::string& where) {
  if (x != std::floor(x) || std::abs(x) > 9e15)
    throw Error(where + ": " + fmt::format("{}", x) + " is not an integer");
  return static_cast<int64_t>(x);
}

// The Atoms section: `hybrid` is this module's layout, else sphere/granular.
void read_atoms(std::istream& in, const std::string& origin, int& lineno, bool hybrid, const Vec3& len,
                DataFile& f) {
  std::string line;
  while (static_cast<int64_t>(f.atoms.size()) < f.natoms && std::getline(in, line)) {
    ++lineno;
    const std::string where = origin + ": line " + std::to_string(lineno);
    const std::vector<double> n = numbers(line, where);
    if (n.empty()) continue;
    if (n.size() != (hybrid ? 8u : 7u) && n.size() != (hybrid ? 11u : 10u))
      throw Error(where + ": expected " +
                  (hybrid ? "id type x y z diameter density molecule [ix iy iz]"
                          : "id type diameter density x y z [ix iy iz]"));
    Atom a;
    const int64_t id = as_id(n[0], where);
    a.type = static_cast<int>(as_id(n[1], where));
    a.x = hybrid ? Vec3(n[2], n[3], n[4]) : Vec3(n[4], n[5], n[6]);
    a.diameter = hybrid ? n[5] : n[2];
    a.density = hybrid ? n[6] : n[3];
    a.mol = hybrid ? as_id(n[7], where) : 0;
    const std::size_t img = hybrid ? 8 : 7;
    if (n.size() > img)
      for (int k = 0; k < 3; ++k) a.x[k] += as_id(n[img + k], where) * len[k];
    if (!(a.diameter > 0)) throw Error(where + ": diameter must be > 0");
    if (!f.atoms.emplace(id, a).second)
      throw Error(where + ": atom " + std::to_string(id) + " appears twice");
  }
  if (static_cast<int64_t>(f.atoms.size()) < f.natoms)
    throw Error(origin + ": the Atoms section ends after " + std::to_string(f.atoms.size()) + " of " +
                std::to_string(f.natoms) + " atoms");
}

void read_velocities(std::istream& in, const std::string& origin, int& lineno, DataFile& f) {
  std::string line;
  std::map<int64_t, bool> seen;
  int64_t k = 0;
  for (; k < f.natoms && std::getline(in, line);) {
    ++lineno;
    const std::string where = origin + ": line " + std::to_string(lineno);
    const std::vector<double> n = numbers(line, where);
    if (n.empty()) continue;
    if (n.size() != 7 && n.size() != 4) throw Error(where + ": expected id vx vy vz [wx wy wz]");
    const int64_t id = as_id(n[0], where);
    const auto it = f.atoms.find(id);
    if (it == f.atoms.end()) throw Error(where + ": velocity of an unknown atom");
    if (seen[id]) throw Error(where + ": velocity of atom " + std::to_string(id) + " appears twice");
    seen[id] = true;
    it->second.v = Vec3(n[1], n[2], n[3]);
    if (n.size() == 7) it->second.w = Vec3(n[4], n[5], n[6]);
    ++k;
  }
  if (k < f.natoms)
    throw Error(origin + ": the Velocities section ends after " + std::to_string(k) + " of " +
                std::to_string(f.natoms) + " atoms");
}

DataFile parse_data(std::istream& in, const std::string& origin) {
  DataFile f;
  std::string line;
  int lineno = 0;
  std::getline(in, line);  // title
  ++lineno;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = origin + ": line " + std::to_string(lineno);
    const std::string body = line.substr(0, line.find('#'));
    std::istringstream ls(body);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    const std::string style = line.find('#') == std::string::npos ? "" : line.substr(line.find('#') + 1);
    if (tok[0] == "Atoms") {
      if (f.natoms < 0) throw Error(where + ": Atoms before the atom count");
      read_atoms(in, origin, lineno, style.find("hybrid") != std::string::npos, f.hi - f.lo, f);
    } else if (tok[0] == "Velocities") {
      read_velocities(in, origin, lineno, f);
    } else if (tok.size() == 2 && tok[1] == "atoms") {
      f.natoms = as_id(numbers(tok[0], where)[0], where);
    } else if (tok.size() == 4 && tok[2].size() == 3 && tok[2].substr(1) == "lo") {
      const int a = tok[2][0] - 'x';
      if (a < 0 || a > 2) throw Error(where + ": unknown box line");
      const std::vector<double> n = numbers(tok[0] + " " + tok[1], where);
      f.lo[a] = n[0];
      f.hi[a] = n[1];
    } else if (tok.size() == 6 && tok[3] == "xy") {
      throw Error(where + ": a triclinic box is not supported");
    } else if (tok[0] == "Bonds" || tok[0] == "Angles" || tok[0] == "Dihedrals" || tok[0] == "Impropers") {
      throw Error(where + ": section " + tok[0] + " is not supported (spheres and rigid molecules only)");
    }  // other sections (Masses: the mass comes from diameter and density) are skipped
  }
  if (f.natoms < 0) throw Error(origin + ": not a LAMMPS data file (no atom count)");
  if (!(f.hi.array() > f.lo.array()).all()) throw Error(origin + ": missing or empty box (xlo xhi ...)");
  return f;
}

// The body frame of a rod: its axis (first to last sphere) on body z, as
// the engine's rods have it (body_axis). Spheres off that line are refused.
Quat rod_frame(const std::vector<const Atom*>& parts, const std::string& origin, int64_t mol) {
  if (parts.size() < 2) return Quat::Identity();
  const Vec3 a = parts.front()->x, axis = parts.back()->x - a;
  const Scalar len = axis.norm();
  for (const Atom* p : parts)
    if ((p->x - a).cross(axis).norm() > 1e-6 * len * len)
      throw Error(origin + ": molecule " + std::to_string(mol) +
                  " is not a rod (its spheres are not on a line); only spheres and rods are supported");
  return Quat::FromTwoVectors(Vec3::UnitZ(), axis / len);
}

}  // namespace

State read_lammps_data(std::istream& in, const std::string& origin, const State& base) {
  const DataFile f = parse_data(in, origin);
  State s;
  s.material = base.material;
  s.wall_material = base.wall_material;
  s.gravity = base.gravity;
  s.domain.periodic = base.domain.periodic;
  s.domain.lo = f.lo;
  s.domain.hi = f.hi;
  std::map<int64_t, std::vector<const Atom*>> molecules;
  std::vector<std::pair<int64_t, const Atom*>> order;  // bodies in the order of their first atom
  for (const auto& [id, a] : f.atoms) {
    if (a.type != kWallType && std::abs(a.density / base.material.density - 1) > 1e-9)
      throw Error(origin + ": atom " + std::to_string(id) + " has density " + fmt::format("{:g}", a.density) +
                  ", the scene's material.density is " + fmt::format("{:g}", base.material.density) +
                  "; set it (--set material.density=...)");
    if (a.type == kWallType || a.mol == 0) {
      order.emplace_back(0, &a);
    } else {
      if (molecules[a.mol].empty()) order.emplace_back(a.mol, &a);
      molecules[a.mol].push_back(&a);
    }
  }
  for (const auto& [mol, a] : order) {
    if (a->type == kWallType) {
      add_wall_sphere(s, a->x, 0.5 * a->diameter, a->v);
      continue;
    }
    const std::vector<const Atom*> parts = mol == 0 ? std::vector<const Atom*>{a} : molecules[mol];
    Scalar mass = 0;
    Vec3 com = Vec3::Zero(), p = Vec3::Zero(), w = Vec3::Zero();
    for (const Atom* q : parts) {
      const Scalar m = std::pow(q->diameter, 3);
      mass += m;
      com += m * q->x;
      p += m * q->v;
      w += q->w / Scalar(parts.size());
    }
    com /= mass;
    const Quat q = rod_frame(parts, origin, mol);
    std::vector<Vec3> off;
    std::vector<Scalar> rad;
    for (const Atom* a2 : parts) {
      off.push_back(q.conjugate() * (a2->x - com));
      rad.push_back(0.5 * a2->diameter);
    }
    const int32_t b = add_body(s, com, q, off, rad, base.material.density);
    s.bodies.v[b] = p / mass;
    s.bodies.w[b] = w;
  }
  return s;
}

namespace {
void dump_header(std::ostream& out, const State& s, int64_t step, std::size_t n, const char* columns) {
  out << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n" << n << "\nITEM: BOX BOUNDS";
  for (int a = 0; a < 3; ++a) out << (s.domain.periodic[a] ? " pp" : " ff");
  out << "\n";
  for (int a = 0; a < 3; ++a) out << fmt::format("{:.17g} {:.17g}\n", s.domain.lo[a], s.domain.hi[a]);
  out << "ITEM: ATOMS " << columns << "\n";
}
}  // namespace

void write_lammps_dump_spheres(std::ostream& out, const State& s, int64_t step) {
  dump_header(out, s, step, s.num_spheres(), "id mol type x y z vx vy vz radius");
  for (std::size_t i = 0; i < s.num_spheres(); ++i) {
    const int32_t b = s.spheres.body[i];
    Eigen::Vector3i im;
    const Vec3 x = wrapped(s.spheres.x[i], s.domain, im), v = sphere_velocity(s, i);
    out << fmt::format("{} {} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", i + 1,
                       s.bodies.count[b] > 1 ? b + 1 : 0, s.bodies.kinematic[b] ? kWallType : kParticleType,
                       x[0], x[1], x[2], v[0], v[1], v[2], s.spheres.r[i]);
  }
}

void write_lammps_dump_particles(std::ostream& out, const State& s, int64_t step) {
  dump_header(out, s, step, s.num_bodies(),
              "id type x y z vx vy vz quatw quati quatj quatk shapex shapey shapez");
  for (std::size_t b = 0; b < s.num_bodies(); ++b) {
    const int32_t first = s.bodies.first[b], n = s.bodies.count[b];
    // Shape as full lengths (LAMMPS's convention for shapex/y/z, which OVITO
    // halves on reading): the diameter across, the tip-to-tip length along.
    const Scalar r = s.spheres.r[first];
    Scalar half = r;
    for (int32_t i = first; i < first + n; ++i)
      half = std::max(half, s.spheres.offset[i].norm() + s.spheres.r[i]);
    Eigen::Vector3i im;
    const Vec3 x = wrapped(s.bodies.x[b], s.domain, im), v = s.bodies.v[b];
    const Quat& q = s.bodies.q[b];
    out << fmt::format(
        "{} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n",
        b + 1, s.bodies.kinematic[b] ? kWallType : kParticleType, x[0], x[1], x[2], v[0], v[1], v[2], q.w(),
        q.x(), q.y(), q.z(), 2 * r, 2 * r, 2 * half);
  }
}

}  // namespace lsc
