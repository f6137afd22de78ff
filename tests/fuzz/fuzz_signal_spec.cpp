// Fuzz target: the signal language of simulate --input/--reference (io::parse_signal_spec); a parsed
// signal is evaluated on the sample grid a simulation would use.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/simulation.hpp"

namespace {

constexpr double kSampleTime = 1e-3;   // [s] simulate's default controller rate
constexpr int kSamples = 2000;         // 2 s, simulate's default duration
constexpr double kLateTimes[] = {10.0, 1e3, 1e6};  // a long run [s]

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string spec(reinterpret_cast<const char*>(bytes), size);
  motortune::Signal signal;
  try {
    signal = motortune::io::parse_signal_spec(spec);
  } catch (const motortune::InvalidArgument&) {
    return 0;
  }
  for (int k = 0; k < kSamples; ++k) FUZZ_CHECK(std::isfinite(signal.at(k * kSampleTime)));
  for (double t : kLateTimes) FUZZ_CHECK(std::isfinite(signal.at(t)));
  return 0;
}
