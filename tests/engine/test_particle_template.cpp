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
