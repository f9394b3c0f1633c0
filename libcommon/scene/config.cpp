#include "libcommon/scene/config.hpp"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <variant>
#include <vector>

#include "libcommon/base/cli.hpp"

namespace lsc {

namespace {

// One TOML key bound to a field: the single table of what a scene can set.
// The averaging window: [begin, end] or "run" (SceneConfig::window_from_run).
struct WindowTarget {
  Scalar *begin, *end;
  bool* from_run;
};
// A key of [wall_material]: in the map where given, the particles' value where not.
struct WallKey {
  std::map<std::string, Scalar>* map;
  const char* key;
};
using Target = std::variant<Scalar*, int*, int64_t*, std::string*, std::vector<Scalar*>, WindowTarget,
                            ContactLaw*, WallKey>;
// `fixed_by`: the stage whose output fixes the setting for the stages
// after it (refuse_fixed); kNeverFixed for one that no output depends on.
constexpr int kNeverFixed = 99;
struct Field {
  const char* section;
  const char* key;
  Target target;
  int fixed_by;                                  // a Stage, or kNeverFixed
  std::optional<ContactLaw> law = std::nullopt;  // a parameter of this contact law only
};
// (The column's values in the table below.)
constexpr int G = int(Stage::generate), F = int(Stage::fill), S = int(Stage::shear),
              C = int(Stage::coarsegrain), P = int(Stage::profiles);

// The material sections' rows, from material_keys(): one name per parameter.
void add_material_fields(std::vector<Field>& out, SceneConfig& c) {
  out.push_back({"material", "law", &c.material.law, S});
  for (const MaterialKey& k : material_keys())
    out.push_back({"material", k.name, &(c.material.*k.member), S, k.law});
  for (const MaterialKey& k : material_keys())
    if (k.wall) out.push_back({"wall_material", k.name, WallKey{&c.wall_material, k.name}, S, k.law});
}

std::vector<Field> fields(SceneConfig& c) {
  std::vector<Field> out = {
      {"cell", "wall_diameter", &c.wall_diameter, F},
      {"cell", "size", std::vector<Scalar*>{&c.size[0], &c.size[1], &c.size[2]}, F},
      {"cell", "shear_speed", &c.shear_speed, S},
      {"cell", "wall_lattice", &c.wall_lattice, F},
      {"cell", "split_row_density", &c.split_row_density, F},
      {"particles", "count", &c.count, G},
      {"particles", "mean_diameter", &c.mean_diameter, G},
      {"particles", "spread", &c.spread, G},
      {"particles", "shape", &c.shape, G},
      {"particles", "aspect_ratio", &c.aspect_ratio, G},
      {"particles", "seed", &c.seed, G},
  };
  add_material_fields(out, c);
  const std::vector<Field> rest = {
      {"run", "gravity", &c.gravity, S},
      {"run", "dt", &c.dt, S},
      {"run", "reference_speed", &c.step_rule.reference_speed, S},
      {"run", "steps_per_contact", &c.step_rule.steps_per_contact, S},
      {"run", "damping_velocity", &c.damping_velocity, S},
      {"run", "precision", &c.precision, S},
      {"run", "skin", &c.skin, S},
      {"run", "threads", &c.threads, kNeverFixed},
      {"run", "thermo_interval", &c.thermo_interval, S},
      {"run", "max_overlap", &c.max_overlap, S},
      {"fill", "max_time", &c.fill_max_time, F},
      {"fill", "min_time", &c.fill_min_time, F},
      {"fill", "kinetic_tolerance", &c.fill_kinetic_tolerance, F},
      {"fill", "check_interval", &c.fill_check_interval, F},
      {"shear", "end_time", &c.end_time, S},
      {"shear", "output_interval", &c.output_interval, S},
      {"shear", "series_interval", &c.series_interval, S},
      {"shear", "checkpoint_interval", &c.checkpoint_interval, S},
      {"shear", "stop_steady_strain", &c.stop_steady_strain, S},
      {"shear", "min_strain_before_window", &c.min_strain_before_window, S},
      {"coarsegrain", "cell_size", &c.cg_cell_size, C},
      {"coarsegrain", "method", &c.cg_method, C},
      {"coarsegrain", "kernel_radius", &c.cg_kernel_radius, C},
      {"coarsegrain", "branch", &c.cg_branch, C},
      {"coarsegrain", "window", WindowTarget{&c.window_begin, &c.window_end, &c.window_from_run}, P},
      {"profiles", "position_a", &c.position_a, P},
      {"profiles", "position_b", &c.position_b, P},
      {"profiles", "column_width", &c.column_width, P},
      {"profiles", "wide_b", std::vector<Scalar*>{&c.wide_b_inner, &c.wide_b_outer}, P},
  };
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

Scalar number(const toml::node& n, const std::string& where) {
  if (auto v = n.value<double>()) return *v;
  throw UsageError(where + " must be a number");
}
int64_t integer(const toml::node& n, const std::string& where) {
  if (n.is_integer()) return *n.value<int64_t>();
  throw UsageError(where + " must be an integer");
}

// An integer that fits an int (a count, an aspect ratio), not wrapped around.
int small_integer(const toml::node& n, const std::string& where) {
  const int64_t v = integer(n, where);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    throw UsageError(where + " = " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

}  // namespace

namespace {
// drop_other_law: the keys of another contact law than the scene's are
// dropped (a --set of material.law), not refused.
SceneConfig parse_unchecked(const std::string& text, const std::string& origin, bool drop_other_law = false) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << origin << ":" << e.source().begin.line << ": " << e.description();
    throw UsageError(msg.str());
  }
  SceneConfig c;
  auto fs = fields(c);
  // The contact law first: it decides which material keys apply.
  if (const auto law = root["material"]["law"]; law) {
    if (!law.is_string()) throw UsageError(origin + ": material.law must be a string");
    c.material.law = parse_law(*law.value<std::string>(), origin + ": material.law");
  }
  for (const auto& [section, node] : root) {
    const toml::table* t = node.as_table();
    if (!t) throw UsageError(origin + ": [" + std::string(section.str()) + "] must be a table");
    for (const auto& [key, value] : *t) {
      const std::string where = origin + ": " + std::string(section.str()) + "." + std::string(key.str());
      Field* f = nullptr;
      for (Field& cand : fs)
        if (section.str() == cand.section && key.str() == cand.key) f = &cand;
      if (!f) throw UsageError(where + " is not a known setting");
      if (f->law && *f->law != c.material.law) {
        if (drop_other_law) continue;
        throw UsageError(fmt::format("{}: a parameter of material.law = \"{}\", not of this scene's \"{}\"",
                                     where, law_name(*f->law), law_name(c.material.law)));
      }
      const toml::node& v = value;  // (clang < 16 cannot capture a structured binding)
      std::visit(
          [&](auto&& p) {
            using T = std::decay_t<decltype(p)>;
            if constexpr (std::is_same_v<T, Scalar*>)
              *p = number(v, where);
            else if constexpr (std::is_same_v<T, int*>)
              *p = small_integer(v, where);
            else if constexpr (std::is_same_v<T, int64_t*>)
              *p = integer(v, where);
            else if constexpr (std::is_same_v<T, std::string*>) {
              if (!v.is_string()) throw UsageError(where + " must be a string");
              *p = *v.value<std::string>();
            } else if constexpr (std::is_same_v<T, ContactLaw*>) {
              // (read above)
            } else if constexpr (std::is_same_v<T, WallKey>) {
              (*p.map)[p.key] = number(v, where);
            } else if constexpr (std::is_same_v<T, WindowTarget>) {
              const toml::array* a = v.as_array();
              *p.from_run = v.is_string() && *v.value<std::string>() == "run";
              if (!*p.from_run && !(a && a->size() == 2))
                throw UsageError(where + " must be [begin, end] (two numbers, s) or \"run\"");
              if (a) *p.begin = number((*a)[0], where), *p.end = number((*a)[1], where);
            } else {
              const toml::array* a = v.as_array();
              if (!a || a->size() != p.size())
                throw UsageError(where + " must be an array of " + std::to_string(p.size()) + " numbers");
              for (std::size_t k = 0; k < p.size(); ++k) *p[k] = number((*a)[k], where);
            }
          },
          f->target);
    }
  }
  return c;
}
}  // namespace

SceneConfig parse_config(const std::string& text, const std::string& origin) {
  const SceneConfig c = parse_unchecked(text, origin);
  // The step bound where a stage integrates, and the relations between
  // settings once the overrides are in (SceneFlags::resolve, validate).
  c.validate(false, false);
  return c;
}

SceneConfig parse_stored_config(const std::string& text, const std::string& origin) {
  SceneConfig c = parse_config(text, origin);
  const toml::table root = toml::parse(text, origin);
  // Keys a file made before them lacks: what those files ran with.
  if (!root["run"]["precision"]) c.precision = "double";  // before ece907c
  if (!root["cell"]["wall_lattice"]) c.wall_lattice = "square";
  if (!root["cell"]["split_row_density"]) c.split_row_density = 1;
  if (!root["run"]["max_overlap"]) c.max_overlap = 0.5;
  return c;
}

SceneConfig load_config(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw UsageError(path + ": not a scene file (" +
                     (std::filesystem::exists(path) ? "a folder or special file" : "no such file") + ")");
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot open the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

namespace {
// A [wall_material] key the scene does not give (the particles' value) is
// added to `text`, with the particles' value, for set_value to replace.
void add_wall_key(SceneConfig& c, const std::string& dotted, std::string& text) {
  for (const Field& f : fields(c)) {
    const auto* wall = std::get_if<WallKey>(&f.target);
    if (!wall || wall->map->count(wall->key) || dotted != std::string(f.section) + "." + f.key) continue;
    if (f.law && *f.law != c.material.law) return;  // refused below
    std::ostringstream line;
    line.precision(17);
    line << f.key << " = " << toml::value<double>(c.walls().*material_key(f.key).member) << "\n";
    const auto sec = text.find("[wall_material]\n");
    if (sec == std::string::npos)
      text += "\n[wall_material]\n" + line.str();
    else
      text.insert(sec + std::string("[wall_material]\n").size(), line.str());
  }
}
}  // namespace

void set_value(SceneConfig& c, const std::string& dotted, const std::string& value) {
  const auto dot = dotted.find('.');
  if (dot == std::string::npos) throw UsageError("--set " + dotted + ": expected section.key=value");
  // Re-parse the whole scene with the one value replaced.
  std::string text = c.to_toml();
  const std::string section = "[" + dotted.substr(0, dot) + "]\n", key = dotted.substr(dot + 1) + " = ";
  add_wall_key(c, dotted, text);
  const auto sec = text.find(section);
  const auto next = sec == std::string::npos ? sec : text.find("\n[", sec + 1);  // the section's end
  auto at = sec == std::string::npos ? sec : text.find("\n" + key, sec);
  if (at != std::string::npos && next != std::string::npos && at > next) at = std::string::npos;
  if (at == std::string::npos) {
    for (const Field& f : fields(c))
      if (f.law && dotted == std::string(f.section) + "." + f.key)
        throw UsageError(
            fmt::format("--set {}: a parameter of material.law = \"{}\", not of this scene's "
                        "\"{}\" (set material.law first)",
                        dotted, law_name(*f.law), law_name(c.material.law)));
    throw UsageError("--set " + dotted + ": not a known setting");
  }
  const auto eol = text.find('\n', at + 1);
  // A string setting given as a bare word (--set coarsegrain.method=lucy) is quoted.
  const std::string current = text.substr(at + 1 + key.size(), eol - at - 1 - key.size());
  const bool window = dotted == "coarsegrain.window";  // [begin, end] or "run"
  const bool string_setting = !window && (current.front() == '"' || current.front() == '\'');
  const bool bare = !value.empty() && value.front() != '"' && value.front() != '\'';
  const bool quote = bare && (string_setting || (window && value == "run"));
  text.replace(at + 1, eol - at - 1, key + (quote ? "\"" + value + "\"" : value));
  try {
    (void)toml::parse(text);
  } catch (const toml::parse_error& e) {  // the new value is the only text that can be wrong
    const std::string kind = string_setting           ? "a string"
                             : window                 ? "[begin, end] or \"run\""
                             : current.front() == '[' ? "an array of numbers, e.g. [1, 2]"
                             : current.front() == 't' || current.front() == 'f'   ? "true or false"
                             : current.find_first_of(".eEn") != std::string::npos ? "a number"
                                                                                  : "an integer";
    throw UsageError(fmt::format("--set {}={}: {}; {} takes {} (now {})", dotted, value, e.description(),
                                 dotted, kind, current));
  }
  SceneConfig changed = parse_unchecked(text, "--set " + dotted, dotted == "material.law");
  changed.validate(false, false);  // bound and relations once all overrides are in (SceneFlags::resolve)
  c = std::move(changed);          // a refused value leaves c as it was
}

namespace {
bool starts_with_any(const std::string& key, const std::vector<std::string>& prefixes) {
  for (const std::string& p : prefixes)
    if (key.compare(0, p.size(), p) == 0) return true;
  return false;
}

// "section.key" -> "value" lines of to_toml, in order.
std::vector<std::pair<std::string, std::string>> settings(const SceneConfig& c) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(c.to_toml());
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.front() == '[') section = line.substr(1, line.size() - 2);
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    std::string key = section;
    key.append(1, '.').append(line, 0, eq);
    out.emplace_back(std::move(key), line.substr(eq + 3));
  }
  return out;
}

// settings() of what runs: a [wall_material] key equal to the particles'
// value is left out (the walls are the particles' there), so that spelling
// it out makes no difference and no stamp. (Only here: a stage taking the
// scene's settings keeps it, so that a later --mu leaves the walls' value.)
std::vector<std::pair<std::string, std::string>> physical_settings(const SceneConfig& c) {
  SceneConfig same = c;
  std::erase_if(same.wall_material,
                [&](const auto& kv) { return c.material.*material_key(kv.first).member == kv.second; });
  return settings(same);
}
}  // namespace

