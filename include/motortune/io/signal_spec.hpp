// motortune I/O — the command-line language for signals (references and open-loop inputs).
//
//   step:amplitude=A[,time=T]
//   staircase:levels=L1/L2/.../Ln,hold=H[,start=T]
//   prbs:amplitude=A,period=P[,order=N][,seed=S][,start=T][,bias=B]
//   chirp:amplitude=A,f0=F0,f1=F1,duration=D[,start=T][,bias=B]
// Defaults: time/start/bias 0, order 7, seed 1 (decimal or 0x hex). Keys may come in any order; an
// unknown kind or key, a missing required key or a value that is not a finite number throws
// InvalidArgument "signal spec '<spec>': ..." naming it.
//
// Motion profiles (tune --reference), reference.hpp, in the same language:
//   trapezoid:distance=D,velocity=V,acceleration=A
//   s-curve:distance=D,velocity=V,acceleration=A,jerk=J
// All keys required; errors "reference profile '<spec>': ..." (motion_profile_problem's ranges).
#pragma once

#include <string>

#include "motortune/reference.hpp"
#include "motortune/simulation.hpp"

namespace motortune::io {

Signal parse_signal_spec(const std::string& spec);
MotionProfile parse_motion_profile(const std::string& spec);

}  // namespace motortune::io
