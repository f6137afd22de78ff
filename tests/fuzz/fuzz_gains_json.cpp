// Fuzz target: gains.json (io::parse_gains_json) and the exports of the controller it holds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/gain_export.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/pid.hpp"

namespace {

bool same_gains(const motortune::PidGains& a, const motortune::PidGains& b) {
  return a.kp == b.kp && a.ki == b.ki && a.kd == b.kd && a.Tf == b.Tf && a.Ts == b.Ts && a.u_max == b.u_max &&
         a.anti_windup == b.anti_windup && a.setpoint_weight == b.setpoint_weight &&
         a.derivative_on == b.derivative_on && a.tracking_time == b.tracking_time;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(bytes), size);
  motortune::io::GainsDocument gains;
  try {
    gains = motortune::io::parse_gains_json(text, "fuzz.gains.json");
  } catch (const motortune::DataError&) {
    return 0;
  }
  FUZZ_CHECK(std::string(motortune::pid_gains_problem(gains.controller)).empty());

  const std::string written = motortune::io::dump_json(motortune::io::gains_to_json(gains.controller));
  const motortune::io::GainsDocument again = motortune::io::parse_gains_json(written, "round-trip.gains.json");
  FUZZ_CHECK(same_gains(gains.controller, again.controller));
  (void)motortune::io::parse_json_text(motortune::io::dump_json(gains.document), "dump.json");

  // Valid gains export to every format without an error.
  for (const char* name : {"c-header", "ros2-yaml", "json"}) {
    motortune::io::ExportFormat format{};
    FUZZ_CHECK(motortune::io::parse_export_format(name, format));
    FUZZ_CHECK(!motortune::io::export_gains(gains.controller, format).empty());
  }
  return 0;
}
