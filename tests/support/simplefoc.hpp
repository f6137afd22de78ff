// SimpleFOC's control recurrence re-written for the tests from its source, independently of
// motortune's cascade.hpp: the recurrence a SimpleFOC export runs on the motor.
#pragma once

#include <algorithm>
#include <cmath>

namespace motortune::test_support {

// SimpleFOC's PIDController::operator() and LowPassFilter::operator() (simplefoc/Arduino-FOC commit
// b01d56d6, src/common/pid.cpp and lowpass_filter.cpp), with the loop's fixed Ts in place of _micros(),
// and BLDCMotor::move()'s angle mode, re-written here from that source independently of cascade.hpp.
struct SimpleFocPid {
  double P, I, D, output_ramp, limit;
  double error_prev = 0.0, output_prev = 0.0, integral_prev = 0.0;
  double operator()(double error, double Ts) {
    const double proportional = P * error;
    double integral = integral_prev + I * Ts * 0.5 * (error + error_prev);
    integral = std::clamp(integral, -limit, limit);
    const double derivative = D * (error - error_prev) / Ts;
    double output = std::clamp(proportional + integral + derivative, -limit, limit);
    if (output_ramp > 0) {
      const double output_rate = (output - output_prev) / Ts;
      if (output_rate > output_ramp) output = output_prev + output_ramp * Ts;
      else if (output_rate < -output_ramp) output = output_prev - output_ramp * Ts;
    }
    integral_prev = integral;
    output_prev = output;
    error_prev = error;
    return output;
  }
};
struct SimpleFocLpf {
  double Tf, y_prev = 0.0;
  double operator()(double x, double dt) {
    const double alpha = Tf / (Tf + dt);
    const double y = alpha * y_prev + (1.0 - alpha) * x;
    y_prev = y;
    return y;
  }
};
struct SimpleFocAngleMode {
  SimpleFocPid P_angle, PID_velocity;
  SimpleFocLpf LPF_velocity;
  double velocity_limit, Ts;
  double angle_prev = NAN;
  double move(double target, double angle) {
    if (std::isnan(angle_prev)) angle_prev = angle;  // Sensor::init() reads the first angle
    const double shaft_velocity = LPF_velocity((angle - angle_prev) / Ts, Ts);
    angle_prev = angle;
    double shaft_velocity_sp = P_angle(target - angle, Ts);
    shaft_velocity_sp = std::clamp(shaft_velocity_sp, -velocity_limit, velocity_limit);
    return PID_velocity(shaft_velocity_sp - shaft_velocity, Ts);
  }
};

// MotionControlType::velocity: the velocity PID alone on a velocity target.
struct SimpleFocVelocityMode {
  SimpleFocPid PID_velocity;
  SimpleFocLpf LPF_velocity;
  double Ts;
  double angle_prev = NAN;
  double move(double target, double angle) {
    if (std::isnan(angle_prev)) angle_prev = angle;
    const double shaft_velocity = LPF_velocity((angle - angle_prev) / Ts, Ts);
    angle_prev = angle;
    return PID_velocity(target - shaft_velocity, Ts);
  }
};

}  // namespace motortune::test_support
