// Tests of model.json / gains.json reading and writing (src/io/json_files.cpp).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include <unistd.h>

#include "motortune/error.hpp"
#include "support/error_message.hpp"
#include "motortune/io/files.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"

namespace {

namespace fs = std::filesystem;
using motortune::AntiWindup;
using motortune::DataError;
using motortune::DerivativeOn;
using motortune::PidGains;
using motortune::PlantModel;
using motortune::io::dump_json;
using motortune::io::gains_to_json;
using motortune::io::model_to_json;
using motortune::io::parse_gains_json;
using motortune::io::parse_model_json;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

using motortune::testing::data_error_message;

std::string model_error(const std::string& text) {
  return data_error_message([&] { parse_model_json(text, "model.json"); });
}
std::string gains_error(const std::string& text) {
  return data_error_message([&] { parse_gains_json(text, "gains.json"); });
}

/// A model.json text with the plant object `plant` (JSON object body without braces).
std::string model_text(const std::string& plant) {
  return "{\"format\": \"motortune.model/1\", \"plant\": {" + plant + "}}";
}
std::string gains_text(const std::string& controller) {
  return "{\"format\": \"motortune.gains/1\", \"controller\": {" + controller + "}}";
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(ModelJson, RoundTripsBitForBit) {
  // Seeded property test over the whole valid domain, with awkward decimal expansions.
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    PlantModel m;
    m.K = std::exp(20.0 * (unit(engine) - 0.5));  // (K > 0: the plant's sign convention)
    m.tau = std::exp(10.0 * (unit(engine) - 0.8));
    m.coulomb = trial % 5 == 0 ? 0.0 : unit(engine) / 3.0;
    m.static_friction = m.coulomb + unit(engine) * 1e-3;
    m.offset = unit(engine) - 0.5;
    m.delay = trial % 3 == 0 ? 0.0 : unit(engine) * 0.02;
    m.u_max = trial % 4 == 0 ? kInf : 12.0 * unit(engine) + 1e-9;
    m.counts_per_unit = trial % 2 ? 0.0 : 2048.0 / (2.0 * 3.141592653589793);
    const motortune::io::Units units{"%", "deg", "ms"};
    const std::string text = dump_json(model_to_json(m, units));
    const auto back = parse_model_json(text, "model.json");
    ASSERT_TRUE(same_bits(back.plant.K, m.K)) << text;
    ASSERT_TRUE(same_bits(back.plant.tau, m.tau)) << text;
    ASSERT_TRUE(same_bits(back.plant.coulomb, m.coulomb)) << text;
    ASSERT_TRUE(same_bits(back.plant.static_friction, m.static_friction)) << text;
    ASSERT_TRUE(same_bits(back.plant.offset, m.offset)) << text;
    ASSERT_TRUE(same_bits(back.plant.delay, m.delay)) << text;
    ASSERT_TRUE(same_bits(back.plant.u_max, m.u_max)) << text;
    ASSERT_TRUE(same_bits(back.plant.counts_per_unit, m.counts_per_unit)) << text;
    ASSERT_EQ(back.units.input, "%");
    ASSERT_EQ(back.units.output, "deg");
    ASSERT_EQ(back.units.time, "ms");
  }
}

TEST(ModelJson, WritesTheDocumentedKeys) {
  PlantModel m;  // lab report plant: K 4.9, tau 0.085, no saturation
  const json j = model_to_json(m);
  EXPECT_EQ(j["format"], "motortune.model/1");
  EXPECT_EQ(j["plant"]["K"], 4.9);
  EXPECT_EQ(j["plant"]["tau"], 0.085);
  EXPECT_TRUE(j["plant"]["u_max"].is_null());
  EXPECT_EQ(j["plant"]["static"], 0.0);
  EXPECT_EQ(j["units"], (json{{"input", "V"}, {"output", "rad"}, {"time", "s"}}));
}

TEST(ModelJson, InputUnitRoundTripsAndStatesTheParameterUnits) {
  // A current or torque drive (issue #13 item 5): the unit comes back as written, and K is per input-second.
  for (const auto& [input, k_unit] : {std::pair<const char*, const char*>{"A", "rad/(A*s)"}, {"Nm", "rad/(Nm*s)"},
                                      {"V", "rad/(V*s)"}}) {
    const json j = model_to_json(PlantModel{}, motortune::io::Units{input, "rad", "s"});
    EXPECT_EQ(j["parameter_units"]["K"], k_unit);
    EXPECT_EQ(j["parameter_units"]["coulomb"], input);
    EXPECT_EQ(j["parameter_units"]["u_max"], input);
    EXPECT_EQ(j["parameter_units"]["tau"], "s");
    EXPECT_EQ(parse_model_json(dump_json(j), "model.json").units.input, input);
  }
}

TEST(ModelJson, OnlyKAndTauAreRequired) {
  const auto doc = parse_model_json(model_text("\"K\": 4.9, \"tau\": 0.085"), "model.json");
  EXPECT_EQ(doc.plant.K, 4.9);
  EXPECT_EQ(doc.plant.tau, 0.085);
  EXPECT_EQ(doc.plant.coulomb, 0.0);
  EXPECT_EQ(doc.plant.static_friction, 0.0);
  EXPECT_EQ(doc.plant.offset, 0.0);
  EXPECT_EQ(doc.plant.delay, 0.0);
  EXPECT_EQ(doc.plant.u_max, kInf);
  EXPECT_EQ(doc.plant.counts_per_unit, 0.0);
  EXPECT_EQ(doc.units.input, "V");
  EXPECT_EQ(doc.units.output, "rad");
  EXPECT_EQ(doc.units.time, "s");
}

TEST(ModelJson, StaticFrictionDefaultsToCoulomb) {
  const auto doc = parse_model_json(model_text("\"K\": 4.9, \"tau\": 0.085, \"coulomb\": 0.7"), "model.json");
  EXPECT_EQ(doc.plant.static_friction, 0.7);
}

TEST(ModelJson, NullUmaxMeansNoLimitAndIntegersAreNumbers) {
  const auto doc = parse_model_json(model_text("\"K\": 5, \"tau\": 1, \"u_max\": null"), "model.json");
  EXPECT_EQ(doc.plant.K, 5.0);
  EXPECT_EQ(doc.plant.u_max, kInf);
  EXPECT_EQ(parse_model_json(model_text("\"K\": 5, \"tau\": 1, \"u_max\": 12"), "m").plant.u_max, 12.0);
}

TEST(ModelJson, KeepsUnknownKeysInTheDocument) {
  const std::string text =
      "{\"format\": \"motortune.model/1\", \"plant\": {\"K\": 4.9, \"tau\": 0.085}, \"fit\": {\"rmse\": 0.01}}";
  const auto doc = parse_model_json(text, "model.json");
  EXPECT_EQ(doc.document["fit"]["rmse"], 0.01);
}

TEST(ModelJson, RejectsInvalidJsonWithLineAndColumn) {
  const std::string text = "{\n  \"format\": \"motortune.model/1\",\n  \"plant\": {\"K\": 4.9,, }\n}";
  const std::string message = model_error(text);
  // The second ',' of line 3 is its 22nd character.
  EXPECT_EQ(message.rfind("model.json:3:22: invalid JSON: syntax error while parsing object key", 0), 0u)
      << message;
  const std::string truncated = model_error("{\"format\": ");
  EXPECT_EQ(truncated.rfind("model.json:1:12: invalid JSON: ", 0), 0u) << truncated;
}

TEST(ModelJson, RejectsTopLevelThatIsNotAnObject) {
  EXPECT_EQ(model_error("[1, 2]"), "model.json: the top level must be a JSON object, found an array");
}

TEST(ModelJson, RejectsMissingFormat) {
  EXPECT_EQ(model_error("{\"plant\": {\"K\": 4.9, \"tau\": 0.085}}"),
            "model.json: format: missing; expected \"format\": \"motortune.model/1\"");
  EXPECT_EQ(model_error("{\"format\": 1}"),
            "model.json: format: must be a string, found a number; expected 'motortune.model/1'");
}

TEST(ModelJson, RejectsGainsFileNamingBothFormats) {
  const std::string gains = dump_json(gains_to_json(PidGains{}));
  EXPECT_EQ(model_error(gains), "model.json: format is 'motortune.gains/1', expected 'motortune.model/1'");
  const std::string model = dump_json(model_to_json(PlantModel{}));
  EXPECT_EQ(gains_error(model), "gains.json: format is 'motortune.model/1', expected 'motortune.gains/1'");
}

TEST(ModelJson, RejectsMissingOrMistypedPlant) {
  EXPECT_EQ(model_error("{\"format\": \"motortune.model/1\"}"),
            "model.json: plant: missing (an object with K, tau, …)");
  EXPECT_EQ(model_error("{\"format\": \"motortune.model/1\", \"plant\": 3}"),
            "model.json: plant: must be an object, found a number");
}

TEST(ModelJson, RejectsMissingRequiredKey) {
  EXPECT_EQ(model_error(model_text("\"K\": 4.9")), "model.json: plant.tau: missing (a required number)");
  EXPECT_EQ(model_error(model_text("\"tau\": 0.085")), "model.json: plant.K: missing (a required number)");
}

TEST(ModelJson, RejectsStringWhereNumberIsExpected) {
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": \"0.085\"")),
            "model.json: plant.tau: must be a number, found a string \"0.085\"");
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": 0.085, \"delay\": null")),
            "model.json: plant.delay: must be a number, found null");
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": 0.085, \"u_max\": true")),
            "model.json: plant.u_max: must be a number, found a boolean");
}

