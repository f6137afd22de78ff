// Tests of the WPILog reader and writer (io/wpilog) and of the join on time (io/join): the spec's own
// example bytes, round trips of every supported type, the reader's refusals, and a log simulated by
// the project read back, joined and identified against the truth.
#include "motortune/io/wpilog.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "motortune/io/join.hpp"
#include "motortune/simulation.hpp"
#include <nlohmann/json.hpp>
#include "support/cli_run.hpp"
#include "support/error_message.hpp"

namespace motortune::io {
namespace {

constexpr double kRoundTripTolerance = 0.03;  // K, τ within 3 % (issue 15: "within a few %"), noise σ 2 mrad

std::string error_of(const std::string& bytes, const std::vector<std::string>& names) {
  try {
    (void)parse_wpilog(bytes, "log.wpilog", names);
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

TEST(Wpilog, ReadsTheSpecificationsExampleBytes) {
  // datalog.adoc (allwpilib wpiutil/doc, v1.0): the header with no extra string, the Start record of an
  // int64 entry "test" with id 1 at 1 s, and its record of value 3 at 1 s.
  const std::string bytes = std::string("\x57\x50\x49\x4c\x4f\x47\x00\x01\x00\x00\x00\x00", 12) +
                            std::string("\x20\x00\x1a\x40\x42\x0f\x00\x01\x00\x00\x00\x04\x00\x00\x00test"
                                        "\x05\x00\x00\x00int64\x00\x00\x00\x00", 32) +
                            std::string("\x20\x01\x08\x40\x42\x0f\x03\x00\x00\x00\x00\x00\x00\x00", 14);
  const WpilogData log = parse_wpilog(bytes, "spec.wpilog", {"test"});
  ASSERT_EQ(log.entries.size(), 1u);
  EXPECT_EQ(log.entries[0].type, "int64");
  EXPECT_EQ(log.records, 2u);
  ASSERT_EQ(log.series[0].value.size(), 1u);
  EXPECT_EQ(log.series[0].value[0], 3.0);
  EXPECT_EQ(log.series[0].time[0], 1.0);  // 1,000,000 µs
  EXPECT_EQ(log.series[0].record[0], 2u);
  // The writer emits the same bytes (fewest bytes per field, as WPILib's writer does).
  WpilogWriter writer;
  const std::uint32_t id = writer.start("test", "int64", "", 1'000'000);
  writer.append_int64(id, 1'000'000, 3);
  EXPECT_EQ(writer.bytes(), bytes);
}

TEST(Wpilog, RoundTripsDoubleFloatInt64AndSkipsOtherEntries) {
  WpilogWriter writer("motortune test");
  const auto d = writer.start("/a/double", "double", R"({"source":"test"})");
  const auto f = writer.start("/a/float", "float");
  const auto i = writer.start("/a/int", "int64");
  const auto s = writer.start("/a/text", "string");
  const auto b = writer.start("/a/flag", "boolean");
  for (std::uint64_t k = 0; k < 100; ++k) {
    const std::uint64_t t = 20'000 * k + 12'345'678'901ULL;  // 8-byte-ish timestamps
    writer.append_double(d, t, 0.1 * static_cast<double>(k) - 3.0);
    writer.append_float(f, t + 1, static_cast<float>(k) * 0.25f);
    writer.append_int64(i, t + 2, -static_cast<std::int64_t>(k) * 1'000'000'007LL);
    writer.append_raw(s, t, "hello");
    writer.append_boolean(b, t, k % 2 == 0);
  }
  writer.set_metadata(d, "{}", 1);
  const WpilogData log = parse_wpilog(writer.bytes(), "log.wpilog", {"/a/int", "/a/double", "/a/float"});
  EXPECT_EQ(log.extra_header, "motortune test");
  ASSERT_EQ(log.series.size(), 3u);
  EXPECT_EQ(log.series[0].type, "int64");
  EXPECT_EQ(log.entries[0].metadata, "{}");  // Set Metadata replaces the Start's
  EXPECT_EQ(log.entries[3].records, 100u);   // the string entry was counted, not read
  for (std::size_t k = 0; k < 100; ++k) {
    const auto kk = static_cast<double>(k);
    EXPECT_EQ(log.series[1].value[k], 0.1 * kk - 3.0);
    EXPECT_EQ(log.series[2].value[k], static_cast<double>(static_cast<float>(k) * 0.25f));
    EXPECT_EQ(log.series[0].value[k], -kk * 1'000'000'007.0);
    EXPECT_DOUBLE_EQ(log.series[1].time[k], (20'000.0 * kk + 12'345'678'901.0) * 1e-6);
  }
}

TEST(Wpilog, SortsRecordsOutOfTimeOrderAndFollowsAReusedId) {
  WpilogWriter writer;
  auto id = writer.start("/x", "double");
  writer.append_double(id, 300, 3.0);
  writer.append_double(id, 100, 1.0);
  writer.finish(id, 400);
  // The spec lets an id be reused after Finish: the writer's ids increase, so start by hand with raw.
  std::string start("\x00\x01\x00\x00\x00\x02\x00\x00\x00/x\x06\x00\x00\x00" "double\x00\x00\x00\x00", 25);
  writer.append_raw(0, 500, start);
  writer.append_double(id, 200, 2.0);
  const WpilogData log = parse_wpilog(writer.bytes(), "log.wpilog", {"/x"});
  EXPECT_EQ(log.series[0].value, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(log.series[0].record, (std::vector<std::size_t>{3u, 6u, 2u}));
}

TEST(Wpilog, RefusesBadInputNamingTheFileAndRecord) {
  WpilogWriter good;
  const auto id = good.start("/v", "double");
  good.append_double(id, 10, 1.0);
  const std::string bytes = good.bytes();
  EXPECT_NE(error_of("WPILOX\x00\x01\x00\x00\x00\x00", {"/v"}).find("log.wpilog: not a WPILib data log"),
            std::string::npos);
  EXPECT_NE(error_of("time,input\n0,1\n", {"/v"}).find("not a WPILib data log"), std::string::npos);
  EXPECT_NE(error_of(std::string("WPILOG\x00\x02\x00\x00\x00\x00", 12), {"/v"}).find("unsupported WPILog version 0x0200"),
            std::string::npos);
  EXPECT_NE(error_of("WPILOG\x00", {"/v"}).find("truncated WPILog header"), std::string::npos);
  EXPECT_NE(error_of(std::string("WPILOG\x00\x01\xff\xff\xff\xff", 12), {"/v"}).find("extra header of 4294967295 bytes overruns"),
            std::string::npos);
  // Cut inside the last record's payload and inside its header.
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() - 3), {"/v"}).find("log.wpilog: record 2 (byte offset "),
            std::string::npos);
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() - 3), {"/v"}).find("overruns the file"), std::string::npos);
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() - 10), {"/v"}).find("truncated record header"), std::string::npos);
  // A 4-byte payload size of 4 GiB: an overrun, not an allocation.
  EXPECT_NE(error_of(bytes + std::string("\x0c\x01\xff\xff\xff\xff\x00", 7), {"/v"}).find("record 3"), std::string::npos);
  EXPECT_NE(error_of(bytes, {"/w"}).find("log.wpilog: no entry named '/w'; entries: '/v' (double)"), std::string::npos);
  WpilogWriter nan;
  const auto n = nan.start("/v", "double");
  nan.append_double(n, 1, 0.0);
  nan.append_double(n, 2, std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(error_of(nan.bytes(), {"/v"}).find("record 3 (byte offset 53): non-finite value (nan) in entry '/v'"),
            std::string::npos) << error_of(nan.bytes(), {"/v"});
  WpilogWriter text;
  text.start("/s", "string");
  EXPECT_NE(error_of(text.bytes(), {"/s"}).find("entry '/s' has type 'string'; only double, float and int64"),
            std::string::npos);
  WpilogWriter orphan;
  orphan.append_double(7, 1, 1.0);
  EXPECT_NE(error_of(orphan.bytes(), {"/v"}).find("data record for entry id 7 that no Start record has opened"),
            std::string::npos);
  WpilogWriter wrong_size;
  const auto w = wrong_size.start("/v", "double");
  wrong_size.append_raw(w, 1, "abcd");
  EXPECT_NE(error_of(wrong_size.bytes(), {"/v"}).find("has a payload of 4 bytes, expected 8"), std::string::npos);
  WpilogWriter control;
  control.append_raw(0, 1, std::string("\x07\x01\x00\x00\x00", 5));
  EXPECT_NE(error_of(control.bytes(), {"/v"}).find("unknown control record type 7"), std::string::npos);
  WpilogWriter empty_entry;
  empty_entry.start("/v", "double");
  EXPECT_NE(error_of(empty_entry.bytes(), {"/v"}).find("entry '/v' has no data records"), std::string::npos);
}

