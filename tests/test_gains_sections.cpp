// gains.json's sections read typed (io/gains_sections.hpp): what tune writes reads back equal, an absent
// section is an absent field, and a renamed or mistyped key is a DataError naming file and key.
#include "motortune/io/gains_sections.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/tune_json.hpp"
#include "motortune/tune.hpp"
#include "support/error_message.hpp"

namespace motortune {
namespace {

using nlohmann::json;

TuneMetrics metrics(double overshoot, double settling) {
  TuneMetrics m;
  m.overshoot_percent = overshoot;
  m.rise_time = 0.05;
  m.settling_time = settling;
  m.steady_state_error = 0.001;
  m.iae = 0.02;
  m.max_abs_input = 11.5;
  m.hunting = true;
  m.noise_figures = true;
  m.input_noise = 0.21;
  m.hold_input_stddev = 0.25;
  m.hold_total_variation = 40.0;
  m.hold_rail_fraction = 0.002;
  m.disturbance_run = true;
  m.disturbance_peak = 0.03;
  m.recovery_time = 0.12;
  return m;
}

// A tuning result as tune fills it, with every section the writer writes.
TuneResult result() {
  TuneResult r;
  r.satisfied = false;
  r.gains.kp = 28.4;
  r.gains.ki = 3.1;
  r.gains.kd = 0.7;
  r.gains.Ts = 0.001;
  r.cost = 1.25;
  r.evaluations = 3;
  r.history = {3.0, std::nan(""), 1.25};
  r.metrics = metrics(4.2, 0.28);
  r.margins.gain_margin = 3.5;
  r.margins.phase_margin = 51.0;
  r.margins.crossover = 40.0;
  r.margins.phase_crossover = std::numeric_limits<double>::infinity();  // written null
  r.margins.ms = 1.45;
  r.requirements = {{"overshoot", "%", 3.0, 4.2, 1.2, false}, {"settling_time", "s", 0.3, 0.28, 0.0, true}};
  Baseline lab;
  lab.name = "lab PD";
  lab.gains.kp = 1.7;
  lab.gains.kd = 0.07;
  lab.metrics = metrics(9.0, 0.5);
  lab.score.satisfied = false;
  Baseline none;
  none.name = "not applicable";
  none.applicable = false;
  none.note = "no integrator";
  r.baselines = {lab, none};
  SetMember member;
  member.name = "K +, tau + + delay + lag";
  member.plant.K = 5.88;
  member.plant.tau = 0.102;
  member.plant.delay = 0.002;
  member.path.actuator_lag = 0.001;
  member.metrics = metrics(7.25, 0.4);
  member.requirements = {{"overshoot", "%", 3.0, 7.25, 4.25, false}};
  member.satisfied = false;
  r.uncertainty_set = {member};
  r.bound_notes = {"kd ended on its upper bound"};
  r.robust_plants = 8;
  r.robust_fraction = 0.875;
  return r;
}

io::GainsSections round_trip(const json& document) {
  return io::gains_sections_from_json(io::parse_json_text(io::dump_json(document), "gains.json"), "gains.json");
}

void expect_figures(const io::StepFigures& f, const TuneMetrics& m) {
  EXPECT_EQ(f.overshoot, m.overshoot_percent);
  EXPECT_EQ(f.rise_time, m.rise_time);
  EXPECT_EQ(f.settling_time, m.settling_time);
  EXPECT_EQ(f.steady_state_error, m.steady_state_error);
  EXPECT_EQ(f.iae, m.iae);
  EXPECT_EQ(f.max_abs_input, m.max_abs_input);
  EXPECT_EQ(f.hunting, m.hunting);
  ASSERT_TRUE(f.standstill);
  EXPECT_EQ(f.standstill->input_noise_predicted, m.input_noise);
  EXPECT_EQ(f.standstill->input_stddev, m.hold_input_stddev);
  EXPECT_EQ(f.standstill->input_total_variation, m.hold_total_variation);
  EXPECT_EQ(f.standstill->rail_fraction, m.hold_rail_fraction);
  EXPECT_TRUE(f.disturbance_run);
  EXPECT_EQ(f.disturbance_peak, m.disturbance_peak);
  EXPECT_EQ(f.disturbance_recovery_time, m.recovery_time);
}

TEST(GainsSections, WhatTuneWritesReadsBackEqual) {
  const TuneResult r = result();
  TuneSpec spec;
  spec.max_input_noise = 0.48;
  spec.noise_stddev = 0.001;
  spec.max_settling_time = 0.3;
  TuneOptions options;
  const io::GainsSections g = round_trip(io::tune_result_to_json(r, spec, options));
  ASSERT_TRUE(g.satisfied);
  EXPECT_EQ(*g.satisfied, r.satisfied);
  EXPECT_EQ(g.notes, r.bound_notes);
  ASSERT_TRUE(g.metrics);
  expect_figures(*g.metrics, r.metrics);
  ASSERT_TRUE(g.margins);
  EXPECT_EQ(g.margins->gain_margin, r.margins.gain_margin);
  EXPECT_EQ(g.margins->phase_margin, r.margins.phase_margin);
  EXPECT_EQ(g.margins->crossover, r.margins.crossover);
  EXPECT_TRUE(std::isnan(g.margins->phase_crossover));  // ∞ is written null
  EXPECT_EQ(g.margins->ms, r.margins.ms);
  ASSERT_EQ(g.requirements.size(), r.requirements.size());
  for (std::size_t i = 0; i < r.requirements.size(); ++i) {
    EXPECT_EQ(g.requirements[i].name, r.requirements[i].name);
    EXPECT_EQ(g.requirements[i].unit, r.requirements[i].unit);
    EXPECT_EQ(g.requirements[i].limit, r.requirements[i].limit);
    EXPECT_EQ(g.requirements[i].achieved, r.requirements[i].achieved);
    EXPECT_EQ(g.requirements[i].miss, r.requirements[i].miss);
    EXPECT_EQ(g.requirements[i].met, r.requirements[i].met);
  }
  ASSERT_EQ(g.baselines.size(), 2u);
  EXPECT_EQ(g.baselines[0].name, "lab PD");
  EXPECT_EQ(g.baselines[0].kp, r.baselines[0].gains.kp);
  EXPECT_EQ(g.baselines[0].kd, r.baselines[0].gains.kd);
  ASSERT_TRUE(g.baselines[0].metrics);
  expect_figures(*g.baselines[0].metrics, r.baselines[0].metrics);
  EXPECT_FALSE(g.baselines[1].metrics);  // not applicable: metrics null
  EXPECT_FALSE(g.baselines[1].satisfied);
  ASSERT_EQ(g.uncertainty_set.size(), 1u);
  const io::SetMemberEntry& m = g.uncertainty_set[0];
  EXPECT_EQ(m.name, r.uncertainty_set[0].name);
  EXPECT_EQ(m.K, 5.88);
  EXPECT_EQ(m.tau, 0.102);
  EXPECT_EQ(m.delay, 0.002);
  EXPECT_EQ(m.actuator_lag, 0.001);
  ASSERT_TRUE(m.metrics);
  expect_figures(*m.metrics, r.uncertainty_set[0].metrics);
  EXPECT_FALSE(m.satisfied);
  EXPECT_EQ(m.missed, std::vector<std::string>{"overshoot"});
  ASSERT_TRUE(g.spec);
  EXPECT_TRUE(g.spec->max_input_noise_written);
  EXPECT_EQ(g.spec->max_input_noise, 0.48);
  EXPECT_EQ(g.spec->noise_stddev, 0.001);
  ASSERT_TRUE(g.tune_spec);
  EXPECT_EQ(g.tune_spec->max_settling_time, 0.3);
  EXPECT_TRUE(g.robust);
  EXPECT_EQ(g.robust_plants, 8);
  EXPECT_EQ(g.robust_fraction_satisfied, 0.875);
  EXPECT_TRUE(g.search);
  EXPECT_EQ(g.search_algorithm, options.algorithm);
  EXPECT_EQ(g.search_local_algorithm, options.local_algorithm);
  EXPECT_EQ(g.search_seed, static_cast<double>(options.seed));
  ASSERT_EQ(g.history.size(), 3u);
  EXPECT_EQ(g.history[0], 3.0);
  EXPECT_TRUE(std::isnan(g.history[1]));
  EXPECT_EQ(g.evaluations, 3.0);
  EXPECT_EQ(g.cost, 1.25);
}

TEST(GainsSections, TradeoffReadsBackEqual) {
  TradeoffPoint p;
  p.max_input_noise = 0.3;
  p.result = result();
  p.chosen = true;
  json doc = io::gains_to_json(PidGains{});
  doc["tradeoff"] = io::tradeoff_to_json({p});
  const io::GainsSections g = round_trip(doc);
  ASSERT_EQ(g.tradeoff.size(), 1u);
  const io::TradeoffEntry& t = g.tradeoff[0];
  EXPECT_EQ(t.max_input_noise, 0.3);
  EXPECT_EQ(t.kp, p.result.gains.kp);
  EXPECT_EQ(t.ki, p.result.gains.ki);
  EXPECT_EQ(t.kd, p.result.gains.kd);
  EXPECT_EQ(t.Tf, p.result.gains.Tf);
  EXPECT_EQ(t.settling_time, p.result.metrics.settling_time);
  EXPECT_EQ(t.overshoot, p.result.metrics.overshoot_percent);
  EXPECT_EQ(t.input_noise, p.result.metrics.input_noise);
  EXPECT_TRUE(t.has_hold_input_stddev);
  EXPECT_EQ(t.hold_input_stddev, p.result.metrics.hold_input_stddev);
  EXPECT_EQ(t.ms, p.result.margins.ms);
  EXPECT_EQ(t.satisfied, p.result.satisfied);
  EXPECT_TRUE(t.chosen);
}

TEST(GainsSections, ADesignOutputHasNoSections) {
  const io::GainsSections g = round_trip(io::gains_to_json(PidGains{}));
  EXPECT_FALSE(g.satisfied);
  EXPECT_FALSE(g.metrics);
  EXPECT_FALSE(g.margins);
  EXPECT_TRUE(g.requirements.empty());
  EXPECT_TRUE(g.baselines.empty());
  EXPECT_TRUE(g.uncertainty_set.empty());
  EXPECT_TRUE(g.tradeoff.empty());
  EXPECT_FALSE(g.spec);
  EXPECT_FALSE(g.tune_spec);
  EXPECT_FALSE(g.tracking);
  EXPECT_FALSE(g.robust);
  EXPECT_FALSE(g.search);
  EXPECT_TRUE(g.history.empty());
  EXPECT_TRUE(std::isnan(g.cost));
}

void expect_error(const json& doc, const std::string& key) {
  const std::string message = testing::data_error_message([&] { io::gains_sections_from_json(doc, "g.json"); });
  EXPECT_NE(message.find("g.json: " + key + ":"), std::string::npos) << key << ": " << message;
}

TEST(GainsSections, RenamedOrMistypedKeyNamesFileAndKey) {
  const json good = io::tune_result_to_json(result(), TuneSpec{}, TuneOptions{});
  json d = good;
  d["requirements"][1].erase("achieved");
  d["requirements"][1]["achieved_renamed"] = 0.28;
  expect_error(d, "requirements[1].achieved");
  d = good;
  d["metrics"]["overshoot"] = "4.2";
  expect_error(d, "metrics.overshoot");
  d = good;
  d["baselines"][0].erase("kp");
  expect_error(d, "baselines[0].kp");
  d = good;
  d["uncertainty_set"][0]["missed"] = "overshoot";
  expect_error(d, "uncertainty_set[0].missed");
  d = good;
  d["notes"] = {1};
  expect_error(d, "notes");
  d = good;
  d["satisfied"] = "no";
  expect_error(d, "satisfied");
  d = good;
  d["history"] = {1, "x"};
  expect_error(d, "history");
  d = good;
  d["tracking"] = {{"time", {0, 0.001}}, {"error_feedforward", {0, 0}}};
  expect_error(d, "tracking.error_feedback_only");
}

}  // namespace
}  // namespace motortune
