#include "hardware_sim.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace hwcheck {
namespace {

int sign_of(double x) { return x > 0.0 ? 1 : (x < 0.0 ? -1 : 0); }

// φ(x) = (1 − e^{−x})/x, φ(0) = 1, without cancellation.
double phi(double x) { return std::fabs(x) < 1e-12 ? 1.0 - 0.5 * x : -std::expm1(-x) / x; }

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Motor

Motor::Motor(const MotorParams& p) : p_(p) {
  p_.static_friction = std::max(p_.static_friction, p_.coulomb);
  a_ = p_.lag > 0.0 ? 1.0 / p_.lag : 0.0;
  b_ = 1.0 / p_.tau;
}

Motor::Coefficients Motor::coefficients(double t) const {
  Coefficients c{};
  c.t = t;
  c.eb = std::exp(-b_ * t);
  c.Eb = t * phi(b_ * t);
  if (a_ > 0.0) {
    c.ea = std::exp(-a_ * t);
    c.Ea = t * phi(a_ * t);
    const double d = a_ - b_;
    c.G = c.eb * t * phi(d * t);  // (e^{−at} − e^{−bt})/(b − a)
    if (std::fabs(d) > 1e-6 * std::max(a_, b_)) {
      c.H = (c.Ea - c.Eb) / (b_ - a_);
    } else {  // a ≈ b: −dE/dx at the midpoint, E(x) = (1 − e^{−xt})/x
      const double x = 0.5 * (a_ + b_);
      c.H = (-std::expm1(-x * t) - x * t * std::exp(-x * t)) / (x * x);
    }
  } else {
    c.ea = 0.0;
    c.Ea = 0.0;
    c.G = 0.0;
    c.H = 0.0;
  }
  return c;
}

void Motor::slide(const Coefficients& c, double u, int dir, double& theta, double& omega, double& v) const {
  const double ws = p_.K * (u - p_.offset - p_.coulomb * dir);  // speed the drive settles at
  const double dv = a_ > 0.0 ? v - u : 0.0;
  const double bkdv = b_ * p_.K * dv;
  const double w0 = omega;
  theta = theta + ws * c.t + (w0 - ws) * c.Eb + bkdv * c.H;
  omega = ws + (w0 - ws) * c.eb + bkdv * c.G;
  v = a_ > 0.0 ? u + dv * c.ea : u;
}

void Motor::substep(double u, double h, const Coefficients& ch) {
  double remaining = h;
  bool full = true;  // the coefficients of `remaining` are `ch`
  for (int events = 0; remaining > 0.0; ++events) {
    if (events >= 8) {  // safety: never loop on an event at the same instant
      const Coefficients c = full ? ch : coefficients(remaining);
      if (stuck_) {
        if (a_ > 0.0) v_ = u + (v_ - u) * c.ea;
      } else {
        slide(c, u, dir_, theta_, omega_, v_);
      }
      return;
    }
    if (stuck_) {
      const double drive0 = v_ - p_.offset;
      const Coefficients c = full ? ch : coefficients(remaining);
      const double v_end = a_ > 0.0 ? u + (v_ - u) * c.ea : u;
      const double drive1 = v_end - p_.offset;
      const double vs = p_.static_friction;
      if (std::fabs(drive0) <= vs && std::fabs(drive1) <= vs) {
        v_ = v_end;
        return;
      }
      // Break-away: at once, or where the lagging drive reaches ±Vs (monotone within the substep).
      double t_break = 0.0;
      int dir = sign_of(drive0);
      if (std::fabs(drive0) <= vs) {
        dir = sign_of(drive1);
        const double target = p_.offset + vs * dir;
        const double ratio = (target - u) / (v_ - u);  // e^{−a t*}, in (0, 1]
        t_break = ratio > 0.0 ? std::clamp(-std::log(ratio) / a_, 0.0, remaining) : 0.0;
        const Coefficients cb = coefficients(t_break);
        v_ = u + (v_ - u) * cb.ea;
      }
      stuck_ = false;
      dir_ = dir;
      omega_ = 0.0;
      ++breakaway_events_;
      remaining -= t_break;
      full = t_break == 0.0;
      continue;
    }
    // Sliding with friction Vc·dir: exact until ω returns to zero.
    const Coefficients c = full ? ch : coefficients(remaining);
    double th = theta_, om = omega_, vv = v_;
    slide(c, u, dir_, th, om, vv);
    if (om * dir_ > 0.0) {
      theta_ = th;
      omega_ = om;
      v_ = vv;
      return;
    }
    // ω reaches zero inside: bisection on the closed form (dir·ω ≥ 0 at lo, ≤ 0 at hi).
    double lo = 0.0, hi = remaining;
    for (int i = 0; i < 60 && hi - lo > 1e-15; ++i) {
      const double mid = 0.5 * (lo + hi);
      const Coefficients cm = coefficients(mid);
      double t2 = theta_, o2 = omega_, v2 = v_;
      slide(cm, u, dir_, t2, o2, v2);
      if (o2 * dir_ > 0.0) lo = mid;
      else hi = mid;
    }
    const Coefficients cc = coefficients(hi);
    slide(cc, u, dir_, theta_, omega_, v_);
    omega_ = 0.0;
    const double drive = v_ - p_.offset;
    if (std::fabs(drive) <= p_.static_friction) {
      stuck_ = true;
      ++stick_events_;
    } else {
      dir_ = sign_of(drive);  // passes straight through zero into the other direction
    }
    remaining -= hi;
    full = false;
  }
}

void Motor::advance(double u, double dt) {
  if (!(dt > 0.0)) return;
  if (std::isfinite(p_.u_max)) u = std::clamp(u, -p_.u_max, p_.u_max);
  if (a_ == 0.0) v_ = u;
  const double n = std::max(1.0, std::ceil(dt / p_.substep - 1e-9));
  const double h = dt / n;
  if (h != cached_h_) {
    cached_ = coefficients(h);
    cached_h_ = h;
  }
  const long steps = static_cast<long>(n);
  for (long i = 0; i < steps; ++i) substep(u, h, cached_);
}

// ---------------------------------------------------------------------------------------------------
// Sensor

double Gaussian::uniform_open() {
  // 53 random bits, shifted by half a step so that 0 is never returned.
  const std::uint64_t bits = engine_() >> 11;
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

double Gaussian::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform_open();
  const double u2 = uniform_open();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

double Sensor::measure(double theta) {
  double y = theta;
  if (p_.noise > 0.0) y += p_.noise * gauss_();
  const double q = quantum();
  if (q > 0.0) y = q * std::round(y / q);
  return y;
}

// ---------------------------------------------------------------------------------------------------
// Controller

const char* to_string(AntiWindup a) {
  switch (a) {
    case AntiWindup::kNone: return "none";
    case AntiWindup::kClamping: return "clamping";
    case AntiWindup::kBackCalculation: return "back-calculation";
  }
  return "?";
}

const char* to_string(DerivativeOn d) { return d == DerivativeOn::kMeasurement ? "measurement" : "error"; }

Pid::Pid(const Gains& g) : g_(g) {
  tt_ = g_.tracking_time;
  if (!(tt_ > 0.0)) tt_ = g_.ki > 0.0 ? (g_.kd > 0.0 ? std::sqrt(g_.kd / g_.ki) : g_.kp / g_.ki) : 0.0;
}

double Pid::clamp(double v) const {
  if (!std::isfinite(g_.u_max)) return v;
  return std::clamp(v, -g_.u_max, g_.u_max);
}

double Pid::update(double r, double y) {
  const double e = r - y;
  const double s = g_.derivative_on == DerivativeOn::kMeasurement ? -y : e;
  if (first_) {
    s_prev_ = s;  // s_{−1} := s_0: no derivative kick at the first sample
    first_ = false;
  }
  const double p = g_.kp * (g_.setpoint_weight * r - y);
  const double d = (g_.Tf * d_ + g_.kd * (s - s_prev_)) / (g_.Tf + g_.Ts);
  const double i_candidate = i_ + g_.ki * g_.Ts * e;
  const double v = p + i_candidate + d;
  double u = clamp(v);
  switch (g_.anti_windup) {
    case AntiWindup::kNone:
      i_ = i_candidate;
      break;
    case AntiWindup::kClamping: {
      const double push = g_.ki * e;
      const bool saturated = u != v;
      const bool further = (v > 0.0 && push > 0.0) || (v < 0.0 && push < 0.0);
      if (saturated && further) u = clamp(p + i_ + d);  // integrator holds
      else i_ = i_candidate;
      break;
    }
    case AntiWindup::kBackCalculation:
      i_ = i_candidate + (tt_ > 0.0 ? g_.Ts / tt_ : 0.0) * (u - v);
      break;
  }
  d_ = d;
  s_prev_ = s;
  return u;
}

// ---------------------------------------------------------------------------------------------------
// Experiments

namespace {

void record(Trace& tr, double t, double r, double y, double theta, double u) {
  tr.t.push_back(t);
  tr.r.push_back(r);
  tr.y.push_back(y);
  tr.theta.push_back(theta);
  tr.u.push_back(u);
}

std::size_t sample_count(double duration, double Ts) {
  return static_cast<std::size_t>(std::llround(duration / Ts)) + 1;
}

}  // namespace

Trace run_closed_loop(const LoopSetup& setup, const Gains& gains, const std::function<double(double)>& reference,
                      double duration) {
  Motor motor(setup.motor);
  Sensor sensor(setup.sensor);
  Pid pid(gains);
  Trace tr;
  const std::size_t n = sample_count(duration, gains.Ts);
  tr.t.reserve(n);
  tr.r.reserve(n);
  tr.y.reserve(n);
  tr.theta.reserve(n);
  tr.u.reserve(n);
  std::deque<double> pipeline(static_cast<std::size_t>(std::max(0, setup.delay_samples)), 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * gains.Ts;
    const double theta = motor.angle();
    const double y = sensor.measure(theta);
    const double r = reference(t);
    const double u = pid.update(r, y);
    record(tr, t, r, y, theta, u);
    double applied = u;
    if (!pipeline.empty()) {
      pipeline.push_back(u);
      applied = pipeline.front();
      pipeline.pop_front();
    }
    motor.advance(applied, gains.Ts);
  }
  tr.stick_events = motor.stick_events();
  tr.breakaway_events = motor.breakaway_events();
  return tr;
}

Trace run_open_loop(const LoopSetup& setup, double Ts, const std::function<double(double)>& voltage, double duration) {
  Motor motor(setup.motor);
  Sensor sensor(setup.sensor);
  Trace tr;
  const std::size_t n = sample_count(duration, Ts);
  std::deque<double> pipeline(static_cast<std::size_t>(std::max(0, setup.delay_samples)), 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double theta = motor.angle();
    const double y = sensor.measure(theta);
    const double u = voltage(t);
    record(tr, t, 0.0, y, theta, u);
    double applied = u;
    if (!pipeline.empty()) {
      pipeline.push_back(u);
      applied = pipeline.front();
      pipeline.pop_front();
    }
    motor.advance(applied, Ts);
  }
  tr.stick_events = motor.stick_events();
  tr.breakaway_events = motor.breakaway_events();
  return tr;
}

// ---------------------------------------------------------------------------------------------------
// Figures

StepFigures step_figures(const std::vector<double>& t, const std::vector<double>& y, double r_final,
                         std::size_t begin, std::size_t end, double band) {
  StepFigures f;
  const std::size_t n = end - begin;
  const std::size_t tail = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(0.05 * static_cast<double>(n))));
  double sum = 0.0;
  for (std::size_t i = end - tail; i < end; ++i) sum += y[i];
  f.y_final = sum / static_cast<double>(tail);
  f.steady_state_error = r_final - f.y_final;
  const double y0 = y[begin];
  const double delta = f.y_final - y0;
  const double dir = delta >= 0.0 ? 1.0 : -1.0;
  const double mag = std::fabs(delta);
  f.peak = y0;
  for (std::size_t i = begin; i < end; ++i)
    if ((y[i] - f.peak) * dir > 0.0) f.peak = y[i];
  if (!(mag > 1e-9 * std::max(1.0, std::fabs(r_final - y0)))) {
    f.overshoot_percent = kInf;  // never rose
    f.settling_time = kInf;
    return f;
  }
  f.overshoot_percent = 100.0 * std::max(0.0, (f.peak - f.y_final) * dir) / mag;
  const double limit = band * mag;
  std::size_t last_out = end;  // last sample outside the band
  for (std::size_t i = end; i-- > begin;)
    if (std::fabs(y[i] - f.y_final) > limit) {
      last_out = i;
      break;
    }
  if (last_out == end) {
    f.settling_time = 0.0;
  } else if (last_out + 1 >= end - tail) {
    f.settling_time = kInf;  // still leaves the band within the final-value window
  } else {
    const double e0 = std::fabs(y[last_out] - f.y_final), e1 = std::fabs(y[last_out + 1] - f.y_final);
    const double frac = e0 > e1 ? (e0 - limit) / (e0 - e1) : 1.0;
    f.settling_time = t[last_out] + frac * (t[last_out + 1] - t[last_out]) - t[begin];
  }
  return f;
}

