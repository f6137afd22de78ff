#include "motortune/reference.hpp"

#include <algorithm>
#include <cmath>

#include "motortune/error.hpp"

namespace motortune {
namespace {
constexpr double kSmallest = 1e-12;
constexpr double kLargest = 1e12;
constexpr double kLongestMove = 1e6;  // [s]
constexpr int kBisections = 200;      // halves V_p's bracket to the last bit of a double

bool in_range(double v) { return std::isfinite(v) && v >= kSmallest && v <= kLargest; }

// Distance covered by one s-curve acceleration phase from rest to v (jerk j, acceleration limit a).
double s_curve_phase_distance(double v, double a, double j) {
  if (v >= a * a / j) return 0.5 * v * (v / a + a / j);  // ramps of a/j and a hold at a
  return v * std::sqrt(v / j);                           // two ramps of √(v/j), no hold
}
}  // namespace

const char* to_string(MotionProfile::Kind kind) {
  switch (kind) {
    case MotionProfile::Kind::kNone: return "none";
    case MotionProfile::Kind::kTrapezoid: return "trapezoid";
    case MotionProfile::Kind::kSCurve: return "s-curve";
  }
  return "none";
}

bool parse_profile_kind(const std::string& name, MotionProfile::Kind& kind) {
  if (name == "none") kind = MotionProfile::Kind::kNone;
  else if (name == "trapezoid") kind = MotionProfile::Kind::kTrapezoid;
  else if (name == "s-curve") kind = MotionProfile::Kind::kSCurve;
  else return false;
  return true;
}

std::string motion_profile_problem(const MotionProfile& p) {
  if (p.kind == MotionProfile::Kind::kNone) return "";
  if (!std::isfinite(p.distance) || p.distance == 0.0) return "distance must be finite and non-zero";
  if (!in_range(std::fabs(p.distance))) return "|distance| must be between 1e-12 and 1e12";
  if (!in_range(p.velocity)) return "velocity must be between 1e-12 and 1e12 (and > 0)";
  if (!in_range(p.acceleration)) return "acceleration must be between 1e-12 and 1e12 (and > 0)";
  if (p.kind == MotionProfile::Kind::kSCurve && !in_range(p.jerk))
    return "jerk must be between 1e-12 and 1e12 (and > 0)";
  // A bound on the move's length: |D|/V_p + V_p/A (+ A/J) with V_p ≥ min(V, √(|D|·A)) and more for the s-curve.
  const double d = std::fabs(p.distance);
  const double vp = std::min(p.velocity, std::sqrt(d * p.acceleration));
  double length = d / vp + vp / p.acceleration;
  if (p.kind == MotionProfile::Kind::kSCurve) length += 2.0 * std::cbrt(d / p.jerk) + p.acceleration / p.jerk;
  if (!(length < kLongestMove)) return "the move would last longer than 1e6 s";
  return "";
}

void MotionPlan::add(double length, double acceleration, double jerk) {
  if (!(length > 0.0)) return;
  Segment s;
  s.start = end_;
  s.position = cursor_.position;
  s.velocity = cursor_.velocity;
  s.acceleration = acceleration;
  s.jerk = jerk;
  segments_.push_back(s);
  const double t = length;
  cursor_.position += s.velocity * t + 0.5 * acceleration * t * t + jerk * t * t * t / 6.0;
  cursor_.velocity += acceleration * t + 0.5 * jerk * t * t;
  cursor_.acceleration = acceleration + jerk * t;
  end_ += length;
}

MotionPlan::MotionPlan(const MotionProfile& profile) : profile_(profile) {
  const std::string problem = motion_profile_problem(profile);
  if (!problem.empty()) throw InvalidArgument("reference profile: " + problem);
  if (profile.kind == MotionProfile::Kind::kNone) throw InvalidArgument("reference profile: none given");
  sign_ = profile.distance < 0.0 ? -1.0 : 1.0;
  const double d = std::fabs(profile.distance);
  const double a = profile.acceleration;
  double cruise = 0.0;
  if (profile.kind == MotionProfile::Kind::kTrapezoid) {
    peak_ = std::min(profile.velocity, std::sqrt(d * a));
    const double ramp = peak_ / a;
    cruise = std::max(0.0, (d - peak_ * ramp) / peak_);
    add(ramp, a, 0.0);
    add(cruise, 0.0, 0.0);
    add(ramp, -a, 0.0);
  } else {
    const double j = profile.jerk;
    double lo = 0.0, hi = profile.velocity;
    if (2.0 * s_curve_phase_distance(hi, a, j) > d) {
      for (int i = 0; i < kBisections && hi - lo > 0.0; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (2.0 * s_curve_phase_distance(mid, a, j) > d ? hi : lo) = mid;
      }
      peak_ = lo;
    } else {
      peak_ = hi;
    }
    const double v = peak_;
    const bool holds = v >= a * a / j;
    const double ramp = holds ? a / j : std::sqrt(v / j);
    const double top = holds ? a : j * ramp;
    const double hold = holds ? v / a - a / j : 0.0;
    cruise = std::max(0.0, (d - 2.0 * s_curve_phase_distance(v, a, j)) / v);
    add(ramp, 0.0, j);
    add(hold, top, 0.0);
    add(ramp, top, -j);
    add(cruise, 0.0, 0.0);
    add(ramp, 0.0, -j);
    add(hold, -top, 0.0);
    add(ramp, -top, j);
  }
}

ProfilePoint MotionPlan::at(double t) const {
  ProfilePoint p;
  if (!(t > 0.0) || segments_.empty()) return p;
  if (t >= end_) {
    p.position = profile_.distance;
    return p;
  }
  // The last segment that starts at or before t.
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double time, const Segment& s) { return time < s.start; });
  const Segment& s = *(it - 1);
  const double u = t - s.start;
  p.position = sign_ * (s.position + s.velocity * u + 0.5 * s.acceleration * u * u + s.jerk * u * u * u / 6.0);
  p.velocity = sign_ * (s.velocity + s.acceleration * u + 0.5 * s.jerk * u * u);
  p.acceleration = sign_ * (s.acceleration + s.jerk * u);
  return p;
}

}  // namespace motortune
