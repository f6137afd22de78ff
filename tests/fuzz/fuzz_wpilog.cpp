// Fuzz target: the WPILog reader (io::parse_wpilog) and the join on time (io::join_on_time).
//
// Input: the bytes of a log. It is read twice: asking for the entries "/u" and "/y" (the usual answer
// is "no entry named …", a DataError), and asking for every double/float/int64 entry the first read
// listed (a successful read then holds what the reader promises: series in time order, finite values,
// record numbers within the file's count); two of them are joined on time.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "motortune/error.hpp"
#include "motortune/io/join.hpp"
#include "motortune/io/wpilog.hpp"

namespace {

using motortune::io::WpilogData;

constexpr std::size_t kMaxEntries = 8;  // entries asked for in the second read

void check(const WpilogData& log, const std::vector<std::string>& names) {
  FUZZ_CHECK(log.series.size() == names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto& s = log.series[j];
    FUZZ_CHECK(s.name == names[j]);
    FUZZ_CHECK(!s.time.empty() && s.time.size() == s.value.size() && s.time.size() == s.record.size());
    for (std::size_t i = 0; i < s.time.size(); ++i) {
      FUZZ_CHECK(std::isfinite(s.value[i]) && std::isfinite(s.time[i]) && s.time[i] >= 0.0);
      FUZZ_CHECK(s.record[i] >= 1 && s.record[i] <= log.records);
      if (i > 0) FUZZ_CHECK(s.time[i] >= s.time[i - 1]);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(bytes), size);
  std::vector<std::string> names;
  try {
    const WpilogData first = motortune::io::parse_wpilog(content, "fuzz.wpilog", {"/u", "/y"});
    check(first, {"/u", "/y"});
  } catch (const motortune::DataError&) {
  }
  // The entries a permissive read sees: ask for none, then for every numeric one.
  try {
    const WpilogData all = motortune::io::parse_wpilog(content, "fuzz.wpilog", {});
    for (const auto& entry : all.entries)
      if ((entry.type == "double" || entry.type == "float" || entry.type == "int64") && names.size() < kMaxEntries)
        names.push_back(entry.name);
  } catch (const motortune::DataError&) {
    return 0;
  }
  try {
    const WpilogData log = motortune::io::parse_wpilog(content, "fuzz.wpilog", names);
    check(log, names);
    if (log.series.size() >= 2) {
      const auto as_series = [](const motortune::io::WpilogSeries& s) {
        return motortune::io::TimeSeries{s.name, s.time, s.value, s.record};
      };
      try {
        const auto joined = motortune::io::join_on_time("fuzz.wpilog", as_series(log.series[0]), as_series(log.series[1]));
        FUZZ_CHECK(joined.numeric.size() == 3 && joined.numeric[0].size() == joined.rows());
        for (std::size_t i = 1; i < joined.rows(); ++i) FUZZ_CHECK(joined.numeric[0][i] > joined.numeric[0][i - 1]);
      } catch (const motortune::DataError&) {
      }
    }
  } catch (const motortune::DataError&) {
  }
  return 0;
}