TEST(Join, HoldsTheInputAtTheOutputsTimestamps) {
  TimeSeries u{"u", {0.0, 1.0, 2.0}, {10.0, 20.0, 30.0}, {1, 2, 3}};
  TimeSeries y{"y", {-1.0, 0.5, 1.0, 1.0, 2.5}, {1.0, 2.0, 3.0, 4.0, 5.0}, {4, 5, 6, 7, 8}};
  const CsvData joined = join_on_time("log", u, y);
  // -1 is before the first input: dropped. 1.0 twice: the last counts. At t = 1 the input of t = 1.
  EXPECT_EQ(joined.numeric[0], (std::vector<double>{0.5, 1.0, 2.5}));
  EXPECT_EQ(joined.numeric[1], (std::vector<double>{10.0, 20.0, 30.0}));
  EXPECT_EQ(joined.numeric[2], (std::vector<double>{2.0, 4.0, 5.0}));
  EXPECT_EQ(joined.line, (std::vector<std::size_t>{5, 7, 8}));
  TimeSeries late{"u", {10.0}, {1.0}, {1}};
  EXPECT_THROW(join_on_time("log", late, y), DataError);
}

// A known plant simulated at 1 kHz (the project's simulator), logged as a robot would: voltage at every
// 5 ms loop (double), position as int64 encoder counts at 2 ms with its own timestamps.
std::string simulated_wpilog(const PlantModel& truth, double counts_per_rad) {
  SimulationOptions options;
  options.duration = 6.0;
  options.measurement.noise_stddev = 0.002;  // [rad]
  options.measurement.seed = 5;
  const Trajectory run = simulate_open_loop(
      truth, make_staircase({2.0, -2.0, 4.0, -4.0, 6.0, -3.0, 1.5, -6.0, 3.0, -1.0, 5.0, -5.0}, 0.5), 0.001, options);
  WpilogWriter writer("motortune simulated");
  const auto voltage = writer.start("/SysId/voltage", "double");
  const auto position = writer.start("/SysId/position", "int64");
  writer.start("/DriverStation/Enabled", "boolean");
  for (std::size_t k = 0; k < run.size(); ++k) {
    const auto t_us = static_cast<std::uint64_t>(std::llround(run.time[k] * 1e6)) + 1'000'000;  // robot clock
    if (k % 5 == 0) writer.append_double(voltage, t_us, run.input[k]);
    if (k % 2 == 1) writer.append_int64(position, t_us, std::llround(run.output[k] * counts_per_rad));
  }
  return writer.bytes();
}

