// lsc-validate: canonical cases through the real engine, one JSON object per call.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/overlap.hpp"
#include "libcommon/engine/validation.hpp"
#include "parse_flags.hpp"

namespace {

using namespace lsc;

// --law and its parameters into m: the other law's flags would be ignored,
// so they are refused; the law's own are checked.
void take_law(const CLI::App& col, const std::string& law, Material& m) {
  m.law = parse_law(law, "--law");
  const bool linear = m.law == ContactLaw::linear;
  for (const char* flag : linear ? std::vector<const char*>{"--youngs", "--poisson", "--damping"}
                                 : std::vector<const char*>{"--stiffness", "--restitution"})
    if (col.count(flag))
      throw UsageError(std::string(flag) + " is a parameter of the " + (linear ? "hertz_mindlin" : "linear") +
                       " law, not of --law " + law);
  if (linear) {
    require_positive("--stiffness", m.stiffness);
    require(m.restitution > 0 && m.restitution <= 1, "--restitution", "must lie in (0, 1]", m.restitution);
  } else {
    require_positive("--youngs", m.youngs);
    require_poisson("--poisson", m.poisson);
    require_nonnegative("--damping", m.damping);
  }
}

int run(int argc, char** argv) {
  CLI::App app{"Validation cases of the DEM engine; prints one JSON object (SI units)."};
  app.set_version_flag("--version", LSC_VERSION);
  app.require_subcommand(1);

  CollisionSetup c;
  auto* col = app.add_subcommand(
      "collision", "Two identical free spheres colliding with relative speed V (head-on by default)");
  col->add_option("--radius", c.radius, "sphere radius R [m]");
  col->add_option("--youngs", c.material.youngs, "Young's modulus E [Pa]");
  col->add_option("--poisson", c.material.poisson, "Poisson ratio nu, in (-1, 0.5)");
  col->add_option("--density", c.material.density, "density rho [kg/m^3]");
  col->add_option("--damping", c.material.damping, "normal dissipative constant A_n [s]");
  std::string law = "hertz_mindlin";
  col->add_option("--law", law,
                  "contact law: hertz_mindlin (SPEC; --youngs, --poisson, --damping) or linear "
                  "(--stiffness, --restitution)")
      ->check(CLI::IsMember({"hertz_mindlin", "linear"}));
  col->add_option("--stiffness", c.material.stiffness, "linear law: normal spring k_n [N/m]");
  col->add_option("--restitution", c.material.restitution,
                  "linear law: restitution e of the dashpot, in (0, 1]");
  col->add_option("--speed", c.speed, "relative impact speed V [m/s]");
  double mu = -1;
  col->add_option("--friction", mu,
                  "Coulomb friction mu [1] (enables the Mindlin tangential law; -1: none, frictionless)");
  col->add_option("--angle", c.angle_deg, "angle of the relative velocity to the line of centres [deg]");
  col->add_option("--dt", c.dt, "time step [s] (default: the engine's rule, contact time / 20 at 1 m/s)");
  std::string damping_velocity = "predicted";
  col->add_option("--damping-velocity", damping_velocity,
                  "velocities the damping and friction forces see: predicted (end of the step) or half_step")
      ->check(CLI::IsMember({"predicted", "half_step"}));

  std::array<double, 3> centre{}, lo{}, hi{};
  double radius = 0;
  auto* ovl =
      app.add_subcommand("overlap", "Exact volume of the ball |x - centre| <= R inside the box [lo, hi]");
  ovl->add_option("--center", centre, "ball centre X Y Z [m]")->required();
  ovl->add_option("--radius", radius, "ball radius R >= 0 [m]")->required();
  ovl->add_option("--lo", lo, "lower box corner X Y Z [m]")->required();
  ovl->add_option("--hi", hi, "upper box corner X Y Z [m], hi >= lo on every axis")->required();

  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;

  if (col->parsed()) {
    take_law(*col, law, c.material);
    require_positive("--radius", c.radius);
    require_positive("--density", c.material.density);
    require_positive("--speed", c.speed);
    require(std::isfinite(c.angle_deg) && c.angle_deg >= 0 && c.angle_deg < 90, "--angle",
            "must lie in [0, 90)", c.angle_deg);
    if (col->count("--dt")) require_positive("--dt", c.dt);
    if (col->count("--friction")) {
      require_nonnegative("--friction", mu);
      c.friction = true;
      c.material.friction = mu;
    }
    c.predicted_velocities = damping_velocity == "predicted";
    const CollisionResult r = simulate_collision(c);
    std::printf(
        "{\"case\": \"collision\", \"restitution\": %.17g, \"contact_time\": %.17g, "
        "\"max_overlap\": %.17g, \"dt\": %.17g, \"steps\": %lld, \"tangential_ratio\": %.17g, "
        "\"spin\": %.17g}\n",
        r.restitution, r.contact_time, r.max_overlap, r.dt, static_cast<long long>(r.steps),
        r.tangential_ratio, r.spin);
  }
  if (ovl->parsed()) {
    const char* axis[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      const std::string n = std::string(" ") + axis[a];
      require(std::isfinite(centre[a]), "--center" + n, "must be finite", centre[a]);
      require(std::isfinite(lo[a]), "--lo" + n, "must be finite", lo[a]);
      require(std::isfinite(hi[a]), "--hi" + n, "must be finite", hi[a]);
      require(lo[a] <= hi[a], "--hi" + n, "must be >= --lo" + n, hi[a]);
    }
    require_nonnegative("--radius", radius);
    const Vec3 ctr(centre[0], centre[1], centre[2]), l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
    std::printf("{\"volume\": %.17g}\n", sphere_box_volume(ctr, radius, l, h));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-validate", run, argc, argv); }
