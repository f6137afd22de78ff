#include "motortune/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "motortune/error.hpp"

namespace motortune {
namespace {

// Switching instants that coincide with a sample instant up to rounding (k·Ts vs a sum of holds)
// must switch at that sample, not one later.
constexpr double kTimeTolerance = 1e-9;  // [s]
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxSamples = 200'000'000;  // a run larger than this is a typo, not a wish

// Maximal-length Fibonacci LFSR taps (1-based bit positions), orders 2..20.
constexpr unsigned kPrbsTaps[21][4] = {
    {0, 0, 0, 0},     {0, 0, 0, 0},     {2, 1, 0, 0},     {3, 2, 0, 0},      {4, 3, 0, 0},
    {5, 3, 0, 0},     {6, 5, 0, 0},     {7, 6, 0, 0},     {8, 6, 5, 4},      {9, 5, 0, 0},
    {10, 7, 0, 0},    {11, 9, 0, 0},    {12, 6, 4, 1},    {13, 4, 3, 1},     {14, 5, 3, 1},
    {15, 14, 0, 0},   {16, 15, 13, 4},  {17, 14, 0, 0},   {18, 11, 0, 0},    {19, 6, 2, 1},
    {20, 17, 0, 0}};

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidArgument(message);
}

std::size_t sample_count(double duration, double Ts) {
  require(std::isfinite(duration) && duration > 0.0, "duration must be finite and > 0");
  require(std::isfinite(Ts) && Ts > 0.0, "sample time must be finite and > 0");
  const double n = std::floor(duration / Ts + kTimeTolerance) + 1.0;
  require(n <= static_cast<double>(kMaxSamples),
          "duration / sample time gives more than 2e8 samples; shorten the run or enlarge Ts");
  return static_cast<std::size_t>(n);
}

void validate(const PlantModel& model, const SimulationOptions& options) {
  const std::string problem = plant_model_problem(model);
  require(problem.empty(), "plant model: " + problem);
  require(std::isfinite(options.measurement.noise_stddev) && options.measurement.noise_stddev >= 0.0,
          "noise standard deviation must be finite and >= 0");
  require(std::isfinite(options.measurement.counts_per_unit) && options.measurement.counts_per_unit >= 0.0,
          "counts per unit must be finite and >= 0");
  require(!std::isnan(options.disturbance.time) && std::isfinite(options.disturbance.amplitude),
          "disturbance time and amplitude must be numbers");
  require(std::isfinite(options.initial.position) && std::isfinite(options.initial.velocity),
          "initial state must be finite");
}

Trajectory allocate(std::size_t n) {
  Trajectory trajectory;
  trajectory.time.resize(n);
  trajectory.reference.resize(n);
  trajectory.input.resize(n);
  trajectory.output.resize(n);
  trajectory.velocity.resize(n);
  trajectory.position.resize(n);
  return trajectory;
}

}  // namespace

double Signal::at(double t) const {
  switch (kind) {
    case Kind::kPiecewise: {
      // Last switching instant ≤ t (within tolerance).
      const auto it = std::upper_bound(times.begin(), times.end(), t + kTimeTolerance);
      if (it == times.begin()) return 0.0;
      return levels[static_cast<std::size_t>(it - times.begin()) - 1];
    }
    case Kind::kPrbs: {
      if (t + kTimeTolerance < start_time || bits.empty()) return 0.0;
      // The bit count stays a double until it is reduced modulo the period: a tiny bit period or a
      // late t would overflow a size_t conversion (undefined), and an instant just inside the start
      // tolerance would give a negative count.
      const double count = std::max(0.0, std::floor((t - start_time) / bit_period + 1e-9));
      const double wrapped = std::isfinite(count) ? std::fmod(count, static_cast<double>(bits.size())) : 0.0;
      return bias + (bits[static_cast<std::size_t>(wrapped)] ? amplitude : -amplitude);
    }
    case Kind::kChirp: {
      const double s = t - start_time;
      if (s < 0.0 || s > sweep_time) return 0.0;
      const double phase = 2.0 * kPi * (f0 * s + (f1 - f0) * s * s / (2.0 * sweep_time));
      return bias + amplitude * std::sin(phase);
    }
  }
  return 0.0;
}