TEST(ModelJson, RejectsNonFiniteNumbers) {
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": 1e999")),
            "model.json:1:60: number '1e999' is not a finite double (out of range)");
  // JSON has no NaN literal; a writer that printed one produced invalid JSON.
  const std::string nan = model_error(model_text("\"K\": NaN, \"tau\": 1"));
  EXPECT_NE(nan.find("invalid JSON"), std::string::npos) << nan;
}

TEST(ModelJson, RejectsPhysicallyInvalidValuesNamingTheKey) {
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": -0.085")), "model.json: plant.tau: must be finite and > 0");
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": 0.085, \"coulomb\": 0.5, \"static\": 0.2")),
            "model.json: plant.static: must be >= coulomb (Karnopp model: Vs >= Vc)");
  EXPECT_EQ(model_error(model_text("\"K\": 4.9, \"tau\": 0.085, \"u_max\": 0")),
            "model.json: plant.u_max: must be > 0 (or absent for no limit)");
}

TEST(ModelJson, RejectsMistypedUnits) {
  const std::string text =
      "{\"format\": \"motortune.model/1\", \"plant\": {\"K\": 1, \"tau\": 1}, \"units\": {\"input\": 12}}";
  EXPECT_EQ(model_error(text), "model.json: units.input: must be a string, found a number");
}

