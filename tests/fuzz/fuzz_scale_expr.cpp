// Fuzz target: the scale arithmetic (io::evaluate_expression, io::parse_scale_expression). A value is
// finite; a scale is also non-zero; the same text always gives the same value.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/scale_expr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(bytes), size);
  try {
    const double value = motortune::io::evaluate_expression(text, "--scale");
    FUZZ_CHECK(std::isfinite(value));
    FUZZ_CHECK(motortune::io::evaluate_expression(text, "--scale") == value);
  } catch (const motortune::InvalidArgument&) {
  }
  try {
    const double scale = motortune::io::parse_scale_expression(text, "--scale");
    FUZZ_CHECK(std::isfinite(scale) && scale != 0.0);
  } catch (const motortune::InvalidArgument&) {
  }
  return 0;
}
