// The search: NLopt over bounded log10-gains. The only translation unit that includes NLopt; the
// objective reaches it through a static trampoline with a void* to the problem.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <nlopt.h>

#include "motortune/error.hpp"
#include "motortune/format.hpp"
#include "motortune/tune.hpp"

namespace motortune {
namespace {

constexpr int kMaxDimensions = 4;
constexpr double kMaxWorkSamples = 5e9;  // ≈ 40 s at ~8 ns per closed-loop sample
constexpr double kPi = 3.14159265358979323846;

using Point = std::array<double, kMaxDimensions>;

struct Problem {
  const TuneSpec* spec = nullptr;
  bool cascade = false;                        // x = log10(position_p, velocity_i, velocity_p[, Tf])
  bool velocity_loop = false;                  // x = log10(kp, ki, kd[, Tf]) of the velocity PID
  PlantModel nominal;
  std::vector<CandidateEvaluator> evaluators;  // nominal plant first, the uncertainty set, then --robust
  std::vector<std::size_t> order;              // evaluation order: the short corner runs first
  bool margins = false;
  unsigned dimensions = 3;
  std::vector<double> history;
  std::vector<std::pair<double, Point>> visited;  // (cost, x) of every evaluation, for polish starts
  int evaluations = 0;
  const TuneOptions* options = nullptr;  // for the progress callback
  // Best candidate by cost, and best candidate meeting every requirement on every plant.
  double best_cost = TuneSpec::kInf;
  Point best_x{};
  double best_feasible_cost = TuneSpec::kInf;
  Point best_feasible_x{};
};

PidGains gains_at(const Problem& p, const double* x) {
  const double Tf = p.dimensions == 4 ? std::pow(10.0, x[3]) : p.spec->Tf;
  return make_controller(*p.spec, p.nominal, std::pow(10.0, x[0]), std::pow(10.0, x[1]),
                         std::pow(10.0, x[2]), Tf);
}

CascadeGains cascade_at(const Problem& p, const double* x) {
  const double Tf = p.dimensions == 4 ? std::pow(10.0, x[3]) : p.spec->Tf;
  return make_cascade(*p.spec, p.nominal, std::pow(10.0, x[0]), std::pow(10.0, x[1]), std::pow(10.0, x[2]), Tf);
}

// The PID whose linear loop stands for the candidate's in the margins.
PidGains margin_gains_at(const Problem& p, const double* x) {
  if (p.cascade) return cascade_to_pid(cascade_at(p, x));
  if (p.velocity_loop) return velocity_loop_margin_equivalent(gains_at(p, x));
  return gains_at(p, x);
}

TuneMetrics evaluate_at(const Problem& p, CandidateEvaluator& evaluator, const double* x) {
  return p.cascade ? evaluator.evaluate(cascade_at(p, x)) : evaluator.evaluate(gains_at(p, x));
}

// Worst-case cost over the plants; records the evaluation. Never throws.
double evaluate(Problem& p, const double* x) noexcept {
  double worst = 0.0;
  bool all_met = true;
  try {
    // The margins are those of the nominal linear loop with every delay of the path (spec_margins).
    LoopMargins margins;
    if (p.margins) margins = spec_margins(p.nominal, margin_gains_at(p, x), *p.spec);
    // Cheapest plants first (p.order). Once the worst so far exceeds the best feasible cost, the
    // candidate can improve neither best: the rest is skipped and that partial worst — a lower bound
    // of its cost, above both bests — is what the optimizer sees. Deterministic like the full cost.
    for (const std::size_t i : p.order) {
      const TuneMetrics m = evaluate_at(p, p.evaluators[i], x);
      const Score s = score(*p.spec, m, p.margins ? &margins : nullptr);
      if (s.cost > worst) worst = s.cost;
      all_met = all_met && s.satisfied;
      if (worst >= kUnstableCost) break;  // nothing can make it worse
      if (worst > p.best_feasible_cost) {
        all_met = false;
        break;
      }
    }
  } catch (...) {
    worst = kUnstableCost;  // e.g. a margin computation that rejects the loop
    all_met = false;
  }
  if (!std::isfinite(worst)) worst = kUnstableCost;
  ++p.evaluations;
  if (p.history.size() < p.history.capacity()) p.history.push_back(worst);  // reserved: cannot throw
  Point point{};
  std::copy(x, x + p.dimensions, point.begin());
  if (p.visited.size() < p.visited.capacity()) p.visited.push_back({worst, point});
  if (worst < p.best_cost) {
    p.best_cost = worst;
    p.best_x = point;
  }
  if (all_met && worst < p.best_feasible_cost) {
    p.best_feasible_cost = worst;
    p.best_feasible_x = point;
  }
  if (p.options->progress && p.options->progress_every > 0 && p.evaluations % p.options->progress_every == 0)
    p.options->progress(p.options->progress_user, p.evaluations, p.best_cost);
  return worst;
}

double trampoline(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  return evaluate(*static_cast<Problem*>(data), x);
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using Opt = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

bool global_algorithm(const std::string& name, nlopt_algorithm& out) {
  if (name == "direct-l") out = NLOPT_GN_DIRECT_L;
  else if (name == "direct") out = NLOPT_GN_DIRECT;
  else if (name == "mlsl-lds") out = NLOPT_G_MLSL_LDS;
  else if (name == "crs2") out = NLOPT_GN_CRS2_LM;
  else if (name == "isres") out = NLOPT_GN_ISRES;
  else return false;
  return true;
}

bool local_algorithm(const std::string& name, nlopt_algorithm& out) {
  if (name == "sbplx") out = NLOPT_LN_SBPLX;
  else if (name == "neldermead") out = NLOPT_LN_NELDERMEAD;
  else if (name == "bobyqa") out = NLOPT_LN_BOBYQA;
  else return false;
  return true;
}

const char* result_name(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached";
    case NLOPT_XTOL_REACHED: return "xtol reached";
    case NLOPT_MAXEVAL_REACHED: return "evaluation budget reached";
    case NLOPT_MAXTIME_REACHED: return "time limit reached";
    case NLOPT_FAILURE: return "failure";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_FORCED_STOP: return "forced stop";
    default: return "unknown";
  }
}

Opt make_opt(nlopt_algorithm algorithm, const Problem& p, const double* lower, const double* upper) {
  Opt opt(nlopt_create(algorithm, p.dimensions));
  if (!opt) throw Error("NLopt could not create the optimizer");
  nlopt_set_lower_bounds(opt.get(), lower);
  nlopt_set_upper_bounds(opt.get(), upper);
  return opt;
}

// Local polish from x within the remaining budget; returns NLopt's stop reason.
std::string polish(nlopt_algorithm algorithm, Problem& p, const double* lower, const double* upper,
                   Point x, double step, int budget) {
  if (budget <= 2 * static_cast<int>(p.dimensions) + 2) return "skipped (budget)";
  Opt opt = make_opt(algorithm, p, lower, upper);
  nlopt_set_min_objective(opt.get(), trampoline, &p);
  nlopt_set_maxeval(opt.get(), budget);
  nlopt_set_xtol_abs1(opt.get(), 1e-5);  // log10 units: a relative gain change of 2e-5
  nlopt_set_ftol_rel(opt.get(), 1e-9);
  nlopt_set_initial_step1(opt.get(), step);
  double f = 0.0;
  return result_name(nlopt_optimize(opt.get(), x.data(), &f));
}

// Search bounds of each structure (see TuneOptions), in log10 units: below, a reference design of
// bandwidth ω0; above, what the actuator and the sensor allow, so that the search never stops at a box
// edge of its own making.
void set_bounds(const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options, const Problem& p,
                TuneResult& result) {
  const double omega0 = std::isfinite(spec.max_settling_time) ? 5.0 / spec.max_settling_time : 1.0 / plant.tau;
  GainRange automatic[3];
  if (p.velocity_loop) {
    // The velocity plant K/(τs + 1): the PI kp0 = τω0/K, ki0 = ω0/K cancels its lag at crossover ω0.
    // The derivative (acceleration feedback) ranges from off to τ·kp0; the velocity estimate's noise
    // bounds the gains in effect through the noise requirements.
    const double kp0 = plant.tau * omega0 / plant.K;
    const double ki0 = omega0 / plant.K;
    automatic[0] = {kp0 / 100.0, 100.0 * kp0};
    automatic[1] = {ki0 / 1e4, 100.0 * ki0};
    automatic[2] = {kp0 * spec.sample_time / 1e3, kp0 * plant.tau};
  } else {
    const double kp0 = plant.tau * omega0 * omega0 / plant.K;
    const double kd0 = 1.6 * omega0 * plant.tau / plant.K;
    const double ki0 = kp0 * omega0 / 4.0;
    const GainUpperBounds ceiling = gain_upper_bounds(plant, spec);
    automatic[0] = {kp0 / 100.0, std::max(ceiling.kp, kp0)};
    automatic[1] = {ki0 / 1e4, std::max(ceiling.ki, ki0)};
    automatic[2] = {kd0 / 100.0, std::max(ceiling.kd, kd0)};
    if (p.cascade) {
      // position_p from ω0/100 to the Nyquist rate; velocity_i from off to the kp ceiling (kp ≥ Kvi);
      // velocity_p as kd (kd = Kv).
      automatic[0] = {omega0 / 100.0, std::max(kPi / spec.sample_time, omega0)};
      automatic[1] = {ki0 / (1e4 * std::max(kPi / spec.sample_time, omega0)), std::max(ceiling.kp, kp0)};
    }
  }
  const GainRange* given[3] = {&options.kp, &options.ki, &options.kd};
  const char* names[3] = {"kp", "ki", "kd"};
  for (int i = 0; i < 3; ++i) {
    const double lo = given[i]->min > 0.0 ? given[i]->min : automatic[i].min;
    const double hi = given[i]->max > 0.0 ? given[i]->max : automatic[i].max;
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
      throw InvalidArgument(std::string("bounds of ") + names[i] + ": min must be < max (both finite, > 0)");
    result.lower[i] = std::log10(lo);
    result.upper[i] = std::log10(hi);
  }
  result.lower[3] = std::log10(spec.sample_time);
  result.upper[3] = std::log10(std::max(2.0 * plant.tau, 2.0 * spec.sample_time));
}

// The search point of a PID design (a baseline or seed), clamped into the bounds; false when the
// structure has no such point (a PID without a cascade equivalent).
bool point_of(const Problem& p, const PidGains& g, double Tf, const TuneResult& r, Point& x) {
  double values[3] = {g.kp, g.ki, g.kd};
  if (p.cascade) {
    CascadeGains c;
    if (!nearest_cascade(g, c)) return false;
    values[0] = c.position_p;
    values[1] = c.velocity_i;
    values[2] = c.velocity_p;
  }
  for (int i = 0; i < 3; ++i)
    x[i] = values[i] > 0.0 ? std::clamp(std::log10(values[i]), r.lower[i], r.upper[i]) : r.lower[i];
  if (p.dimensions == 4) x[3] = Tf > 0.0 ? std::clamp(std::log10(Tf), r.lower[3], r.upper[3]) : r.lower[3];
  return true;
}

// The velocity loop's seeds: lag-cancelling PIs at crossovers {0.5, 1, 2, 3, 5}·ω0, the velocity
// filter at a tenth of the crossover period.
std::vector<PidGains> velocity_loop_seeds(const PlantModel& plant, const TuneSpec& spec) {
  const double omega0 = std::isfinite(spec.max_settling_time) ? 5.0 / spec.max_settling_time : 1.0 / plant.tau;
  std::vector<PidGains> seeds;
  for (const double f : {0.5, 1.0, 2.0, 3.0, 5.0}) {
    const double wc = f * omega0;
    seeds.push_back(make_controller(spec, plant, plant.tau * wc / plant.K, wc / plant.K, 0.0,
                                    std::max(spec.sample_time, 0.1 / wc)));
  }
  return seeds;
}

// Baselines and seeds, evaluated before the global stage (clamped into the bounds) so the polish can
// start from the best of them and the result is never worse than one inside the bounds.
void evaluate_starting_points(Problem& p, const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options,
                              const Point& start, TuneResult& result) {
  // The lab's designs are position PIDs: a velocity loop has none.
  if (options.baselines && !p.velocity_loop) {
    result.baselines = score_baselines(plant, spec);
    for (const Baseline& b : result.baselines) {
      Point x = start;
      if (b.applicable && point_of(p, b.gains, spec.Tf, result, x)) evaluate(p, x.data());
    }
  }
  // Loop-shaped seeds: feasible or nearly so in most specs, so that a small budget starts near the
  // frontier between speed and noise instead of searching the whole box for it.
  std::vector<PidGains> seeds = options.seeds;
  for (const PidGains& g : p.velocity_loop ? velocity_loop_seeds(plant, spec) : loop_shaped_designs(plant, spec))
    seeds.push_back(g);
  for (const PidGains& g : seeds) {
    if (p.evaluations >= options.max_evaluations / 2) break;  // a tiny budget: the search needs the rest
    Point x = start;
    if (point_of(p, g, g.Tf, result, x)) evaluate(p, x.data());
  }
}

std::string run_global(Problem& p, nlopt_algorithm global, nlopt_algorithm local, bool use_local,
                       const TuneOptions& options, const double* lower, const double* upper, const Point& start) {
  const int budget = options.max_evaluations;
  const int global_budget =
      use_local ? std::max(10, static_cast<int>(options.global_fraction * budget)) - p.evaluations : budget - p.evaluations;
  Opt opt = make_opt(global, p, lower, upper);
  nlopt_set_min_objective(opt.get(), trampoline, &p);
  nlopt_set_maxeval(opt.get(), std::max(global_budget, 1));
  Opt inner;
  if (global == NLOPT_G_MLSL_LDS) {
    inner = make_opt(use_local ? local : NLOPT_LN_SBPLX, p, lower, upper);
    nlopt_set_xtol_abs1(inner.get(), 1e-3);
    nlopt_set_maxeval(inner.get(), std::max(20, global_budget / 10));
    nlopt_set_local_optimizer(opt.get(), inner.get());
  }
  Point x = start;
  double f = 0.0;
  return std::string("global ") + options.algorithm + ": " + result_name(nlopt_optimize(opt.get(), x.data(), &f));
}

// Multi-start polish: the cost has several basins (integral action against friction, saturation),
// so the best global candidates that lie apart (≥ kStartSeparation decades in some gain) are each
// polished; then a restart with a small simplex from the overall best, because Sbplx/Nelder–Mead
// can stall on the kinks of the exact penalty.
std::string run_polish(Problem& p, nlopt_algorithm local, bool use_global, const TuneOptions& options,
                       const double* lower, const double* upper, const Point& start) {
  constexpr int kStarts = 3;
  constexpr double kStartSeparation = 0.5;  // [decades]
  const int budget = options.max_evaluations;
  std::vector<std::pair<double, Point>> ranked = p.visited;
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Point> starts;
  if (!use_global && p.evaluations == 0) starts.push_back(start);
  for (const auto& candidate : ranked) {
    if (static_cast<int>(starts.size()) >= kStarts) break;
    bool apart = true;
    for (const Point& s0 : starts) {
      double distance = 0.0;
      for (unsigned i = 0; i < p.dimensions; ++i) distance = std::max(distance, std::fabs(candidate.second[i] - s0[i]));
      apart = apart && distance >= kStartSeparation;
    }
    if (apart) starts.push_back(candidate.second);
  }
  if (starts.empty()) starts.push_back(start);
  // The best point with the integral action switched off (ki, or the cascade's velocity_i, at its lower
  // bound): against Coulomb friction a PD with high kp often beats a PID, and that corner is where
  // DIRECT samples least.
  Point pd = starts.front();
  pd[1] = lower[1];
  starts.push_back(pd);
  const double first_step = use_global ? 0.1 : 0.5;  // [decades]
  const int polish_budget = (budget - p.evaluations) * 4 / 5;
  std::string message = "local ";
  message += options.local_algorithm;
  message += " from ";
  message += std::to_string(starts.size());
  message += " starts:";
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const int share = polish_budget / static_cast<int>(starts.size());
    // Appended piecewise: `" " + std::string` trips a false -Wrestrict in GCC 12.
    message += ' ';
    message += polish(local, p, lower, upper, starts[i], first_step, share);
    message += ',';
  }
  const Point again = p.best_feasible_cost < TuneSpec::kInf ? p.best_feasible_x : p.best_x;
  message += " restart: ";
  message += polish(local, p, lower, upper, again, 0.02, budget - p.evaluations);
  return message;
}

// A result on a bound is reported: there the box, not the requirements, chose it. The integral gain
// at its lower bound is the integral switched off, a design choice rather than a limit.
void note_bounds(const Problem& p, const Point& chosen, TuneResult& result) {
  constexpr double kOnBound = 0.01;  // [decades] within 2.3 % of the bound: where a budgeted polish stops
  const char* pid_names[4] = {"kp", "ki", "kd", "Tf"};
  const char* cascade_names[4] = {"position_p", "velocity_i", "velocity_p", "velocity_filter_tf"};
  const char* const* names = p.cascade ? cascade_names : pid_names;
  for (unsigned i = 0; i < p.dimensions; ++i) {
    if (chosen[i] >= result.upper[i] - kOnBound)
      result.bound_notes.push_back(std::string(names[i]) + " is at the upper bound of its search range (" +
                                   std::to_string(std::pow(10.0, result.upper[i])) + ")");
    else if (chosen[i] <= result.lower[i] + kOnBound && i != 1)
      result.bound_notes.push_back(std::string(names[i]) + " is at the lower bound of its search range (" +
                                   std::to_string(std::pow(10.0, result.lower[i])) + ")");
  }
}

// Profile runs: the tracking error of the tuned controller on the nominal model, noise-free, with and
// without its feedforward (the report plots both).
void record_tracking(const Problem& p, const PlantModel& plant, const TuneSpec& spec, const Point& chosen,
                     TuneResult& result) {
  if (spec.reference.kind == MotionProfile::Kind::kNone) return;
  TuneSpec quiet = spec;
  quiet.noise_stddev = 0.0;
  quiet.unmodelled = false;
  for (const bool on : {true, false}) {
    quiet.feedforward = on;
    Problem q;  // the candidate's mapping only: no evaluators
    q.spec = &quiet;
    q.nominal = p.nominal;
    q.cascade = p.cascade;
    q.velocity_loop = p.velocity_loop;
    q.dimensions = p.dimensions;
    CandidateEvaluator evaluator(plant, quiet, EvaluationPath{});
    evaluate_at(q, evaluator, chosen.data());
    std::vector<double>& error = on ? result.tracking_error_feedforward : result.tracking_error_feedback_only;
    error.resize(evaluator.last_output().size());
    for (std::size_t k = 0; k < error.size(); ++k) error[k] = evaluator.reference()[k] - evaluator.last_output()[k];
    if (on) {
      result.tracking_time.resize(error.size());
      for (std::size_t k = 0; k < error.size(); ++k) result.tracking_time[k] = static_cast<double>(k) * spec.sample_time;
    }
  }
}

// The chosen candidate's figures on every plant: nominal, the uncertainty set, the --robust plants.
void judge_result(Problem& p, const PlantModel& plant, const TuneSpec& spec, const std::vector<PlantModel>& set,
                  const std::vector<EvaluationPath>& paths, const Point& chosen, TuneResult& result) {
  result.metrics = evaluate_at(p, p.evaluators.front(), chosen.data());
  try {
    result.margins = spec_margins(plant, margin_gains_at(p, chosen.data()), spec);
  } catch (const Error&) {
    result.margins = LoopMargins{};
  }
  result.nominal_score = score(spec, result.metrics, &result.margins);
  result.requirements = check_requirements(spec, result.metrics, result.margins);
  // The uncertainty set: each plant's figures, and the worst requirement on it.
  for (std::size_t i = 1; i < set.size(); ++i) {
    SetMember member;
    member.plant = p.evaluators[i].plant();
    member.path = paths[i];
    member.name = i == 1 ? "model + delay + lag" : std::string("K ") + (set[i].K < plant.K ? "-" : "+") + ", tau " +
                                                    (set[i].tau < plant.tau ? "-" : "+") + " + delay + lag";
    member.metrics = evaluate_at(p, p.evaluators[i], chosen.data());
    member.requirements = check_requirements(spec, member.metrics, result.margins);
    member.satisfied = score(spec, member.metrics, &result.margins).satisfied;
    result.uncertainty_set.push_back(std::move(member));
  }
  if (result.robust_plants > 0) {
    int met = 0;
    for (std::size_t i = set.size(); i < p.evaluators.size(); ++i) {
      const TuneMetrics m = evaluate_at(p, p.evaluators[i], chosen.data());
      if (score(spec, m, &result.margins).satisfied) ++met;
    }
    result.robust_fraction = static_cast<double>(met) / static_cast<double>(result.robust_plants);
  }
}

void check_tune_inputs(const PlantModel& plant, const TuneSpec& spec_in, const TuneOptions& options,
                       nlopt_algorithm& global, nlopt_algorithm& local) {
  const std::string problem_text = plant_model_problem(plant);
  if (!problem_text.empty()) throw InvalidArgument("plant model: " + problem_text);
  if (!(plant.K > 0.0))
    throw InvalidArgument("plant model: K must be > 0 for tuning (flip the sign of the input or output)");
  validate_spec(spec_in);
  if (!std::isfinite(effective_u_max(spec_in, plant)))
    throw InvalidArgument(
        "u_max: the controller output limit is not known (neither the model's plant.u_max nor the spec's "
        "u_max); gains tuned for an unlimited actuator saturate on a real one: give the supply limit, "
        "e.g. --u-max 12");
  const bool use_global = options.algorithm != "none";
  const bool use_local = options.local_algorithm != "none";
  if (use_global && !global_algorithm(options.algorithm, global))
    throw InvalidArgument("algorithm '" + options.algorithm +
                          "' is unknown (direct-l, direct, mlsl-lds, crs2, isres, none)");
  if (use_local && !local_algorithm(options.local_algorithm, local))
    throw InvalidArgument("local algorithm '" + options.local_algorithm +
                          "' is unknown (sbplx, neldermead, bobyqa, none)");
  if (!use_global && !use_local) throw InvalidArgument("algorithm and local algorithm cannot both be none");
  if (options.max_evaluations < 10) throw InvalidArgument("max_evaluations must be >= 10");
  if (!(options.global_fraction > 0.0 && options.global_fraction <= 1.0))
    throw InvalidArgument("global_fraction must be in (0, 1]");
}

// The evaluators: the nominal plant, the uncertainty set, then the --robust plants, ordered for the
// early exit (the short corner runs first).
void set_up_evaluators(Problem& p, const PlantModel& plant, const TuneSpec& spec, const TuneOptions& options,
                       const std::vector<PlantModel>& set, const std::vector<EvaluationPath>& paths) {
  // One work budget over every simulated run, checked before the evaluators allocate.
  if (const double work = tune_work(plant, spec, options); work > kMaxWorkSamples)
    throw InvalidArgument("the tuning would simulate " + format_number(work, 3) +
                          " samples (per evaluation x max_evaluations), "
                          "more than 5e9: shorten the horizon or the disturbance run, raise the sample time, or "
                          "lower --max-evaluations / --robust");
  for (std::size_t i = 0; i < set.size(); ++i) p.evaluators.emplace_back(set[i], spec, paths[i]);
  // --robust plants: the unmodelled delay and lag too, judged on their step figures.
  EvaluationPath sampled = paths.size() > 1 ? paths[2] : paths[0];
  sampled.noise_figures = false;
  for (const PlantModel& extra : options.robust_plants) p.evaluators.emplace_back(extra, spec, sampled);
  for (std::size_t i = 0; i < p.evaluators.size(); ++i) p.order.push_back(i);
  std::stable_sort(p.order.begin(), p.order.end(), [&](std::size_t a, std::size_t b) {
    return p.evaluators[a].samples() < p.evaluators[b].samples();
  });
  p.history.reserve(static_cast<std::size_t>(options.max_evaluations) + 64);
  p.visited.reserve(static_cast<std::size_t>(options.max_evaluations) + 64);
}

}  // namespace