TEST(GainsJson, RoundTripsBitForBit) {
  std::mt19937_64 engine(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const AntiWindup modes[] = {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation};
  for (int trial = 0; trial < 300; ++trial) {
    PidGains g;
    g.kp = 10.0 * unit(engine);
    g.ki = trial % 4 == 0 ? 0.0 : 20.0 * unit(engine);
    g.kd = 0.3 * unit(engine) - 0.01;
    g.Tf = trial % 3 == 0 ? 0.0 : unit(engine) * 0.01;
    g.Ts = 1e-4 + unit(engine) * 0.01;
    g.u_max = trial % 2 ? kInf : 12.0 * unit(engine) + 0.1;
    g.anti_windup = modes[trial % 3];
    g.setpoint_weight = unit(engine);
    g.derivative_on = trial % 2 ? DerivativeOn::kMeasurement : DerivativeOn::kError;
    g.tracking_time = trial % 5 == 0 ? 0.0 : unit(engine);
    const std::string text = dump_json(gains_to_json(g));
    const PidGains back = parse_gains_json(text, "gains.json").controller;
    ASSERT_TRUE(same_bits(back.kp, g.kp)) << text;
    ASSERT_TRUE(same_bits(back.ki, g.ki)) << text;
    ASSERT_TRUE(same_bits(back.kd, g.kd)) << text;
    ASSERT_TRUE(same_bits(back.Tf, g.Tf)) << text;
    ASSERT_TRUE(same_bits(back.Ts, g.Ts)) << text;
    ASSERT_TRUE(same_bits(back.u_max, g.u_max)) << text;
    ASSERT_EQ(back.anti_windup, g.anti_windup) << text;
    ASSERT_TRUE(same_bits(back.setpoint_weight, g.setpoint_weight)) << text;
    ASSERT_EQ(back.derivative_on, g.derivative_on) << text;
    ASSERT_TRUE(same_bits(back.tracking_time, g.tracking_time)) << text;
  }
}

TEST(GainsJson, OptionalKeysTakePidGainsDefaults) {
  // Lab report PD design (zeta 0.8, wn 10): kp 1.735, kd 0.0735.
  const auto doc = parse_gains_json(gains_text("\"kp\": 1.735, \"ki\": 0, \"kd\": 0.0735, \"Ts\": 0.002"), "g");
  const PidGains defaults;
  EXPECT_EQ(doc.controller.kp, 1.735);
  EXPECT_EQ(doc.controller.ki, 0.0);
  EXPECT_EQ(doc.controller.kd, 0.0735);
  EXPECT_EQ(doc.controller.Ts, 0.002);
  EXPECT_EQ(doc.controller.Tf, defaults.Tf);
  EXPECT_EQ(doc.controller.u_max, defaults.u_max);
  EXPECT_EQ(doc.controller.anti_windup, defaults.anti_windup);
  EXPECT_EQ(doc.controller.setpoint_weight, defaults.setpoint_weight);
  EXPECT_EQ(doc.controller.derivative_on, defaults.derivative_on);
  EXPECT_EQ(doc.controller.tracking_time, defaults.tracking_time);
}

TEST(GainsJson, ReadsModeNames) {
  const auto doc = parse_gains_json(
      gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001, \"anti_windup\": \"back-calculation\", "
                 "\"derivative_on\": \"error\", \"u_max\": 12"),
      "g");
  EXPECT_EQ(doc.controller.anti_windup, AntiWindup::kBackCalculation);
  EXPECT_EQ(doc.controller.derivative_on, DerivativeOn::kError);
  EXPECT_EQ(doc.controller.u_max, 12.0);
}

