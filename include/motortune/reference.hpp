// motortune — motion profiles to track: a trapezoid (acceleration-limited) and an s-curve
// (jerk-limited) move of `distance` from rest to rest, starting at t = 0.
//
// Trapezoid: accelerate at A to the peak velocity V_p, cruise, decelerate at A; V_p = V when the move
// is long enough (|D| ≥ V²/A), otherwise the triangle V_p = √(|D|·A) with no cruise.
// S-curve: each acceleration phase ramps the acceleration at ±J up to A, holds it and ramps it back
// (t_j = A/J; a phase that cannot reach A has t_j = √(V_p/J) and no hold); V_p is the largest
// velocity ≤ V whose two phases fit in |D| (found by bisection: their distance grows with V_p), then
// cruise. Within each constant-jerk segment the state is the exact cubic, so position, velocity and
// acceleration are continuous (acceleration jumps only in the trapezoid). A negative distance mirrors
// the move. Before t = 0 the profile is at 0; after its duration, at rest at `distance`.
#pragma once

#include <string>
#include <vector>

namespace motortune {

/// A move's parameters ("unit" is the model's output unit).
struct MotionProfile {
  enum class Kind { kNone, kTrapezoid, kSCurve };
  Kind kind = Kind::kNone;     ///< kNone: no profile (a step reference)
  double distance = 0.0;       ///< signed move length D [unit] (≠ 0)
  double velocity = 0.0;       ///< velocity limit V (> 0) [unit/s]
  double acceleration = 0.0;   ///< acceleration limit A (> 0) [unit/s²]
  double jerk = 0.0;           ///< jerk limit J (> 0, s-curve only) [unit/s³]
};

/// "none", "trapezoid", "s-curve"; the parser returns false for an unknown name.
const char* to_string(MotionProfile::Kind kind);
bool parse_profile_kind(const std::string& name, MotionProfile::Kind& kind);

/// Empty when `profile` is valid (or kNone), otherwise a message naming the first offending field:
/// distance finite and ≠ 0, velocity, acceleration (and for the s-curve jerk) finite and > 0, each
/// within [1e-12, 1e12], and a move shorter than 1e6 s.
std::string motion_profile_problem(const MotionProfile& profile);

/// The profile's reference at one instant.
struct ProfilePoint {
  double position = 0.0;      ///< [unit]
  double velocity = 0.0;      ///< [unit/s]
  double acceleration = 0.0;  ///< [unit/s²]
};

/// A profile planned once, then sampled at any t. Throws InvalidArgument (motion_profile_problem) for
/// an invalid profile or kNone.
class MotionPlan {
 public:
  explicit MotionPlan(const MotionProfile& profile);

  ProfilePoint at(double t) const;           ///< the reference at t [s]
  double duration() const { return end_; }   ///< the move's end [s]
  double peak_velocity() const { return peak_; }  ///< |V_p| reached [unit/s]
  const MotionProfile& profile() const { return profile_; }

 private:
  struct Segment {
    double start = 0.0;     // [s]
    double position = 0.0;  // state at the start of the segment
    double velocity = 0.0;
    double acceleration = 0.0;
    double jerk = 0.0;
  };
  void add(double length, double acceleration, double jerk);  // appends a segment after the last

  MotionProfile profile_;
  std::vector<Segment> segments_;
  double end_ = 0.0;
  double peak_ = 0.0;
  double sign_ = 1.0;
  ProfilePoint cursor_;  // state at end_ while building
};

}  // namespace motortune
