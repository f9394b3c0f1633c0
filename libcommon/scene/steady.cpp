#include "libcommon/scene/steady.hpp"

#include <algorithm>
#include <cmath>

namespace lsc {

void SteadyState::add(const std::string& name, const std::vector<Scalar>& t, const std::vector<Scalar>& x) {
  const int batch = x.size() >= 100 ? 5 : 1;
  const int64_t d = mser_truncation(x, batch);
  names.push_back(name);
  from.push_back(d < 0 ? kNaN : t[std::size_t(d)]);
  steady_from = 0;
  for (Scalar f : from)
    steady_from = std::isfinite(f) && std::isfinite(steady_from) ? std::max(steady_from, f) : kNaN;
}

std::vector<Scalar> wall_shear_force(const Series& se) {
  std::vector<Scalar> drag(se.size());
  for (std::size_t k = 0; k < se.size(); ++k)
    drag[k] = wall_shear_force(se.wall_force_lower[k], se.wall_force_upper[k]);
  return drag;
}

SteadyState steady_state_of(const Series& se) {
  SteadyState s;
  s.add("kinetic_energy", se.time, se.kinetic_energy);
  s.add("contacts", se.time, std::vector<Scalar>(se.contacts.begin(), se.contacts.end()));
  s.add("wall_shear_force", se.time, wall_shear_force(se));
  return s;
}

}  // namespace lsc
