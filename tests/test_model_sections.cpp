// model.json's sections read typed (io/model_sections.hpp): what identify writes reads back equal, an
// absent section is an absent field, and a renamed or mistyped key is a DataError naming file and key.
#include "motortune/io/model_sections.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/error.hpp"
#include "motortune/io/identify_json.hpp"
#include "motortune/io/json_files.hpp"
#include "support/error_message.hpp"

namespace motortune {
namespace {

using nlohmann::json;

// An identification result as identify fills it, every section the writer writes non-trivially.
IdentifyResult result() {
  IdentifyResult r;
  r.plant.K = 4.9;
  r.plant.tau = 0.085;
  r.plant.coulomb = 0.31;
  r.plant.static_friction = 0.42;
  r.plant.offset = -0.02;
  r.plant.delay = 0.002;
  r.names = {"K", "tau", "coulomb", "static", "offset"};
  r.stddev = {0.01, 0.0004, 0.003, std::nan(""), 0.001};
  r.correlation = {{1, 0.5, 0.1, 0, 0}, {0.5, 1, 0.2, 0, 0}, {0.1, 0.2, 1, 0, 0}, {0, 0, 0, 1, 0}, {0, 0, 0, 0, 1}};
  r.fit = {0.0021, 98.7, 8001, 40, 0.2};
  r.iterations = 17;
  r.termination = "Function tolerance reached.";
  r.friction = FrictionModel::kStiction;
  r.output_kind = OutputKind::kVelocity;
  r.sample_time = 0.001;
  r.delay_samples = 2;
  r.sampling.rows = 8001;
  r.sampling.fitted_samples = 8001;
  r.sampling.median_interval = r.sampling.min_interval = r.sampling.max_interval = 0.001;
  r.sampling.histogram_edges = {0.001, 0.001};
  r.sampling.histogram_counts = {8000};
  r.sampling.gap_threshold = 0.005;
  Warning w;
  w.kind = WarningKind::kOther;
  w.message = "a warning";
  r.warnings = {w};
  ModelCandidate none, stiction;
  none.friction = FrictionModel::kNone;
  none.rmse = 0.01;
  none.samples = 8001;
  none.parameters = 3;
  none.bic = -70000;
  stiction.friction = FrictionModel::kStiction;
  stiction.rmse = 0.0021;
  stiction.samples = 8001;
  stiction.parameters = 5;
  stiction.bic = -98000;
  stiction.prediction_rmse = 0.003;
  r.model_choice = {{none, stiction}, FrictionModel::kStiction, "bic", "lowest BIC"};
  return r;
}

ValidationFigures validation() {
  ValidationFigures v;
  v.prediction_rmse = 0.004;
  v.prediction_nrmse_percent = 91.5;
  v.prediction_samples = 2900;
  v.prediction_segments = 3;
  v.horizon = 1.0;
  v.state_window = 0.085;
  v.fit = {0.0022, 98.1, 3000, 15, 0.2};
  v.lags = 20;
  v.outside_fraction = 0.05;
  v.ljung_box_q = 31.2;
  v.p_value = 0.052;
  v.white = true;
  v.verdict = "residuals white";
  return v;
}

// Written, dumped and parsed as a file is, then read.
io::ModelSections round_trip(const json& document) {
  return io::model_sections_from_json(io::parse_json_text(io::dump_json(document), "model.json"), "model.json");
}

TEST(ModelSections, WhatIdentifyWritesReadsBackEqual) {
  const IdentifyResult r = result();
  const ValidationFigures v = validation();
  json doc = io::identify_result_to_json(r, {}, {"log.csv"}, &v);
  MeasurementModel m;
  m.counts_per_unit = 1024 / (2 * 3.14159);
  m.quantum = 1 / m.counts_per_unit;
  m.quantum_method = "lattice";
  m.noise_stddev = 0.001;
  m.noise_method = "third differences";
  m.refresh_period = 0.02;
  doc["measurement"] = io::measurement_to_json(m);
  const io::ModelSections s = round_trip(doc);

  ASSERT_TRUE(s.identification);
  EXPECT_EQ(s.identification->friction, r.friction);
  EXPECT_EQ(s.identification->output_kind, r.output_kind);
  EXPECT_EQ(s.identification->sample_time, r.sample_time);
  EXPECT_EQ(s.identification->delay_samples, r.delay_samples);
  EXPECT_EQ(s.identification->sources, std::vector<std::string>{"log.csv"});
  ASSERT_TRUE(s.fit);
  EXPECT_EQ(s.fit->figures.rmse, r.fit.rmse);
  EXPECT_EQ(s.fit->figures.nrmse_fit_percent, r.fit.nrmse_fit_percent);
  EXPECT_EQ(s.fit->figures.samples, r.fit.samples);
  EXPECT_EQ(s.fit->figures.segments, r.fit.segments);
  EXPECT_EQ(s.fit->figures.horizon, r.fit.horizon);
  EXPECT_EQ(s.fit->iterations, r.iterations);
  EXPECT_EQ(s.fit->termination, r.termination);
  EXPECT_EQ(s.plant_written.at("K"), r.plant.K);
  EXPECT_EQ(s.plant_written.at("static"), r.plant.static_friction);
  EXPECT_TRUE(std::isnan(s.plant_written.at("u_max")));  // no saturation: written null
  ASSERT_TRUE(s.stddev_written);
  ASSERT_TRUE(s.stddev);
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    if (std::isnan(r.stddev[i])) {
      EXPECT_TRUE(std::isnan(s.stddev->at(r.names[i])));
    } else {
      EXPECT_EQ(s.stddev->at(r.names[i]), r.stddev[i]);
    }
  }
  ASSERT_TRUE(s.correlation);
  EXPECT_EQ(s.correlation->names, r.names);
  EXPECT_EQ(s.correlation->matrix, r.correlation);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].message, "a warning");
  ASSERT_TRUE(s.measurement);
  EXPECT_EQ(s.measurement->counts_per_unit, m.counts_per_unit);
  EXPECT_EQ(s.measurement->quantum, m.quantum);
  EXPECT_EQ(s.measurement->quantum_method, m.quantum_method);
  EXPECT_EQ(s.measurement->noise_stddev, m.noise_stddev);
  EXPECT_EQ(s.measurement->noise_method, m.noise_method);
  EXPECT_EQ(s.measurement->refresh_period, m.refresh_period);
  EXPECT_TRUE(std::isnan(s.measurement->velocity_lag));
  ASSERT_TRUE(s.sampling);
  EXPECT_EQ(s.sampling->rows, r.sampling.rows);
  EXPECT_EQ(s.sampling->histogram_counts, r.sampling.histogram_counts);
  ASSERT_TRUE(s.validation);
  EXPECT_TRUE(s.validation->open_loop);
  const ValidationFigures& back = s.validation->figures;
  EXPECT_EQ(back.prediction_rmse, v.prediction_rmse);
  EXPECT_EQ(back.prediction_nrmse_percent, v.prediction_nrmse_percent);
  EXPECT_EQ(back.prediction_samples, v.prediction_samples);
  EXPECT_EQ(back.prediction_segments, v.prediction_segments);
  EXPECT_EQ(back.horizon, v.horizon);
  EXPECT_EQ(back.state_window, v.state_window);
  EXPECT_EQ(back.fit.rmse, v.fit.rmse);
  EXPECT_EQ(back.fit.nrmse_fit_percent, v.fit.nrmse_fit_percent);
  EXPECT_EQ(back.fit.samples, v.fit.samples);
  EXPECT_EQ(back.fit.segments, v.fit.segments);
  EXPECT_EQ(back.fit.horizon, v.fit.horizon);
  EXPECT_EQ(back.lags, v.lags);
  EXPECT_EQ(back.outside_fraction, v.outside_fraction);
  EXPECT_EQ(back.ljung_box_q, v.ljung_box_q);
  EXPECT_EQ(back.p_value, v.p_value);
  EXPECT_EQ(back.white, v.white);
  EXPECT_EQ(back.verdict, v.verdict);
  ASSERT_TRUE(s.model_choice);
  ASSERT_EQ(s.model_choice->candidates.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const ModelCandidate& a = r.model_choice.candidates[i];
    const ModelCandidate& b = s.model_choice->candidates[i];
    EXPECT_EQ(b.friction, a.friction);
    EXPECT_EQ(b.rmse, a.rmse);
    EXPECT_EQ(b.samples, a.samples);
    EXPECT_EQ(b.parameters, a.parameters);
    EXPECT_EQ(b.bic, a.bic);
    EXPECT_EQ(std::isnan(b.prediction_rmse), std::isnan(a.prediction_rmse));
    if (!std::isnan(a.prediction_rmse)) {
      EXPECT_EQ(b.prediction_rmse, a.prediction_rmse);
    }
    EXPECT_EQ(b.from_subset, a.from_subset);
  }
  EXPECT_EQ(s.model_choice->chosen, r.model_choice.chosen);
  EXPECT_EQ(s.model_choice->criterion, r.model_choice.criterion);
  EXPECT_EQ(s.model_choice->reason, r.model_choice.reason);
  EXPECT_TRUE(s.given_written);
}

