// The environment as measured state: validation and the refusal of a wrong update.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dvf_rt/reference/measured_surface.hpp"

using namespace dvf_rt;

namespace {
EnvironmentState sphere_state() {
  EnvironmentState s;
  s.kind = EnvironmentKind::kSphere;
  s.num_params = 4;
  s.params[3] = 0.015;
  s.dparams[3] = 0.02;
  return s;
}
}  // namespace

TEST(EnvironmentState, ProblemsAreNamed) {
  EnvironmentState s = sphere_state();
  EXPECT_EQ(environment_state_problem(s), nullptr);
  s.num_params = 6;
  EXPECT_STREQ(environment_state_problem(s), "a sphere takes 4 parameters (cx, cy, cz, r)");
  s = sphere_state();
  s.ddparams[0] = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(environment_state_problem(s), "every parameter and derivative must be finite");
  s = sphere_state();
  s.params[3] = 0.0;
  EXPECT_STREQ(environment_state_problem(s), "the sphere's radius must be > 0");
}

TEST(MeasuredSurface, RefusesAnInvalidStateAndKeepsItsOwn) {
  MeasuredSurface surface(sphere_state());
  EnvironmentState bad = sphere_state();
  bad.params[3] = std::nan("");
  EXPECT_FALSE(surface.set_state(bad));
  EXPECT_DOUBLE_EQ(surface.value(Vec3(0.0, 0.0, 0.02), 0.5), 0.02 - (0.015 + 0.02 * 0.5));
  EnvironmentState plane;  // z = 0.01: another kind is taken
  plane.kind = EnvironmentKind::kPlane;
  plane.num_params = 6;
  plane.params[2] = 0.01;
  plane.params[5] = 1.0;
  EXPECT_TRUE(surface.set_state(plane));
  EXPECT_DOUBLE_EQ(surface.value(Vec3(0.0, 0.0, 0.03), 0.5), 0.02);
}

TEST(MeasuredSurface, ExtrapolatedRadiusNeverCollapses) {
  EnvironmentState s = sphere_state();
  s.dparams[3] = -1.0;  // would cross zero after 15 ms
  MeasuredSurface surface(s);
  EXPECT_GE(surface.sphere(1.0).r, 1e-6);
}