TEST(GainsJson, RejectsMissingRequiredKey) {
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0")),
            "gains.json: controller.Ts: missing (a required number)");
  EXPECT_EQ(gains_error("{\"format\": \"motortune.gains/1\"}"),
            "gains.json: controller: missing (an object with kp, ki, kd, Ts, …)");
}

TEST(GainsJson, RejectsWrongTypesAndNames) {
  EXPECT_EQ(gains_error(gains_text("\"kp\": \"3\", \"ki\": 1, \"kd\": 0, \"Ts\": 0.001")),
            "gains.json: controller.kp: must be a number, found a string \"3\"");
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001, \"anti_windup\": \"clamp\"")),
            "gains.json: controller.anti_windup: unknown mode 'clamp'; expected none, clamping or back-calculation");
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001, \"anti_windup\": 1")),
            "gains.json: controller.anti_windup: must be a string, found a number");
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001, \"derivative_on\": \"y\"")),
            "gains.json: controller.derivative_on: unknown signal 'y'; expected measurement or error");
}

TEST(GainsJson, RejectsInvalidValuesNamingTheKey) {
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0")),
            "gains.json: controller.Ts: must be finite and > 0");
  EXPECT_EQ(gains_error(gains_text("\"kp\": 1, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001, \"Tf\": -1")),
            "gains.json: controller.Tf: must be finite and >= 0");
  EXPECT_EQ(gains_error(gains_text("\"kp\": -1e400, \"ki\": 1, \"kd\": 0, \"Ts\": 0.001")),
            "gains.json:1:54: number '-1e400' is not a finite double (out of range)");
}

