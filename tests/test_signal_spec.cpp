// Tests of the signal specification language (src/io/signal_spec.cpp) and of the PRBS generator it
// builds on (make_prbs in src/core/simulation.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/simulation.hpp"

namespace {

using motortune::InvalidArgument;
using motortune::Signal;
using motortune::io::parse_signal_spec;

constexpr double kPi = 3.14159265358979323846;
// Values are computed from the same double expressions; only the last bits of sin() may differ.
constexpr double kValueTolerance = 1e-12;

std::string spec_error(const std::string& spec) {
  try {
    parse_signal_spec(spec);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidArgument for " << spec;
  return "";
}

TEST(SignalSpec, StepAtTimeZeroByDefault) {
  const Signal s = parse_signal_spec("step:amplitude=2");
  EXPECT_EQ(s.at(0.0), 2.0);
  EXPECT_EQ(s.at(5.0), 2.0);
}

TEST(SignalSpec, StepSwitchesAtItsTime) {
  const Signal s = parse_signal_spec("step:amplitude=-1.5,time=0.25");
  EXPECT_EQ(s.at(0.2), 0.0);
  EXPECT_EQ(s.at(0.25), -1.5);
  EXPECT_EQ(s.at(3.0), -1.5);
}

TEST(SignalSpec, AcceptsKeysInAnyOrderWithSpaces) {
  const Signal s = parse_signal_spec(" step : time = 0.5 , amplitude = +3 ");
  EXPECT_EQ(s.at(0.49), 0.0);
  EXPECT_EQ(s.at(0.5), 3.0);
}

TEST(SignalSpec, StaircaseHoldsEachLevel) {
  const Signal s = parse_signal_spec("staircase:levels=1/-2/3.5,hold=0.5,start=0.1");
  EXPECT_EQ(s.at(0.05), 0.0);
  EXPECT_EQ(s.at(0.1), 1.0);
  EXPECT_EQ(s.at(0.59), 1.0);
  EXPECT_EQ(s.at(0.6), -2.0);
  EXPECT_EQ(s.at(1.1), 3.5);
  EXPECT_EQ(s.at(10.0), 3.5);  // the last level is held
}

TEST(SignalSpec, PrbsUsesEveryKey) {
  const Signal s = parse_signal_spec("prbs:amplitude=2,period=0.01,order=5,seed=3,start=0.1,bias=0.5");
  ASSERT_EQ(s.bits.size(), 31u);  // 2^5 - 1
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.at(0.05), 0.0);  // before start
  const Signal reference = motortune::make_prbs(2.0, 0.01, 5, 3, 0.1, 0.5);
  ASSERT_EQ(s.bits, reference.bits);
  bool saw_high = false, saw_low = false;
  for (std::size_t k = 0; k < s.bits.size(); ++k) {
    const double value = s.at(0.1 + (static_cast<double>(k) + 0.5) * 0.01);
    EXPECT_EQ(value, s.bits[k] ? 2.5 : -1.5) << k;
    saw_high |= value == 2.5;
    saw_low |= value == -1.5;
  }
  EXPECT_TRUE(saw_high && saw_low);
}

TEST(SignalSpec, PrbsDefaultsAndHexSeed) {
  const Signal s = parse_signal_spec("prbs:amplitude=1,period=0.05");
  EXPECT_EQ(s.order, 7);
  EXPECT_EQ(s.bits.size(), 127u);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.bias, 0.0);
  EXPECT_EQ(parse_signal_spec("prbs:amplitude=1,period=0.05,seed=0x1F").seed, 31u);
}

TEST(SignalSpec, ChirpFollowsLinearSweep) {
  const Signal s = parse_signal_spec("chirp:amplitude=0.5,f0=1,f1=3,duration=2,start=1,bias=0.1");
  EXPECT_EQ(s.at(0.5), 0.0);  // before start
  // amplitude·sin(2π(f0·τ + (f1 − f0)·τ²/(2·D))) + bias, τ = t − start
  const auto expected = [](double tau) { return 0.1 + 0.5 * std::sin(2 * kPi * (tau + 2.0 * tau * tau / 4.0)); };
  for (double tau : {0.0, 0.25, 0.7, 1.3, 2.0}) EXPECT_NEAR(s.at(1.0 + tau), expected(tau), kValueTolerance) << tau;
  EXPECT_NEAR(s.at(1.25), 0.1 + 0.5 * std::sin(2 * kPi * 0.28125), kValueTolerance);
  EXPECT_EQ(s.at(3.5), 0.0);  // after the sweep
}