Signal make_step(double amplitude, double time) {
  require(std::isfinite(amplitude), "step amplitude must be finite");
  require(std::isfinite(time) && time >= 0.0, "step time must be finite and >= 0");
  Signal s;
  s.times = {time};
  s.levels = {amplitude};
  return s;
}

Signal make_staircase(const std::vector<double>& levels, double hold, double start_time) {
  require(!levels.empty(), "staircase needs at least one level");
  require(std::isfinite(hold) && hold > 0.0, "staircase hold time must be finite and > 0");
  require(std::isfinite(start_time) && start_time >= 0.0, "staircase start time must be finite and >= 0");
  Signal s;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    require(std::isfinite(levels[i]), "staircase level " + std::to_string(i + 1) + " is not finite");
    s.times.push_back(start_time + hold * static_cast<double>(i));
    s.levels.push_back(levels[i]);
  }
  return s;
}

Signal make_prbs(double amplitude, double bit_period, int order, std::uint64_t seed, double start_time,
                 double bias) {
  require(order >= 2 && order <= 20, "PRBS order must be between 2 and 20");
  require(std::isfinite(bit_period) && bit_period > 0.0, "PRBS bit period must be finite and > 0");
  require(std::isfinite(amplitude) && std::isfinite(bias), "PRBS amplitude and bias must be finite");
  require(std::isfinite(start_time) && start_time >= 0.0, "PRBS start time must be finite and >= 0");
  Signal s;
  s.kind = Signal::Kind::kPrbs;
  s.amplitude = amplitude;
  s.bias = bias;
  s.bit_period = bit_period;
  s.order = order;
  s.seed = seed;
  s.start_time = start_time;
  const std::uint32_t mask = (1u << order) - 1u;
  std::uint32_t reg = static_cast<std::uint32_t>(seed) & mask;
  if (reg == 0) reg = 1;  // the all-zero state is the LFSR's fixed point
  const std::size_t period = mask;
  s.bits.resize(period);
  for (std::size_t i = 0; i < period; ++i) {
    s.bits[i] = static_cast<std::int8_t>(reg & 1u);
    std::uint32_t feedback = 0;
    for (unsigned tap : kPrbsTaps[order]) {
      if (tap != 0) feedback ^= (reg >> (order - static_cast<int>(tap))) & 1u;
    }
    reg = ((reg >> 1) | (feedback << (order - 1))) & mask;
  }
  return s;
}

Signal make_chirp(double amplitude, double f0, double f1, double sweep_time, double start_time,
                  double bias) {
  require(std::isfinite(f0) && f0 > 0.0 && std::isfinite(f1) && f1 > 0.0,
          "chirp frequencies must be finite and > 0");
  require(std::isfinite(sweep_time) && sweep_time > 0.0, "chirp sweep time must be finite and > 0");
  require(std::isfinite(amplitude) && std::isfinite(bias), "chirp amplitude and bias must be finite");
  require(std::isfinite(start_time) && start_time >= 0.0, "chirp start time must be finite and >= 0");
  // The phase reaches π(f0 + f1)·sweep_time at the end of the sweep; sin() of an infinite phase is
  // NaN, so frequencies that overflow it are refused here rather than simulated as NaN.
  require(std::isfinite(2.0 * kPi * (0.5 * f0 + 0.5 * f1) * sweep_time) &&
              std::isfinite(std::fabs(amplitude) + std::fabs(bias)),
          "chirp frequencies × sweep time (or amplitude + bias) too large: the signal would overflow");
  Signal s;
  s.kind = Signal::Kind::kChirp;
  s.amplitude = amplitude;
  s.bias = bias;
  s.f0 = f0;
  s.f1 = f1;
  s.sweep_time = sweep_time;
  s.start_time = start_time;
  return s;
}