TEST(ModelSections, ModelChoiceWriterRoundTrips) {
  const ModelChoice c = result().model_choice;
  const json doc = {{"plant", {{"K", 1}, {"tau", 1}}}, {"model_choice", io::model_choice_to_json(c)}};
  const io::ModelSections s = round_trip(doc);
  ASSERT_TRUE(s.model_choice);
  EXPECT_EQ(io::model_choice_to_json(*s.model_choice).dump(), io::model_choice_to_json(c).dump());
}

TEST(ModelSections, AbsentSectionsAreAbsentFields) {
  const io::ModelSections s = round_trip(io::model_to_json(PlantModel{}));
  EXPECT_FALSE(s.identification);
  EXPECT_FALSE(s.fit);
  EXPECT_FALSE(s.stddev_written);
  EXPECT_FALSE(s.correlation);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_FALSE(s.measurement);
  EXPECT_FALSE(s.sampling);
  EXPECT_FALSE(s.validation);
  EXPECT_FALSE(s.model_choice);
  EXPECT_FALSE(s.given_written);
  EXPECT_EQ(s.plant_written.count("K"), 1u);
}

TEST(ModelSections, OlderValidationFormReads) {
  json doc = io::model_to_json(PlantModel{});
  doc["validation"] = {{"rmse", 0.003}, {"nrmse_fit_percent", 97.0}};
  const io::ModelSections s = round_trip(doc);
  ASSERT_TRUE(s.validation);
  EXPECT_FALSE(s.validation->open_loop);
  EXPECT_EQ(s.validation->figures.fit.rmse, 0.003);
}