TEST(SignalSpec, RejectsUnknownKind) {
  EXPECT_EQ(spec_error("ramp:slope=1"),
            "signal spec 'ramp:slope=1': unknown kind 'ramp'; expected one of step, staircase, prbs, chirp "
            "(e.g. step:amplitude=1)");
  EXPECT_NE(spec_error(":amplitude=1").find("missing kind"), std::string::npos);
}

TEST(SignalSpec, RejectsUnknownKeyListingTheKeys) {
  EXPECT_EQ(spec_error("staircase:levels=1/2,holdd=1"),
            "signal spec 'staircase:levels=1/2,holdd=1': unknown key 'holdd'; expected one of levels, hold, start");
  EXPECT_EQ(spec_error("prbs:amplitude=1,period=1,width=2"),
            "signal spec 'prbs:amplitude=1,period=1,width=2': unknown key 'width'; expected one of amplitude, "
            "period, order, seed, start, bias");
}

TEST(SignalSpec, RejectsMissingRequiredKey) {
  EXPECT_EQ(spec_error("step"), "signal spec 'step': missing required key 'amplitude'; step needs amplitude");
  EXPECT_EQ(spec_error("chirp:amplitude=1,f0=1,duration=2"),
            "signal spec 'chirp:amplitude=1,f0=1,duration=2': missing required key 'f1'; chirp needs amplitude, "
            "f0, f1, duration");
  EXPECT_NE(spec_error("staircase:levels=1/2").find("missing required key 'hold'"), std::string::npos);
}

TEST(SignalSpec, RejectsMalformedItems) {
  EXPECT_NE(spec_error("step:amplitude").find("'amplitude' is not key=value"), std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=1,amplitude=2").find("key 'amplitude' given twice"), std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=").find("key 'amplitude' has no value"), std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=1,").find("empty item"), std::string::npos);
}

TEST(SignalSpec, RejectsValuesThatAreNotFiniteNumbers) {
  EXPECT_EQ(spec_error("step:amplitude=1V"), "signal spec 'step:amplitude=1V': key 'amplitude': '1V' is not a finite number");
  EXPECT_NE(spec_error("step:amplitude=nan").find("'nan' is not a finite number"), std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=inf").find("'inf' is not a finite number"), std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=1e999").find("'1e999' is not a finite number"), std::string::npos);
  EXPECT_EQ(spec_error("staircase:levels=1/x/3,hold=1"),
            "signal spec 'staircase:levels=1/x/3,hold=1': key 'levels': level 2 'x' is not a finite number "
            "(levels are separated by '/')");
  EXPECT_NE(spec_error("staircase:levels=1//3,hold=1").find("level 2 '' is not a finite number"), std::string::npos);
  EXPECT_NE(spec_error("prbs:amplitude=1,period=1,order=7.5").find("key 'order': '7.5' is not an integer"),
            std::string::npos);
  EXPECT_NE(spec_error("prbs:amplitude=1,period=1,seed=-1").find("key 'seed': '-1' is not a non-negative integer"),
            std::string::npos);
}

TEST(SignalSpec, ReportsDomainErrorsOfTheGeneratorsWithTheSpec) {
  EXPECT_EQ(spec_error("staircase:levels=1,hold=0"),
            "signal spec 'staircase:levels=1,hold=0': staircase hold time must be finite and > 0");
  EXPECT_EQ(spec_error("prbs:amplitude=1,period=0.01,order=40"),
            "signal spec 'prbs:amplitude=1,period=0.01,order=40': PRBS order must be between 2 and 20");
  EXPECT_NE(spec_error("chirp:amplitude=1,f0=0,f1=1,duration=1").find("chirp frequencies must be finite and > 0"),
            std::string::npos);
  EXPECT_NE(spec_error("step:amplitude=1,time=-1").find("step time must be finite and >= 0"), std::string::npos);
}

