// The particle templates of the registry against their definition (SPEC
// §1): a chain of n touching equal spheres with the volume of one sphere of
// the equivalent diameter, centred on its centre of mass along body z.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/particle_template.hpp"

using namespace lsc;

TEST(ParticleTemplate, AChainOfAnyLengthHasTheVolumeOfItsEquivalentSphere) {
  const double d_eq = 7.6e-3;
  for (int n : {1, 2, 3, 5, 8, 13}) {
    const ParticleTemplate t = particle_template("chain", n);
    std::vector<Vec3> off;
    std::vector<double> rad;
    t.place(d_eq, off, rad);
    ASSERT_EQ(off.size(), std::size_t(n));
    ASSERT_EQ(rad.size(), std::size_t(n));
    double volume = 0;
    Vec3 centre = Vec3::Zero();
    for (int k = 0; k < n; ++k) {
      volume += 4.0 / 3.0 * M_PI * std::pow(rad[k], 3);
      centre += off[k];
      EXPECT_EQ(off[k].x(), 0);
      EXPECT_EQ(off[k].y(), 0);
      EXPECT_NEAR(rad[k], 0.5 * d_eq / std::cbrt(n), 1e-15);
      if (k > 0) EXPECT_NEAR(off[k].z() - off[k - 1].z(), 2 * rad[k], 1e-15) << "touching";
    }
    EXPECT_NEAR(volume / (M_PI / 6 * std::pow(d_eq, 3)), 1.0, 1e-12) << n;
    EXPECT_NEAR(centre.norm(), 0, 1e-15);
    EXPECT_NEAR(t.smallest_radius(d_eq), rad[0], 1e-18);
    EXPECT_EQ(t.elongated(), n > 1);
  }
  EXPECT_EQ(particle_template("sphere", 1).offsets, particle_template("chain", 1).offsets);
}

TEST(ParticleTemplate, TheRegistryRefusesWhatItCannotBuild) {
  auto message = [](const std::string& shape, int n) {
    try {
      particle_template(shape, n);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("(built)");
  };
  EXPECT_NE(message("ellipsoid", 1).find("particles.shape = \"ellipsoid\": not a shape"), std::string::npos);
  EXPECT_NE(message("sphere", 3).find("takes particles.aspect_ratio = 1"), std::string::npos);
  EXPECT_NE(message("chain", 0).find("particles.aspect_ratio (AR) must be an integer in [1, 50]"),
            std::string::npos);
}

TEST(ParticleTemplate, TheBodyAxisIsBodyZTurned) {
  const Quat q(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  EXPECT_NEAR((body_axis(q) - Vec3::UnitX()).norm(), 0, 1e-15);
}

// A template describes a body of its spheres at any size, and no other; the
// extent of a chain is half its length along z and its radius across, and
// an off-axis sphere widens the capsule by its distance from the axis.
TEST(ParticleTemplate, ItDescribesItsOwnBodiesAndBoundsThemByACapsule) {
  const ParticleTemplate t = particle_template("chain", 3);
  std::vector<Vec3> off;
  std::vector<double> rad;
  t.place(5e-3, off, rad);
  EXPECT_TRUE(t.describes(off, rad));
  std::vector<Vec3> big;
  std::vector<double> big_rad;
  t.place(9e-3, big, big_rad);
  EXPECT_TRUE(t.describes(big, big_rad));
  EXPECT_FALSE(particle_template("chain", 2).describes(off, rad));
  std::vector<Vec3> bent = off;
  bent[2].x() += 1e-4;
  EXPECT_FALSE(t.describes(bent, rad));
  std::vector<double> fat = rad;
  fat[1] *= 1.01;
  EXPECT_FALSE(t.describes(off, fat));

  const BodyExtent e = body_extent(off, rad);
  EXPECT_DOUBLE_EQ(e.half, 3 * rad[0]);  // from the centre to the tip
  EXPECT_DOUBLE_EQ(e.radius, rad[0]);
  const BodyExtent w = body_extent(bent, rad);
  EXPECT_DOUBLE_EQ(w.radius, rad[2] + 1e-4);
}

// check_particles_are names the first particle that is not the template
// and passes a state of its bodies (walls are not particles).
TEST(ParticleTemplate, AStateOfOtherParticlesIsRefusedNamingTheBody) {
  State s;
  add_wall_sphere(s, Vec3::Zero(), 1e-3, Vec3::Zero());
  std::vector<Vec3> off;
  std::vector<double> rad;
  particle_template("chain", 3).place(5e-3, off, rad);
  add_body(s, Vec3(0, 0, 0.01), Quat::Identity(), off, rad, 850);
  add_body(s, Vec3(0, 0, 0.02), Quat::Identity(), off, rad, 850);
  EXPECT_EQ(particle_count(s), 2u);
  EXPECT_EQ(first_particle(s), 1u);
  EXPECT_NO_THROW(check_particles_are(s, particle_template("chain", 3), "in.data"));
  particle_template("chain", 2).place(5e-3, off, rad);
  add_body(s, Vec3(0, 0, 0.03), Quat::Identity(), off, rad, 850);
  try {
    check_particles_are(s, particle_template("chain", 3), "in.data");
    ADD_FAILURE() << "a chain of 2 among chains of 3 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("in.data: body 3 (2 spheres) is not a chain of 3"),
              std::string::npos)
        << e.what();
  }
}
