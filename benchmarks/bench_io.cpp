// Benchmarks of the log readers (issue 3: a 10⁶-row log is read in time proportional to its size;
// issue 15: a 10⁶-record WPILog, records/s).
// A simulated-log layout, five columns (time, reference, input, output, velocity) of 17-digit numbers,
// three of them requested, as `identify --time --input --output` does. The rows/s counter and the
// fitted complexity (Big-O over 10⁴…10⁶ rows) show the scaling.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "motortune/io/csv.hpp"
#include "motortune/io/wpilog.hpp"

namespace {

std::string make_log(std::size_t rows) {
  std::string text = "time,reference,input,output,velocity\n";
  text.reserve(rows * 100);
  char line[160];
  for (std::size_t k = 0; k < rows; ++k) {
    const double t = 0.001 * static_cast<double>(k);
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g\n", t, 1.0, 0.3 * t - 2.0 / 3.0,
                  0.5 * t + 1.0 / 7.0, 0.5 + 1e-3 / 3.0);
    text += line;
  }
  return text;
}

const motortune::io::CsvRequest kRequest{{"time", "input", "output"}, ""};

void BM_ParseCsv(benchmark::State& state) {
  const auto rows = static_cast<std::size_t>(state.range(0));
  const std::string text = make_log(rows);
  for (auto _ : state) {
    const motortune::io::CsvData data = motortune::io::parse_csv(text, "log.csv", kRequest);
    benchmark::DoNotOptimize(data.numeric[2].back());
  }
  state.SetComplexityN(state.range(0));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ParseCsv)->RangeMultiplier(10)->Range(10'000, 1'000'000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

// The same 10⁶ rows from a file (the reader's file path: open, read whole, parse).
void BM_ReadCsvFileMillionRows(benchmark::State& state) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "motortune_bench_io_log.csv";
  {
    std::ofstream out(path, std::ios::binary);
    out << make_log(1'000'000);
  }
  for (auto _ : state) {
    const motortune::io::CsvData data = motortune::io::read_csv(path.string(), kRequest);
    benchmark::DoNotOptimize(data.numeric[2].back());
  }
  std::filesystem::remove(path);
  state.counters["rows_per_s"] = benchmark::Counter(1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadCsvFileMillionRows)->Unit(benchmark::kMillisecond);


// A 10⁶-record WPILog (issue 15): a robot loop's voltage and position entries (doubles, alternating,
// 5·10⁵ each, 3-byte timestamps), read asking for both, as `identify log.wpilog --input --output` does.
void BM_ParseWpilogMillionRecords(benchmark::State& state) {
  constexpr std::size_t kRecords = 1'000'000;
  motortune::io::WpilogWriter writer("bench");
  const auto voltage = writer.start("/SysId/voltage", "double");
  const auto position = writer.start("/SysId/position", "double");
  for (std::size_t k = 0; k < kRecords / 2; ++k) {
    const auto t = static_cast<std::uint64_t>(1000 * k);
    writer.append_double(voltage, t, 0.3 * static_cast<double>(k) - 2.0 / 3.0);
    writer.append_double(position, t, 0.5 * static_cast<double>(k) + 1.0 / 7.0);
  }
  const std::string& bytes = writer.bytes();
  for (auto _ : state) {
    const motortune::io::WpilogData log =
        motortune::io::parse_wpilog(bytes, "bench.wpilog", {"/SysId/voltage", "/SysId/position"});
    benchmark::DoNotOptimize(log.series[1].value.back());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes.size()));
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(kRecords), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ParseWpilogMillionRecords)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