double NormalNoise::uniform() {
  // 53 random bits → (0, 1); the +0.5 keeps 0 out so log() below is finite.
  return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double NormalNoise::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double radius = std::sqrt(-2.0 * std::log(uniform()));
  const double angle = 2.0 * kPi * uniform();
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

SampledPlant::SampledPlant(const PlantModel& model, double Ts, const SimulationOptions& options)
    : model_(model), motor_(model), Ts_(Ts), options_(options) {
  counts_per_unit_ = options.measurement.counts_per_unit > 0.0 ? options.measurement.counts_per_unit
                                                               : model.counts_per_unit;
  // delay = n·Ts + frac with 0 ≤ frac < Ts; a delay within rounding of a whole sample is whole.
  double whole = std::floor(model.delay / Ts);
  frac_ = model.delay - whole * Ts;
  if (frac_ > Ts * (1.0 - 1e-9)) {
    whole += 1.0;
    frac_ = 0.0;
  }
  if (frac_ < Ts * 1e-9) frac_ = 0.0;
  // The delay line is sized by the shorter of the delay and the run (options.duration): a command
  // delayed past the end of the run never reaches the motor within it, and every delay of at least
  // the run's length acts alike there (the motor sees the zeros from before t = 0 throughout), so a
  // model delay of 1e5 s costs a 2 s run two seconds of history, not 10^8 samples.
  const double run_samples =
      std::isfinite(options.duration) && options.duration > 0.0
          ? std::min(std::floor(options.duration / Ts + kTimeTolerance) + 2.0, static_cast<double>(kMaxSamples))
          : static_cast<double>(kMaxSamples);
  if (!(whole <= run_samples)) {
    whole = run_samples;
    frac_ = 0.0;
  }
  delay_samples_ = static_cast<std::size_t>(whole);
  history_.assign(delay_samples_ + 2, 0.0);
  head_ = 0;
  full_ = motor_.hold(Ts);
  if (frac_ > 0.0) {
    first_ = motor_.hold(frac_);
    second_ = motor_.hold(Ts - frac_);
  }
  x_ = options.initial;
  load_minus_offset_ = -model.offset;
  disturbance_pending_ = std::isfinite(options.disturbance.time) && options.disturbance.amplitude != 0.0;
  direct_ = delay_samples_ == 0 && frac_ == 0.0 && !disturbance_pending_;
  noisy_ = options.measurement.noise_stddev > 0.0;
  if (noisy_) noise_.emplace(options.measurement.seed);
}

double SampledPlant::add_noise(double y) { return y + options_.measurement.noise_stddev * noise_->next(); }

void SampledPlant::hold_across_disturbance(double drive, double start, const KarnoppMotor::Hold& h) {
  const LoadStep& d = options_.disturbance;
  const double t0 = time() + start;
  const double t1 = t0 + h.length;
  if (d.time >= t1) {
    x_ = motor_.advance(x_, drive, load_minus_offset_, h);
    return;
  }
  // The disturbance steps inside this interval (or already has): integrate both parts exactly.
  const double before = d.time > t0 ? d.time - t0 : 0.0;
  if (before > 0.0) x_ = motor_.advance(x_, drive + load_minus_offset_, before);
  disturbance_pending_ = false;
  load_minus_offset_ = d.amplitude - model_.offset;
  x_ = motor_.advance(x_, drive + load_minus_offset_, h.length - before);
}

Trajectory simulate_closed_loop(const PlantModel& model, const PidGains& gains, const Signal& reference,
                                const SimulationOptions& options) {
  const std::string problem = pid_gains_problem(gains);
  require(problem.empty(), "controller: " + problem);
  validate(model, options);
  const std::size_t n = sample_count(options.duration, gains.Ts);
  Trajectory out = allocate(n);
  SampledPlant plant(model, gains.Ts, options);
  PidController controller(gains);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = plant.time();
    const double r = reference.at(t);
    const double y = plant.measure();
    const double u = controller.update(r, y);
    out.time[k] = t;
    out.reference[k] = r;
    out.input[k] = u;
    out.output[k] = y;
    out.velocity[k] = plant.state().velocity;
    out.position[k] = plant.state().position;
    plant.apply(u);
  }
  return out;
}

Trajectory simulate_open_loop(const PlantModel& model, const Signal& input, double Ts,
                              const SimulationOptions& options) {
  validate(model, options);
  const std::size_t n = sample_count(options.duration, Ts);
  Trajectory out = allocate(n);
  SampledPlant plant(model, Ts, options);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = plant.time();
    const double u = input.at(t);
    out.time[k] = t;
    out.reference[k] = 0.0;
    out.input[k] = u;
    out.output[k] = plant.measure();
    out.velocity[k] = plant.state().velocity;
    out.position[k] = plant.state().position;
    plant.apply(u);
  }
  return out;
}

}  // namespace motortune