int count_reversals(const std::vector<double>& x, std::size_t begin, std::size_t end, double threshold) {
  if (begin >= end) return 0;
  int dir = 0, reversals = 0;
  double lo = x[begin], hi = x[begin], ext = x[begin];
  for (std::size_t i = begin; i < end; ++i) {
    const double v = x[i];
    if (dir == 0) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      if (v - lo >= threshold) {
        dir = 1;
        ext = v;
      } else if (hi - v >= threshold) {
        dir = -1;
        ext = v;
      }
    } else if (dir > 0) {
      if (v > ext) ext = v;
      else if (ext - v >= threshold) {
        ++reversals;
        dir = -1;
        ext = v;
      }
    } else {
      if (v < ext) ext = v;
      else if (v - ext >= threshold) {
        ++reversals;
        dir = 1;
        ext = v;
      }
    }
  }
  return reversals;
}

StandstillFigures standstill_figures(const Trace& tr, std::size_t begin, std::size_t end, double rails,
                                     double reversal_threshold) {
  StandstillFigures f;
  const double n = static_cast<double>(end - begin);
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += tr.u[i];
  f.u_mean = sum / n;
  double ss = 0.0, tv = 0.0, at_rails = 0.0;
  double lo = tr.theta[begin], hi = tr.theta[begin];
  for (std::size_t i = begin; i < end; ++i) {
    ss += (tr.u[i] - f.u_mean) * (tr.u[i] - f.u_mean);
    if (i > begin) tv += std::fabs(tr.u[i] - tr.u[i - 1]);
    if (std::fabs(tr.u[i]) >= rails) at_rails += 1.0;
    lo = std::min(lo, tr.theta[i]);
    hi = std::max(hi, tr.theta[i]);
  }
  f.u_std = std::sqrt(ss / n);
  const double duration = tr.t[end - 1] - tr.t[begin];
  f.total_variation_rate = duration > 0.0 ? tv / duration : 0.0;
  f.rail_fraction = at_rails / n;
  f.reversals = count_reversals(tr.theta, begin, end, reversal_threshold);
  f.theta_span = hi - lo;
  return f;
}

void std_about_mean_and_trend(const std::vector<double>& t, const std::vector<double>& u, std::size_t begin,
                              std::size_t end, double& about_mean, double& about_trend) {
  const double n = static_cast<double>(end - begin);
  double st = 0.0, su = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    st += t[i];
    su += u[i];
  }
  const double tm = st / n, um = su / n;
  double stt = 0.0, stu = 0.0, suu = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    stt += (t[i] - tm) * (t[i] - tm);
    stu += (t[i] - tm) * (u[i] - um);
    suu += (u[i] - um) * (u[i] - um);
  }
  about_mean = std::sqrt(suu / n);
  const double slope = stt > 0.0 ? stu / stt : 0.0;
  double sr = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const double res = (u[i] - um) - slope * (t[i] - tm);
    sr += res * res;
  }
  about_trend = std::sqrt(sr / n);
}

}  // namespace hwcheck