std::vector<std::string> config_differences(const SceneConfig& a, const SceneConfig& b) {
  const auto sa = physical_settings(a), sb = physical_settings(b);
  // By key: the scenes of two contact laws have different material keys.
  auto value_in = [](const auto& list, const std::string& key) -> std::string {
    for (const auto& [k, v] : list)
      if (k == key) return v;
    return "(none)";
  };
  std::vector<std::string> out;
  for (const auto& [key, va] : sa)
    if (const std::string vb = value_in(sb, key); va != vb) out.push_back(key + " = " + va + " -> " + vb);
  for (const auto& [key, vb] : sb)
    if (value_in(sa, key) == "(none)") out.push_back(key + " = (none) -> " + vb);
  return out;
}

void refuse_changes(const SceneConfig& stored, const SceneConfig& requested,
                    const std::vector<std::string>& fixed, const std::string& source,
                    const std::string& advice, const std::vector<std::string>& except) {
  std::string list;
  for (const std::string& d : config_differences(stored, requested))
    if (starts_with_any(d, fixed) && !starts_with_any(d, except)) list += (list.empty() ? "" : ", ") + d;
  if (!list.empty()) throw UsageError(list + ": fixed by " + source + "; " + advice);
}

void refuse_fixed(const SceneConfig& stored, const SceneConfig& requested, Stage s, const std::string& source,
                  const std::string& advice) {
  SceneConfig copy = stored;
  std::vector<std::string> fixed;  // "section.key = ", the start of that key's difference lines
  for (const Field& f : fields(copy))
    if (f.fixed_by < int(s)) fixed.push_back(std::string(f.section) + "." + f.key + " = ");
  refuse_changes(stored, requested, fixed, source, advice);
}

