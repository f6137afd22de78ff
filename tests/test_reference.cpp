// Tests of the motion profiles (reference.hpp) and their --reference language (signal_spec.hpp).
#include "motortune/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "motortune/error.hpp"
#include "motortune/io/signal_spec.hpp"

namespace motortune {
namespace {

constexpr double kExact = 1e-9;  // closed-form polynomials of a few terms: rounding only

MotionProfile trapezoid(double d, double v, double a) {
  MotionProfile p;
  p.kind = MotionProfile::Kind::kTrapezoid;
  p.distance = d;
  p.velocity = v;
  p.acceleration = a;
  return p;
}

TEST(MotionPlan, TrapezoidGoldenValues) {
  // D 2, V 20, A 400 (the move): 50 ms ramps covering 0.5 each, 50 ms cruise, 150 ms in all.
  const MotionPlan plan(trapezoid(2.0, 20.0, 400.0));
  EXPECT_NEAR(plan.duration(), 0.15, kExact);
  EXPECT_NEAR(plan.peak_velocity(), 20.0, kExact);
  EXPECT_NEAR(plan.at(0.025).position, 0.5 * 400.0 * 0.025 * 0.025, kExact);
  EXPECT_NEAR(plan.at(0.025).velocity, 10.0, kExact);
  EXPECT_NEAR(plan.at(0.025).acceleration, 400.0, kExact);
  EXPECT_NEAR(plan.at(0.075).position, 0.5 + 20.0 * 0.025, kExact);
  EXPECT_NEAR(plan.at(0.075).acceleration, 0.0, kExact);
  EXPECT_NEAR(plan.at(0.125).velocity, 10.0, kExact);
  EXPECT_NEAR(plan.at(0.125).acceleration, -400.0, kExact);
  EXPECT_NEAR(plan.at(0.1499999).position, 2.0, 1e-9);
  EXPECT_EQ(plan.at(0.2).position, 2.0);
  EXPECT_EQ(plan.at(0.2).velocity, 0.0);
  EXPECT_EQ(plan.at(-1.0).position, 0.0);
}

TEST(MotionPlan, ShortTrapezoidIsATriangle) {
  const MotionPlan plan(trapezoid(-0.25, 20.0, 400.0));  // V_p = √(0.25·400) = 10 < 20
  EXPECT_NEAR(plan.peak_velocity(), 10.0, kExact);
  EXPECT_NEAR(plan.duration(), 0.05, kExact);
  EXPECT_NEAR(plan.at(0.025).velocity, -10.0, kExact);
  EXPECT_NEAR(plan.at(0.025).position, -0.125, kExact);
}

TEST(MotionPlan, SCurveIsContinuousAndRespectsItsLimits) {
  for (const double distance : {2.0, 0.05, -1.0}) {
    MotionProfile p = trapezoid(distance, 20.0, 400.0);
    p.kind = MotionProfile::Kind::kSCurve;
    p.jerk = 40000.0;
    const MotionPlan plan(p);
    ProfilePoint previous = plan.at(0.0);
    const double dt = 1e-5;
    double largest_v = 0.0, largest_a = 0.0;
    for (double t = dt; t < plan.duration() + 0.01; t += dt) {
      const ProfilePoint q = plan.at(t);
      // Continuity of p, v and a (a jerk-limited profile): changes bounded by the limits times dt.
      EXPECT_LE(std::fabs(q.position - previous.position), 20.0 * dt * 1.0001) << distance << " at " << t;
      EXPECT_LE(std::fabs(q.velocity - previous.velocity), 400.0 * dt * 1.0001) << distance << " at " << t;
      EXPECT_LE(std::fabs(q.acceleration - previous.acceleration), 40000.0 * dt * 1.0001) << distance << " at " << t;
      largest_v = std::max(largest_v, std::fabs(q.velocity));
      largest_a = std::max(largest_a, std::fabs(q.acceleration));
      previous = q;
    }
    EXPECT_NEAR(plan.at(plan.duration() * (1.0 - 1e-12)).position, distance, 1e-8);
    EXPECT_LE(largest_v, 20.0 * (1.0 + 1e-9));
    EXPECT_LE(largest_a, 400.0 * (1.0 + 1e-9));
  }
}

TEST(MotionPlan, SCurveLongMoveGoldenDuration) {
  // J 40000, A 400: ramps of 10 ms, hold 40 ms to V 20 (phase 60 ms, 0.6 rad); D 2: cruise 40 ms.
  MotionProfile p = trapezoid(2.0, 20.0, 400.0);
  p.kind = MotionProfile::Kind::kSCurve;
  p.jerk = 40000.0;
  const MotionPlan plan(p);
  EXPECT_NEAR(plan.peak_velocity(), 20.0, kExact);
  EXPECT_NEAR(plan.duration(), 0.06 + 0.04 + 0.06, kExact);
  EXPECT_NEAR(plan.at(0.08).position, 1.0, kExact);  // the middle of a symmetric move
}

TEST(MotionPlan, InvalidProfileNamesTheField) {
  MotionProfile p = trapezoid(0.0, 1.0, 1.0);
  EXPECT_NE(motion_profile_problem(p).find("distance"), std::string::npos);
  p = trapezoid(1.0, -1.0, 1.0);
  EXPECT_NE(motion_profile_problem(p).find("velocity"), std::string::npos);
  EXPECT_THROW(MotionPlan{p}, InvalidArgument);
}

TEST(ParseMotionProfile, ReadsBothKinds) {
  const MotionProfile t = io::parse_motion_profile("trapezoid:distance=2,velocity=20,acceleration=400");
  EXPECT_EQ(t.kind, MotionProfile::Kind::kTrapezoid);
  EXPECT_EQ(t.distance, 2.0);
  EXPECT_EQ(t.velocity, 20.0);
  EXPECT_EQ(t.acceleration, 400.0);
  const MotionProfile s = io::parse_motion_profile("s-curve:jerk=4e4, distance=-1,velocity=5,acceleration=50");
  EXPECT_EQ(s.kind, MotionProfile::Kind::kSCurve);
  EXPECT_EQ(s.jerk, 4e4);
  EXPECT_EQ(s.distance, -1.0);
}

TEST(ParseMotionProfile, ErrorsNameTheSpecAndKey) {
  auto message = [](const std::string& spec) {
    try {
      io::parse_motion_profile(spec);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("trapezoid:distance=2,velocity=20").find("missing required key 'acceleration'"), std::string::npos);
  EXPECT_NE(message("ramp:distance=2").find("unknown kind 'ramp'"), std::string::npos);
  EXPECT_NE(message("s-curve:distance=2,velocity=20,acceleration=400").find("jerk"), std::string::npos);
  EXPECT_NE(message("trapezoid:distance=2,velocity=0,acceleration=400").find("velocity"), std::string::npos);
  EXPECT_NE(message("trapezoid:distance=x,velocity=1,acceleration=1").find("reference profile '"), std::string::npos);
}

}  // namespace
}  // namespace motortune