TuneResult tune(const PlantModel& plant, const TuneSpec& spec_in, const TuneOptions& options) {
  nlopt_algorithm global = NLOPT_GN_DIRECT_L, local = NLOPT_LN_SBPLX;
  check_tune_inputs(plant, spec_in, options, global, local);
  const bool use_global = options.algorithm != "none";
  const bool use_local = options.local_algorithm != "none";
  // Resolved once on the nominal plant: every robust plant is judged against the same limits.
  const TuneSpec spec = resolve_spec(spec_in, plant);
  Problem p;
  p.options = &options;
  p.spec = &spec;
  p.nominal = plant;
  p.cascade = spec.structure == TuneSpec::Structure::kCascade;
  p.velocity_loop = spec.loop == TuneSpec::Loop::kVelocity;
  p.margins = needs_margins(spec);
  p.dimensions = spec.tune_filter ? 4u : 3u;
  std::vector<EvaluationPath> paths;
  const std::vector<PlantModel> set = uncertainty_set(plant, spec, paths);
  set_up_evaluators(p, plant, spec, options, set, paths);

  TuneResult result;
  result.spec = spec;
  set_bounds(plant, spec, options, p, result);
  const double* lower = result.lower;
  const double* upper = result.upper;
  nlopt_srand(options.seed);
  Point start{};
  for (unsigned i = 0; i < p.dimensions; ++i) start[i] = 0.5 * (lower[i] + upper[i]);
  evaluate_starting_points(p, plant, spec, options, start, result);

  std::string message;
  if (use_global) message = run_global(p, global, local, use_local, options, lower, upper, start);
  if (use_local) {
    if (!message.empty()) message += "; ";
    message += run_polish(p, local, use_global, options, lower, upper, start);
  }

  const bool feasible = p.best_feasible_cost < TuneSpec::kInf;
  const Point chosen = feasible ? p.best_feasible_x : p.best_x;
  note_bounds(p, chosen, result);
  if (p.cascade) {
    result.cascade = cascade_at(p, chosen.data());
    result.gains = cascade_to_pid(result.cascade);
    result.gains.anti_windup = spec.anti_windup;
  } else {
    result.gains = gains_at(p, chosen.data());
    if (p.velocity_loop) result.cascade = velocity_loop_controller(spec, result.gains);
  }
  result.cost = feasible ? p.best_feasible_cost : p.best_cost;
  result.satisfied = feasible;
  result.status = feasible ? TuneStatus::kSatisfied : TuneStatus::kInfeasible;
  result.evaluations = p.evaluations;
  result.history = std::move(p.history);
  result.optimizer_message = message;
  result.robust_plants = static_cast<int>(options.robust_plants.size());
  judge_result(p, plant, spec, set, paths, chosen, result);
  record_tracking(p, plant, spec, chosen, result);
  return result;
}