std::vector<std::string> stage_settings(Stage s) {
  switch (s) {
    case Stage::generate:
      return {""};
    case Stage::fill:
      return {"cell.", "material.", "wall_material.", "run.", "fill."};
    case Stage::shear:
      return {"cell.shear_speed", "material.",    "wall_material.", "run.",
              "shear.",           "coarsegrain.", "profiles."};
    case Stage::coarsegrain:
      return {"coarsegrain."};
    case Stage::profiles:
      return {"profiles."};
  }
  return {};
}

SceneConfig take_stage_settings(Stage s, const SceneConfig& stored, const SceneConfig& scene) {
  SceneConfig c = stored;
  const std::vector<std::string> takes = stage_settings(s);
  // The scene's [wall_material] whole: a key it leaves out is the particles'.
  if (starts_with_any("wall_material.", takes)) c.wall_material.clear();
  for (const auto& [key, value] : settings(scene))
    if (starts_with_any(key, takes)) set_value(c, key, value);
  return c;
}

std::string stage_stamp(Stage s, const SceneConfig& c) {
  std::vector<std::string> keys =
      s == Stage::generate ? std::vector<std::string>{"particles."} : stage_settings(s);
  if (s == Stage::shear && c.stop_steady_strain <= 0)
    keys.erase(std::remove_if(keys.begin(), keys.end(),
                              [](const std::string& k) { return k == "coarsegrain." || k == "profiles."; }),
               keys.end());
  std::string out;
  for (const auto& [key, value] : physical_settings(c))
    if (starts_with_any(key, keys) && key != "run.threads") out += key + " = " + value + "\n";
  return out;
}

