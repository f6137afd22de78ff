// Fuzz target: the legacy SysId JSON reader (io::parse_sysid_json), both drivetrain sides, and the
// long-format CSV reader (io::parse_long_csv) on the same bytes read as text.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/long_csv.hpp"
#include "motortune/io/sysid_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(bytes), size);
  for (const char* side : {"left", "right"}) {
    try {
      const motortune::io::SysIdData data = motortune::io::parse_sysid_json(content, "fuzz.json", side);
      FUZZ_CHECK(!data.runs.empty());
      for (const auto& run : data.runs) {
        FUZZ_CHECK(!run.time.empty());
        FUZZ_CHECK(run.voltage.size() == run.time.size() && run.position.size() == run.time.size() &&
                   run.velocity.size() == run.time.size());
        for (std::size_t i = 0; i < run.time.size(); ++i) {
          FUZZ_CHECK(std::isfinite(run.time[i]) && std::isfinite(run.voltage[i]) && std::isfinite(run.position[i]));
          if (i > 0) FUZZ_CHECK(run.time[i] > run.time[i - 1]);
        }
      }
    } catch (const motortune::Error&) {
    }
  }
  try {
    const auto series = motortune::io::parse_long_csv(content, "fuzz.csv", {"timestamp", "key", "value", {"/u", "/y"}});
    FUZZ_CHECK(series.size() == 2);
    for (const auto& s : series) {
      FUZZ_CHECK(!s.time.empty() && s.time.size() == s.value.size() && s.time.size() == s.where.size());
      for (std::size_t i = 1; i < s.time.size(); ++i) FUZZ_CHECK(s.time[i] >= s.time[i - 1]);
    }
  } catch (const motortune::Error&) {
  }
  return 0;
}