namespace {

TuneOptions follow_up_options(const TuneOptions& options, bool half) {
  TuneOptions o = options;
  if (half) o.max_evaluations = std::max(10, options.max_evaluations / 2);
  o.baselines = false;
  o.progress = nullptr;
  return o;
}

}  // namespace

double tune_work(const PlantModel& plant, const TuneSpec& spec_in, const TuneOptions& options) {
  const TuneSpec spec = resolve_spec(spec_in, plant);
  std::vector<EvaluationPath> paths;
  uncertainty_set(plant, spec, paths);
  const double step = std::floor(spec.horizon / spec.sample_time) + 1.0;
  const double disturbance =
      std::isfinite(spec.disturbance_time) ? std::floor((spec.disturbance_time + spec.horizon) / spec.sample_time) + 1.0
                                           : 0.0;
  const auto work_of = [&](const EvaluationPath& q) {
    const int r = spec.noise_stddev > 0.0 && q.noise ? (q.realizations > 0 ? q.realizations : spec.noise_realizations) : 1;
    return step * q.horizon_fraction * (r + 0.5) + disturbance;  // + ½: the noise-gain run
  };
  double per_evaluation = 0.0;
  for (const EvaluationPath& q : paths) per_evaluation += work_of(q);
  per_evaluation +=
      static_cast<double>(options.robust_plants.size()) * work_of(paths.size() > 2 ? paths[2] : paths[0]);
  return per_evaluation * static_cast<double>(options.max_evaluations);
}