TEST(DumpJson, IndentsByTwoWritesNullForNonFiniteAndEndsWithNewline) {
  const json value = {{"a", 1}, {"b", {std::nan(""), kInf, -kInf, 0.5}}};
  EXPECT_EQ(dump_json(value), "{\n  \"a\": 1,\n  \"b\": [\n    null,\n    null,\n    null,\n    0.5\n  ]\n}\n");
}

TEST(JsonFiles, ReadsFilesWrittenAtomically) {
  const fs::path folder = fs::temp_directory_path() / ("motortune_json_test_" + std::to_string(::getpid()));
  fs::create_directories(folder);
  const std::string model_path = (folder / "model.json").string();
  const std::string gains_path = (folder / "gains.json").string();
  PlantModel m;
  m.u_max = 12.0;
  PidGains g;
  g.kp = 4.215;  // lab report PID, (zeta 0.6, wn 15, p0 1)
  g.ki = 3.903;
  g.kd = 0.1255;
  motortune::io::write_file_atomic(model_path, dump_json(model_to_json(m)));
  motortune::io::write_file_atomic(gains_path, dump_json(gains_to_json(g)));
  EXPECT_EQ(motortune::io::read_model_file(model_path).plant.u_max, 12.0);
  EXPECT_EQ(motortune::io::read_gains_file(gains_path).controller.ki, 3.903);
  const std::string missing = (folder / "none.json").string();
  EXPECT_EQ(data_error_message([&] { motortune::io::read_model_file(missing); }),
            missing + ": cannot open: No such file or directory");
  const std::string wrong = data_error_message([&] { motortune::io::read_model_file(gains_path); });
  EXPECT_EQ(wrong, gains_path + ": format is 'motortune.gains/1', expected 'motortune.model/1'");
  fs::remove_all(folder);
}

// --- model.json written by identify: fit window, given parameters, sampling (issue 15) -------------

motortune::IdentifyResult windowed_result() {
  motortune::IdentifyResult r;
  r.status = motortune::IdentifyStatus::kConverged;
  r.plant.K = 4.9;
  r.plant.tau = 0.085;
  r.plant.u_max = 12.0;
  r.names = {"K", "tau"};
  r.values = {4.9, 0.085};
  r.stddev = {0.01, 0.001};
  r.correlation = {{1.0, 0.5}, {0.5, 1.0}};
  r.window_start = 0.5;
  r.window_end = 3.25;
  r.given = {"u_max", "delay"};
  motortune::SamplingSummary& s = r.sampling;
  s.rows = 900;
  s.fitted_samples = 700;
  s.median_interval = 4e-4;
  s.min_interval = 2.3e-4;
  s.max_interval = 0.015;
  s.histogram_edges = {2.3e-4, 1e-3, 4e-3, 0.015};
  s.histogram_counts = {600, 50, 249};
  s.gap_threshold = 0.17;
  s.gaps = 3;
  s.refresh_period = 0.02;
  return r;
}

TEST(ModelJson, FitWindowGivenAndSamplingRoundTrip) {
  const motortune::IdentifyResult r = windowed_result();
  const std::string text = dump_json(motortune::io::identify_result_to_json(r, {}, {"log.csv"}));
  const motortune::io::ModelDocument m = parse_model_json(text, "model.json");
  EXPECT_EQ(m.fit_window_start, 0.5);
  EXPECT_EQ(m.fit_window_end, 3.25);
  EXPECT_EQ(m.given, (std::vector<std::string>{"u_max", "delay"}));
  motortune::SamplingSummary s;
  ASSERT_TRUE(motortune::io::sampling_from_json(m.document, "model.json", s));
  EXPECT_EQ(s.rows, 900u);
  EXPECT_EQ(s.fitted_samples, 700u);
  EXPECT_EQ(s.median_interval, 4e-4);
  EXPECT_EQ(s.min_interval, 2.3e-4);
  EXPECT_EQ(s.max_interval, 0.015);
  EXPECT_EQ(s.histogram_edges, r.sampling.histogram_edges);
  EXPECT_EQ(s.histogram_counts, r.sampling.histogram_counts);
  EXPECT_EQ(s.gap_threshold, 0.17);
  EXPECT_EQ(s.gaps, 3u);
  EXPECT_EQ(s.refresh_period, 0.02);
}