std::string SceneConfig::to_toml() const {
  SceneConfig copy = *this;
  std::ostringstream out;
  out.precision(17);
  std::string section;
  for (const Field& f : fields(copy)) {
    if (f.law && *f.law != material.law) continue;
    const auto* wall = std::get_if<WallKey>(&f.target);
    if (wall && !wall->map->count(wall->key)) continue;  // the particles' value
    if (section != f.section) {
      section = f.section;
      out << (out.tellp() > 0 ? "\n" : "") << "[" << section << "]\n";
    }
    out << f.key << " = ";
    std::visit(
        [&](auto&& p) {
          using T = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<T, Scalar*>)
            out << toml::value<double>(*p);
          else if constexpr (std::is_same_v<T, std::vector<Scalar*>>) {
            out << "[";
            for (std::size_t k = 0; k < p.size(); ++k) out << (k ? ", " : "") << toml::value<double>(*p[k]);
            out << "]";
          } else if constexpr (std::is_same_v<T, std::string*>)
            out << toml::value<std::string>(*p);
          else if constexpr (std::is_same_v<T, ContactLaw*>)
            out << toml::value<std::string>(law_name(*p));
          else if constexpr (std::is_same_v<T, WallKey>)
            out << toml::value<double>(p.map->at(p.key));
          else if constexpr (std::is_same_v<T, WindowTarget>) {
            if (*p.from_run)
              out << "\"run\"";
            else
              out << "[" << toml::value<double>(*p.begin) << ", " << toml::value<double>(*p.end) << "]";
          } else
            out << *p;
        },
        f.target);
    out << "\n";
  }
  return out.str();
}