InfeasibilityDiagnosis diagnose_infeasible(const PlantModel& plant, const TuneSpec& spec_in, const TuneOptions& options,
                                           const TuneResult& result) {
  InfeasibilityDiagnosis d;
  if (result.satisfied) return d;
  const TuneSpec spec = resolve_spec(spec_in, plant);
  const TuneOptions relaxed_options = follow_up_options(options, false);
  if (std::isfinite(spec.max_input_noise) || spec.max_rail_fraction < 1.0) {
    // Relaxed, not dropped: a finite limit keeps the search box sized by the noise (gain_upper_bounds),
    // and a box 4× wider is as far as one budget searches reliably.
    TuneSpec quiet = spec;
    quiet.max_input_noise = std::min(0.25 * spec.u_max, std::max(4.0 * spec.max_input_noise, 0.04 * spec.u_max));
    quiet.max_rail_fraction = 1.0;
    const TuneResult r = tune(plant, quiet, relaxed_options);
    if (r.satisfied) {
      d.binding = InfeasibilityDiagnosis::Binding::kNoise;
      d.needed_input_noise = std::max(r.metrics.input_noise, r.metrics.hold_input_stddev);
      d.message = "the step requirements need a controller-output noise sigma of " +
                  format_number(d.needed_input_noise, 3) + " (input units) at standstill, above the limit " +
                  format_number(spec.max_input_noise, 3) +
                  ": relax one (--max-input-noise, or the settling/rise-time limits)";
      return d;
    }
  }
  if (spec.unmodelled) {
    TuneSpec model_only = spec;
    model_only.unmodelled = false;
    const TuneResult r = tune(plant, model_only, relaxed_options);
    if (r.satisfied) {
      d.binding = InfeasibilityDiagnosis::Binding::kUnmodelled;
      d.message = "the spec is met on the identified model alone, but not over what the model lacks (K +-" +
                  format_number(100.0 * spec.gain_uncertainty, 3) + " %, tau +-" +
                  format_number(100.0 * spec.tau_uncertainty, 3) + " %, " + format_number(1e3 * spec.extra_delay, 3) +
                  " ms more delay, " + format_number(1e3 * spec.actuator_lag, 3) +
                  " ms lag): relax the step limits, or narrow --uncertainty if the model is known better";
      return d;
    }
  }
  d.binding = InfeasibilityDiagnosis::Binding::kStep;
  d.message = "the step requirements cannot be met on the identified model itself (with its friction, delay and "
              "the output limit " + format_number(spec.u_max, 3) + "): relax them";
  return d;
}