// The error names the file and the key, so a renamed key is found, not shown as "—".
void expect_error(const json& doc, const std::string& key) {
  const std::string message = testing::data_error_message([&] { io::model_sections_from_json(doc, "m.json"); });
  EXPECT_NE(message.find("m.json: " + key + ":"), std::string::npos) << key << ": " << message;
}

TEST(ModelSections, RenamedOrMistypedKeyNamesFileAndKey) {
  const ValidationFigures v = validation();
  const json good = io::identify_result_to_json(result(), {}, {"log.csv"}, &v);
  json d = good;
  d["fit"].erase("rmse");
  d["fit"]["rmse_"] = 0.1;
  expect_error(d, "fit.rmse");
  d = good;
  d["validation"]["lags"] = "20";
  expect_error(d, "validation.lags");
  d = good;
  d["identification"]["output_kind"] = "angle";
  expect_error(d, "identification.output_kind");
  d = good;
  d["correlation"]["matrix"][0][1] = "0.5";
  expect_error(d, "correlation.matrix");
  d = good;
  d["model_choice"]["candidates"][1].erase("bic");
  expect_error(d, "model_choice.candidates[1].bic");
  d = good;
  d["stddev"]["K"] = "0.01";
  expect_error(d, "stddev.K");
  d = good;
  d["measurement"] = {{"quantum", 0}};
  expect_error(d, "measurement.counts_per_unit");
  d = good;
  d["fit"] = 3;
  expect_error(d, "fit");
}

}  // namespace
}  // namespace motortune