Scalar min_sphere_radius(const SceneConfig& c) { return step_radii(c).smallest; }

StepRadii step_radii(const SceneConfig& c) {
  const Scalar r_min = c.particle().smallest_radius(c.mean_diameter * (1 - c.spread));
  return {r_min, r_min * (1 + c.spread) / (1 - c.spread), c.wall_diameter / 2};
}

SceneStepBound scene_step_bound(const SceneConfig& c, const StepRadii& r) {
  const Scalar r_min = r.smallest, r_max = r.largest, r_wall = r.wall;
  auto mass = [&](Scalar r) { return sphere_mass(c.material.density, r); };
  SceneStepBound worst{{std::numeric_limits<Scalar>::infinity(), 0, 0, false}, "", c.max_overlap};
  // (j of material mj: the particles', or the walls' own.)
  auto check = [&](const std::string& name, Scalar ri, Scalar rj, Scalar m_star, const Material& mj) {
    const StepBound b =
        step_bound(c.material, mj, m_star, ri * rj / (ri + rj), c.max_overlap * std::min(ri, rj));
    if (b.dt < worst.bound.dt) worst = {b, name, c.max_overlap};
  };
  check("smallest particle pair", r_min, r_min, mass(r_min) / 2, c.material);
  check("largest particle pair", r_max, r_max, mass(r_max) / 2, c.material);
  check("smallest particle on a wall sphere", r_min, r_wall, mass(r_min), c.walls());  // walls: infinite mass
  return worst;
}

std::string SceneStepBound::describe() const {
  return fmt::format("{:.4g} s ({} at {:g} % overlap, run.max_overlap: {})", bound.dt, pair,
                     max_overlap * 100,
                     bound.damping_limited ? "the damping rate, 1/gamma" : "the contact frequency, 1/omega");
}

Material SceneConfig::walls() const {
  Material w = material;
  for (const auto& [key, value] : wall_material) w.*material_key(key).member = value;
  return w;
}