TEST(Wpilog, SimulatedLogReadJoinedAndIdentifiedRecoversThePlant) {
  PlantModel truth;
  truth.K = 4.9;  // the lab plant
  truth.tau = 0.085;
  truth.coulomb = 0.3;
  truth.static_friction = 0.3;
  const double counts_per_rad = 4096.0 / (2.0 * M_PI);
  const WpilogData log = parse_wpilog(simulated_wpilog(truth, counts_per_rad), "sim.wpilog",
                                      {"/SysId/voltage", "/SysId/position"});
  const auto series = [](const WpilogSeries& s) { return TimeSeries{s.name, s.time, s.value, s.record}; };
  const CsvData joined = join_on_time("sim.wpilog", series(log.series[0]), series(log.series[1]));
  Experiment e;
  e.source = "sim.wpilog";
  e.time = joined.numeric[0];
  e.input = joined.numeric[1];
  for (double counts : joined.numeric[2]) e.output.push_back(counts / counts_per_rad);
  const IdentifyResult r = identify({e}, {});
  std::printf("  WPILog round trip: K %+.2f %%  tau %+.2f %%  Vc %+.2f %%  fit %.2f %%\n",
              100.0 * (r.plant.K / truth.K - 1.0), 100.0 * (r.plant.tau / truth.tau - 1.0),
              100.0 * (r.plant.coulomb / truth.coulomb - 1.0), r.fit.nrmse_fit_percent);
  EXPECT_NEAR(r.plant.K, truth.K, kRoundTripTolerance * truth.K);
  EXPECT_NEAR(r.plant.tau, truth.tau, kRoundTripTolerance * truth.tau);
}

TEST(WpilogCli, IdentifyReadsEntriesByName) {
  PlantModel truth;
  truth.K = 4.9;
  truth.tau = 0.085;
  truth.coulomb = 0.3;
  truth.static_friction = 0.3;
  const std::filesystem::path dir = testing::scratch_dir("wpilog_cli");
  const std::filesystem::path log = dir / "sim.wpilog";
  testing::write_text(log, simulated_wpilog(truth, 4096.0 / (2.0 * M_PI)));
  const testing::CliRun run = testing::run_cli("identify '" + log.string() +
                                               "' --input /SysId/voltage --output /SysId/position "
                                               "--output-scale '2*pi/4096' -o '" + (dir / "model.json").string() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json model = nlohmann::json::parse(testing::slurp(dir / "model.json"));
  EXPECT_NEAR(model["plant"]["K"].get<double>(), truth.K, kRoundTripTolerance * truth.K) << run.out;
  EXPECT_NEAR(model["plant"]["tau"].get<double>(), truth.tau, kRoundTripTolerance * truth.tau) << run.out;
  const testing::CliRun missing = testing::run_cli("identify '" + log.string() + "' --input /SysId/volts --output /SysId/position");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no entry named '/SysId/volts'; entries: '/SysId/voltage' (double), '/SysId/position' (int64)"),
            std::string::npos) << missing.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace motortune::io