TEST(ModelJson, WholeLogFitHasANullWindowAndOpenSidesAreNull) {
  motortune::IdentifyResult r = windowed_result();
  r.window_start = -kInf;
  r.window_end = kInf;
  r.sampling.refresh_period = std::nan("");
  json doc = motortune::io::identify_result_to_json(r, {}, {"log.csv"});
  EXPECT_TRUE(doc["fit_window"].is_null());
  motortune::io::ModelDocument m = parse_model_json(dump_json(doc), "model.json");
  EXPECT_EQ(m.fit_window_start, -kInf);
  EXPECT_EQ(m.fit_window_end, kInf);
  motortune::SamplingSummary s;
  ASSERT_TRUE(motortune::io::sampling_from_json(m.document, "model.json", s));
  EXPECT_TRUE(std::isnan(s.refresh_period));
  r.window_end = 2.0;  // --window can only give both, IdentifyOptions one
  doc = motortune::io::identify_result_to_json(r, {}, {"log.csv"});
  EXPECT_TRUE(doc["fit_window"]["start"].is_null());
  m = parse_model_json(dump_json(doc), "model.json");
  EXPECT_EQ(m.fit_window_start, -kInf);
  EXPECT_EQ(m.fit_window_end, 2.0);
  // A file from before the keys: whole log, nothing given, no sampling section.
  m = parse_model_json(R"({"format": "motortune.model/1", "plant": {"K": 1, "tau": 0.1}})", "model.json");
  EXPECT_EQ(m.fit_window_start, -kInf);
  EXPECT_TRUE(m.given.empty());
  EXPECT_FALSE(motortune::io::sampling_from_json(m.document, "model.json", s));
}

TEST(ModelJson, RejectsABadFitWindowGivenOrSamplingNamingTheKey) {
  const std::string head = R"({"format": "motortune.model/1", "plant": {"K": 1, "tau": 0.1}, )";
  EXPECT_EQ(model_error(head + R"("fit_window": [0, 1]})"), "model.json: fit_window: must be an object, found an array");
  EXPECT_EQ(model_error(head + R"("fit_window": {"start": "0"}})"), "model.json: fit_window.start: must be a number, found a string \"0\"");
  EXPECT_EQ(model_error(head + R"("fit_window": {"start": 2, "end": 1}})"), "model.json: fit_window.end: must be after fit_window.start");
  EXPECT_EQ(model_error(head + R"("given": "u_max"})"), "model.json: given: must be an array of plant keys, found a string");
  EXPECT_EQ(model_error(head + R"("given": ["u_max", "gain"]})"),
            "model.json: given: \"gain\" is not a plant key (K, tau, coulomb, static, offset, delay, u_max)");
  const auto sampling_error = [&](const std::string& section) {
    motortune::SamplingSummary s;
    const json doc = json::parse(head + R"("sampling": )" + section + "}");
    return data_error_message([&] { motortune::io::sampling_from_json(doc, "model.json", s); });
  };
  EXPECT_EQ(sampling_error(R"({"gaps": -1})"), "model.json: sampling.gaps: must be a whole number >= 0");
  EXPECT_EQ(sampling_error(R"({"median_interval": "1 ms"})"), "model.json: sampling.median_interval: must be a number >= 0");
  EXPECT_EQ(sampling_error(R"({"histogram": {"edges": [1, 2], "counts": [1, 2]}})"),
            "model.json: sampling.histogram.edges: must have one more entry than histogram.counts");
  EXPECT_EQ(sampling_error(R"({"histogram": {"edges": [2, 1], "counts": [1]}})"),
            "model.json: sampling.histogram.edges: must be non-decreasing finite numbers");
}

}  // namespace