namespace {
void validate_material(const Material& m, const std::string& section) {
  if (m.law == ContactLaw::hertz_mindlin) {
    require_positive(section + ".youngs", m.youngs);
    require_poisson(section + ".poisson", m.poisson);
    require_nonnegative(section + ".damping", m.damping);
  } else {
    require_positive(section + ".stiffness", m.stiffness);
    require(std::isfinite(m.restitution) && m.restitution > 0 && m.restitution <= 1, section + ".restitution",
            "must lie in (0, 1]", m.restitution);
  }
  require_positive(section + ".density", m.density);
  require_nonnegative(section + ".friction (mu)", m.friction);
}
}  // namespace

void SceneConfig::validate(bool step_bound, bool relations) const {
  require_positive("cell.wall_diameter", wall_diameter);
  if (wall_lattice != "square" && wall_lattice != "triangular")
    throw UsageError("cell.wall_lattice = \"" + wall_lattice + "\": must be \"square\" or \"triangular\"");
  require(split_row_density >= 1 && split_row_density <= 8, "cell.split_row_density", "must lie in [1, 8]",
          split_row_density);
  for (int a = 0; a < 3; ++a) require_positive("cell.size", size[a]);
  require_nonnegative("cell.shear_speed", shear_speed);
  require(count > 0, "particles.count", "must be > 0", count);
  require_positive("particles.mean_diameter", mean_diameter);
  require(std::isfinite(spread) && spread >= 0 && spread < 1, "particles.spread", "must lie in [0, 1)",
          spread);
  require(aspect_ratio >= 1 && aspect_ratio <= 50, "particles.aspect_ratio (AR)",
          "must be an integer in [1, 50]", aspect_ratio);
  (void)particle();  // a known shape and parameter
  validate_material(material, "material");
  validate_material(walls(), "wall_material");
  require_nonnegative("run.gravity", gravity);
  require_nonnegative("run.dt", dt);
  require_positive("run.reference_speed", step_rule.reference_speed);
  require(std::isfinite(step_rule.steps_per_contact) &&
              (step_rule.steps_per_contact == 0 || step_rule.steps_per_contact >= 5),
          "run.steps_per_contact", "must be 0 (the shape's) or >= 5 (the step must resolve a contact)",
          step_rule.steps_per_contact);
  if (precision != "double" && precision != "mixed")
    throw UsageError("run.precision = \"" + precision + "\": must be \"double\" or \"mixed\"");
  if (damping_velocity != "predicted" && damping_velocity != "half_step")
    throw UsageError("run.damping_velocity = \"" + damping_velocity +
                     "\": must be \"predicted\" or \"half_step\"");
  require_positive("run.skin", skin);
  require(threads >= 0, "run.threads", "must be >= 0", threads);
  require_positive("run.thermo_interval", thermo_interval);
  require(std::isfinite(max_overlap) && max_overlap > 0 && max_overlap <= kMaxOverlapFraction,
          "run.max_overlap", "must lie in (0, 0.5] (a fraction of the smaller radius)", max_overlap);
  require_positive("fill.max_time", fill_max_time);
  require_nonnegative("fill.min_time", fill_min_time);
  require_positive("fill.kinetic_tolerance", fill_kinetic_tolerance);
  require_positive("fill.check_interval", fill_check_interval);
  require_positive("shear.end_time", end_time);
  require_positive("shear.output_interval", output_interval);
  require_positive("shear.series_interval", series_interval);
  require_positive("shear.checkpoint_interval", checkpoint_interval);
  require_nonnegative("coarsegrain.cell_size", cg_cell_size);
  if (cg_method != "exact" && cg_method != "centre" && cg_method != "lucy")
    throw UsageError("coarsegrain.method = \"" + cg_method + "\": must be \"exact\", \"centre\" or \"lucy\"");
  require_nonnegative("coarsegrain.kernel_radius", cg_kernel_radius);
  if (cg_branch != "body" && cg_branch != "sphere")
    throw UsageError("coarsegrain.branch = \"" + cg_branch + "\": must be \"body\" or \"sphere\"");
  require(window_from_run ||
              (std::isfinite(window_begin) && std::isfinite(window_end) && window_begin < window_end),
          "coarsegrain.window", "must be [begin, end] with begin < end", window_begin);
  require(std::isfinite(position_a) && std::isfinite(position_b), "profiles.position_a/b", "must be finite",
          position_a);
  require_positive("profiles.column_width", column_width);
  require(std::isfinite(wide_b_inner) && std::isfinite(wide_b_outer) && wide_b_inner >= 0 &&
              wide_b_outer > wide_b_inner,
          "profiles.wide_b", "must be [inner, outer] with 0 <= inner < outer [m]", wide_b_inner);
  require_nonnegative("shear.stop_steady_strain", stop_steady_strain);
  require_nonnegative("shear.min_strain_before_window", min_strain_before_window);
  if (relations) check_relations(*this);
  if (step_bound) check_step_bound(*this);
}