// An LFSR of n bits is maximal-length iff its output has period 2^n − 1; then every non-zero n-bit
// state occurs once per period, so the n-bit windows of one cyclic period are all distinct and
// non-zero, and a period holds 2^(n−1) ones (Golomb's balance property).
TEST(Prbs, IsMaximalLengthForOrders2To16) {
  for (int order = 2; order <= 16; ++order) {
    for (std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{0x5A5A5A5A}}) {
      const Signal s = motortune::make_prbs(1.0, 0.01, order, seed);
      const std::size_t period = (std::size_t{1} << order) - 1;
      ASSERT_EQ(s.bits.size(), period) << "order " << order;
      std::size_t ones = 0;
      for (std::int8_t bit : s.bits) ones += bit ? 1 : 0;
      EXPECT_EQ(ones, std::size_t{1} << (order - 1)) << "order " << order << " seed " << seed;

      // Smallest cyclic period of the sequence; a shorter LFSR cycle would divide or break it.
      std::size_t smallest = period;
      for (std::size_t p = 1; p < period; ++p) {
        if (period % p != 0) continue;
        bool repeats = true;
        for (std::size_t i = 0; i < period && repeats; ++i) repeats = s.bits[i] == s.bits[(i + p) % period];
        if (repeats) {
          smallest = p;
          break;
        }
      }
      EXPECT_EQ(smallest, period) << "order " << order << " seed " << seed;

      std::vector<bool> seen(period + 1, false);
      bool distinct = true;
      for (std::size_t i = 0; i < period; ++i) {
        std::size_t window = 0;
        for (int b = 0; b < order; ++b) window = (window << 1) | static_cast<std::size_t>(s.bits[(i + b) % period]);
        if (window == 0 || seen[window]) distinct = false;
        seen[window] = true;
      }
      EXPECT_TRUE(distinct) << "order " << order << " seed " << seed << ": a state repeats within one period";
    }
  }
}

// Found by the signal_spec fuzz target ("prbs:amplitude=2,period=0.021e-300,order=6,seed=0"): with a bit
// period this short the bit count exceeds every integer, and Signal::at converted it to size_t
// (undefined behaviour; UBSan: "4.7619e+298 is outside the range of representable values"). The
// value must stay one of the two levels, also when the count overflows to +inf (the second spec at
// t = 1e6 s, found next).
TEST(SignalSpec, PrbsWithATinyBitPeriodStaysOnItsTwoLevels) {
  for (const char* spec : {"prbs:amplitude=2,period=0.021e-300,order=6,seed=0",
                           "prbs:amplitude=2,period=0021e-305,order=6,seed=0"}) {
    const Signal s = parse_signal_spec(spec);
    for (double t : {0.0, 1e-3, 1.0, 1e6}) {
      const double value = s.at(t);
      EXPECT_TRUE(value == 2.0 || value == -2.0) << spec << " at t = " << t << ": " << value;
    }
  }
}

// Just inside the start tolerance (1 ns) the bit count is slightly negative; that instant belongs to
// the first bit. It was converted to size_t as a negative number, which picked another bit (in a plain
// build: -1 instead of +1 here). Same conversion as above, seen while fixing it.
TEST(SignalSpec, PrbsWithinTheStartToleranceIsTheFirstBit) {
  const Signal s = parse_signal_spec("prbs:amplitude=1,period=1e-12,start=1");
  EXPECT_EQ(s.at(1.0 - 0.5e-9), s.at(1.0));
}

// Found by the signal_spec fuzz target: a chirp whose phase overflows (f0 = 0.51e308 Hz) was accepted
// and then evaluated to NaN at every instant. It is refused with a message naming the cause.
TEST(SignalSpec, ChirpWhosePhaseOverflowsIsRefused) {
  try {
    parse_signal_spec("chirp:amplitude=1,f0=0.51e308,f1=20,duration=4,start=0.21e-300,bias=0");
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("overflow"), std::string::npos) << e.what();
  }
  const Signal ok = parse_signal_spec("chirp:amplitude=1,f0=1e3,f1=2e3,duration=4");
  for (double t : {0.0, 1.0, 3.999}) EXPECT_TRUE(std::isfinite(ok.at(t)));
}

}  // namespace