std::vector<TradeoffPoint> tradeoff_front(const PlantModel& plant, const TuneSpec& spec_in, const TuneOptions& options,
                                          int points, const TuneResult& chosen) {
  if (points < 2) throw InvalidArgument("tradeoff: at least 2 points");
  const TuneSpec spec = resolve_spec(spec_in, plant);
  if (!std::isfinite(spec.max_input_noise))
    throw InvalidArgument("tradeoff: the spec has no finite max_input_noise to sweep");
  TuneOptions point_options = follow_up_options(options, true);
  // A design's standstill noise: the larger of the linear prediction and the nonlinear hold.
  auto noise_of = [](const TuneResult& r) { return std::max(r.metrics.input_noise, r.metrics.hold_input_stddev); };
  // A point's spec: its noise limit, no settling or rise-time limit (the horizon stays the resolved one).
  auto point_spec = [&](double limit) {
    TuneSpec s = spec;
    s.max_input_noise = limit;
    s.max_settling_time = TuneSpec::kInf;
    s.max_rise_time = TuneSpec::kInf;
    return s;
  };
  std::vector<TradeoffPoint> front;
  constexpr double kSpan = 4.0;  // ¼ … 4 × the limit: two octaves either side
  for (int i = 0; i < points; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(points - 1);
    const double limit = spec.max_input_noise * std::pow(kSpan, 2.0 * f - 1.0);
    if (std::fabs(std::log(limit / spec.max_input_noise)) < 0.01) continue;  // the chosen point itself
    TradeoffPoint p;
    p.max_input_noise = limit;
    // Seeded with the chosen gains and the previous (quieter) point's: a looser limit then never
    // gives a worse design than a tighter one did, and the front is monotone up to the search.
    point_options.seeds = {chosen.gains};
    if (!front.empty()) point_options.seeds.push_back(front.back().result.gains);
    p.result = tune(plant, point_spec(limit), point_options);
    front.push_back(std::move(p));
  }
  // Second pass, downwards: a point whose design stays well below its limit may have missed a faster
  // basin that a noisier point found. The noise of a loop scales about with its gains, so such a
  // design scaled down by limit/noise is a seed near this point's limit.
  constexpr double kInactive = 0.8;  // the limit does not bind below 80 % of it
  constexpr double kScaleMargin = 0.95;
  for (std::size_t i = front.size(); i-- > 0;) {
    TradeoffPoint& p = front[i];
    if (p.result.satisfied && noise_of(p.result) >= kInactive * p.max_input_noise) continue;
    point_options.seeds = {p.result.gains};
    for (const TradeoffPoint& other : front) {
      const double n = noise_of(other.result);
      if (!other.result.satisfied || !(n > p.max_input_noise)) continue;
      PidGains g = other.result.gains;
      const double scale = kScaleMargin * p.max_input_noise / n;
      g.kp *= scale;
      g.ki *= scale;
      g.kd *= scale;
      point_options.seeds.push_back(g);
    }
    if (point_options.seeds.size() == 1) continue;
    const TuneResult again = tune(plant, point_spec(p.max_input_noise), point_options);
    if (again.satisfied && (!p.result.satisfied || again.nominal_score.objective < p.result.nominal_score.objective))
      p.result = again;
  }
  // A design found for one point that meets another's tighter limit (and every other requirement: the
  // specs differ only in that limit) serves that point too, where it is better: then the front is
  // monotone — a looser limit never shows a slower design — whatever each budgeted search found.
  std::vector<TuneResult> found;
  for (const TradeoffPoint& p : front) found.push_back(p.result);
  found.push_back(chosen);
  for (TradeoffPoint& p : front) {
    for (const TuneResult& other : found) {
      if (!other.satisfied || !(noise_of(other) <= p.max_input_noise)) continue;
      if (!p.result.satisfied || other.nominal_score.objective < p.result.nominal_score.objective) p.result = other;
    }
  }
  // The spec's own point, in order of its limit.
  TradeoffPoint own;
  own.max_input_noise = spec.max_input_noise;
  own.result = chosen;
  own.chosen = true;
  const auto at = std::find_if(front.begin(), front.end(),
                               [&](const TradeoffPoint& p) { return p.max_input_noise > own.max_input_noise; });
  front.insert(at, std::move(own));
  return front;
}

}  // namespace motortune