// The checks that tie settings together (validate); --set applies all its
// overrides before them, so that their order does not matter.
void check_relations(const SceneConfig& c) {
  const Scalar per_s = c.shear_speed / c.wall_diameter;  // d_p of wall travel per second
  require(c.window_from_run || c.stop_steady_strain > 0 || c.shear_speed <= 0 ||
              c.window_begin * per_s >= c.min_strain_before_window - 1e-9,
          "coarsegrain.window",
          fmt::format("starts at {:.4g} d_p of wall travel, before shear.min_strain_before_window = {:g} d_p",
                      c.window_begin * per_s, c.min_strain_before_window),
          c.window_begin);
  // The fill runs in chunks of check_interval: a longer one would run past
  // max_time before its first check.
  require(c.fill_check_interval <= c.fill_max_time, "fill.check_interval",
          fmt::format("must not exceed fill.max_time = {:g} s", c.fill_max_time), c.fill_check_interval);
  // A run stopped once steady averages over its last stop_steady_strain:
  // that window must hold a few snapshots to give an error bar.
  require(c.stop_steady_strain == 0 ||
              (c.shear_speed > 0 && c.stop_steady_strain / per_s >= 4 * c.output_interval),
          "shear.stop_steady_strain", "must span at least 4 output intervals of wall travel (V0 dt / d_p)",
          c.stop_steady_strain);
}

void check_window_in_run(const SceneConfig& c) {
  require(c.window_from_run || c.stop_steady_strain > 0 || c.window_end <= c.end_time * (1 + 1e-12),
          "coarsegrain.window",
          fmt::format("[{:g}, {:g}] s lies outside the run (0-{:g} s, shear.end_time): give a window within "
                      "it, or coarsegrain.window = \"run\" (from the steady state to the end)",
                      c.window_begin, c.window_end, c.end_time),
          c.window_begin);
}

namespace {
// The default rule: the shorter contact time at run.reference_speed of the
// smallest particle sphere on another (default_time_step) and on the
// largest wall sphere (the walls' material, infinite mass; a larger sphere
// makes the shorter impact), over run.steps_per_contact.
Scalar default_step(const SceneConfig& c, const StepRadii& r) {
  const Scalar mass = sphere_mass(c.material.density, r.smallest);
  const Scalar r_star = r.smallest * r.wall / (r.smallest + r.wall);
  const Scalar wall = contact_time(c.material, c.walls(), mass, r_star, c.step_rule.reference_speed);
  const TimeStepRule rule{c.step_rule.reference_speed, steps_per_contact(c)};
  return std::min(default_time_step(r.smallest, c.material, rule), wall / rule.steps_per_contact);
}
}  // namespace

Scalar steps_per_contact(const SceneConfig& c) {
  if (c.step_rule.steps_per_contact > 0) return c.step_rule.steps_per_contact;
  return c.particle().elongated() ? 10.0 : 15.0;
}

TimeStepPlan plan_time_step(const SceneConfig& c, const StepRadii& r) {
  const SceneStepBound b = scene_step_bound(c, r);
  const Scalar dt = c.dt, rule = default_step(c, r);
  if (dt > b.bound.dt)
    throw UsageError(
        fmt::format("run.dt = {:.4g} s exceeds the stability bound {}; lower run.dt", dt, b.describe()));
  if (dt == 0 && rule > b.bound.dt)
    throw UsageError(
        fmt::format("the default time step {:.4g} s exceeds the stability bound {}; raise "
                    "run.steps_per_contact, lower run.max_overlap, or check {}",
                    rule, b.describe(),
                    c.material.law == ContactLaw::linear ? "material.stiffness and material.restitution"
                                                         : "material.damping and material.youngs"));
  return {dt > 0 ? dt : rule, b, r};
}

}  // namespace lsc
