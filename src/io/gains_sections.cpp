#include "motortune/io/gains_sections.hpp"

#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/io/tune_json.hpp"
#include "section_reader.hpp"

namespace motortune::io {
namespace {

using detail::kNaN;
using detail::SectionReader;
using detail::top_section;

StepFigures step_figures_of(const SectionReader& r) {
  StepFigures f;
  f.overshoot = r.number("overshoot", false);
  f.rise_time = r.number("rise_time", false);
  f.settling_time = r.number("settling_time", false);
  f.steady_state_error = r.number("steady_state_error", false);
  f.iae = r.number("iae", false);
  f.max_abs_input = r.number("max_abs_input", false);
  f.hunting = r.flag("hunting", false, false);
  if (const auto s = r.object("standstill"))
    f.standstill = StandstillFigures{s->number("input_noise_predicted", false), s->number("input_stddev", false),
                                     s->number("input_total_variation", false), s->number("rail_fraction", false)};
  if (const auto d = r.object("disturbance")) {
    f.disturbance_run = true;
    f.disturbance_peak = d->number("peak", false);
    f.disturbance_recovery_time = d->number("recovery_time", false);
  } else {
    f.disturbance_peak = f.disturbance_recovery_time = kNaN;
  }
  return f;
}

std::optional<StepFigures> metrics_of(const SectionReader& r) {
  if (const auto m = r.object("metrics")) return step_figures_of(*m);
  return std::nullopt;
}

SpecExtras spec_extras_of(const SectionReader& r) {
  SpecExtras s;
  s.max_input_noise_written = r.has("max_input_noise");
  s.max_input_noise = r.number("max_input_noise", false);
  s.max_rail_fraction = r.number("max_rail_fraction", false);
  s.noise_stddev = r.number("noise_stddev", false);
  s.noise_realizations_written = r.has("noise_realizations");
  s.noise_realizations = r.number("noise_realizations", false);
  if (const auto u = r.object("uncertainty")) {
    s.uncertainty_written = true;
    s.uncertainty_K = u->number("K", false);
    s.uncertainty_tau = u->number("tau", false);
    s.uncertainty_delay = u->number("delay", false);
    s.uncertainty_lag = u->number("lag", false);
  }
  return s;
}

TrackingSection tracking_of(const SectionReader& r) {
  TrackingSection t;
  t.feedforward = r.flag("feedforward", false, true);
  t.convention = r.text("convention", false);
  t.kS = r.number("kS", false);
  t.kV = r.number("kV", false);
  t.kA = r.number("kA", false);
  t.kG = r.number("kG", false);
  t.max_error_feedforward = r.number("max_error_feedforward", false);
  t.max_error_feedback_only = r.number("max_error_feedback_only", false);
  t.time = r.numbers("time");
  t.error_feedforward = r.numbers("error_feedforward");
  t.error_feedback_only = r.numbers("error_feedback_only");
  return t;
}

}  // namespace

GainsSections gains_sections_from_json(const nlohmann::json& document, const std::string& source) {
  GainsSections g;
  if (!document.is_object()) throw DataError(source + ": must be a JSON object");
  const SectionReader top(document, source, ": ");
  if (top.has("satisfied")) g.satisfied = top.flag("satisfied");
  if (top.has("notes") && !top.raw("notes").is_null()) g.notes = top.texts("notes");
  if (const auto m = top_section(document, "metrics", source)) g.metrics = step_figures_of(*m);
  if (const auto m = top_section(document, "margins", source))
    g.margins = MarginsSection{m->number("gain_margin", false), m->number("phase_margin", false),
                               m->number("crossover", false), m->number("phase_crossover", false),
                               m->number("ms", false)};
  for (const SectionReader& r : top.objects("requirements"))
    g.requirements.push_back({r.text("name"), r.text("unit", false), r.number("limit"), r.number("achieved"),
                              r.number("miss", false), r.flag("met")});
  for (const SectionReader& b : top.objects("baselines"))
    g.baselines.push_back({b.text("name"), b.number("kp"), b.number("ki"), b.number("kd"), metrics_of(b),
                           b.flag("satisfied", false, false)});
  for (const SectionReader& m : top.objects("uncertainty_set"))
    g.uncertainty_set.push_back({m.text("name"), m.number("K"), m.number("tau"), m.number("delay"),
                                 m.number("actuator_lag", false), metrics_of(m), m.flag("satisfied", false, false),
                                 m.texts("missed", false)});
  for (const SectionReader& q : top.objects("tradeoff")) {
    TradeoffEntry t;
    t.max_input_noise = q.number("max_input_noise", false);
    t.input_noise = q.number("input_noise", false);
    t.settling_time = q.number("settling_time", false);
    t.overshoot = q.number("overshoot", false);
    t.kp = q.number("kp");
    t.ki = q.number("ki");
    t.kd = q.number("kd");
    t.Tf = q.number("Tf", false);
    t.ms = q.number("ms", false);
    t.has_hold_input_stddev = q.has("hold_input_stddev");
    t.hold_input_stddev = q.number("hold_input_stddev", false);
    t.satisfied = q.flag("satisfied", false, false);
    t.chosen = q.flag("chosen", false, false);
    g.tradeoff.push_back(t);
  }
  if (const auto s = top_section(document, "spec", source)) {
    g.spec = spec_extras_of(*s);
    g.tune_spec = parse_tune_spec_json(document["spec"].dump(), source + " (spec)");
  }
  if (const auto r = top_section(document, "reference", source))
    g.reference = ReferenceSection{r->text("kind", false), r->number("distance", false), r->number("velocity", false),
                                   r->number("acceleration", false), r->number("duration", false),
                                   r->number("max_tracking_error", false)};
  if (const auto t = top_section(document, "tracking", source)) g.tracking = tracking_of(*t);
  if (const auto r = top_section(document, "robust", source)) {
    g.robust = true;
    g.robust_plants = static_cast<int>(r->count("plants", false, 0));
    g.robust_fraction_satisfied = r->number("fraction_satisfied", false);
  }
  if (const auto s = top_section(document, "search", source)) {
    g.search = true;
    if (s->has("algorithm")) g.search_algorithm = s->text("algorithm");
    if (s->has("local_algorithm")) g.search_local_algorithm = s->text("local_algorithm");
    g.search_seed = s->number("seed", false);
  } else {
    g.search_seed = kNaN;
  }
  g.history = top.numbers("history", false);
  g.evaluations = top.number("evaluations", false);
  g.cost = top.number("cost", false);
  return g;
}

}  // namespace motortune::io
