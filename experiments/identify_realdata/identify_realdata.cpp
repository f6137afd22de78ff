// Real-data experiment: does identify's reported σ cover the spread of its estimates across parts of
// the same real log (halves, quarters) and across the two logs of a pair?
//
// For each shared dataset (../shared/datasets, read by tests/support/dataset_logs.hpp as the command
// line reads them; the options of tests/test_identify_golden.cpp) it fits the whole log, each half
// and each quarter (every experiment cut into 2 or 4 pieces by sample index, the k-th pieces fitted
// together) and, where one exists, the two logs of a pair. Per part and parameter (K, τ) it prints
//   z = |x_part − x_full| / sqrt(σ_part² + σ_full²)
// once with the linearized σ and once with the reported σ (the larger of linearized and empirical),
// and whether every part is within kCovered of the whole log; for a pair (two logs of the same motor)
// z = |x_a − x_b| / sqrt(σ_a² + σ_b²).
// Usage: identify_realdata [dataset-dir]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/identify.hpp"
#include "support/dataset_logs.hpp"

using namespace motortune;

namespace {

constexpr double kCovered = 3.0;  // z ≤ 3: the reported σ covers the part's deviation
std::string g_shared = MOTORTUNE_SHARED_DATASETS "/";

// The logs as the command line reads them (tests/support/dataset_logs.hpp).
std::vector<Experiment> gkeiel(const std::string& file) { return test_support::gkeiel_log(g_shared, file); }

std::vector<Experiment> frc(const std::vector<std::string>& tests) { return test_support::frc_log(g_shared, tests); }

// The first 60 s (the golden test's window_end 60), cut here so that the parts cut that window.
std::vector<Experiment> rob421(const char* column) {
  std::vector<Experiment> all = test_support::rob421_log(g_shared, column);
  for (Experiment& e : all) {
    std::size_t n = 0;
    while (n < e.time.size() && e.time[n] <= 60.0) ++n;
    e.time.resize(n);
    e.input.resize(n);
    e.output.resize(n);
    e.line.resize(n);
  }
  return all;
}

IdentifyOptions rob421_options() {
  IdentifyOptions o;
  o.output_kind = OutputKind::kVelocity;
  return o;
}

// The k-th of `parts` pieces (by sample index) of every experiment.
std::vector<Experiment> piece(const std::vector<Experiment>& all, int k, int parts) {
  std::vector<Experiment> out;
  for (const Experiment& e : all) {
    const std::size_t n = e.time.size();
    const std::size_t from = n * static_cast<std::size_t>(k) / static_cast<std::size_t>(parts);
    const std::size_t to = n * static_cast<std::size_t>(k + 1) / static_cast<std::size_t>(parts);
    Experiment p;
    p.source = e.source + " part " + std::to_string(k + 1) + "/" + std::to_string(parts);
    p.time.assign(e.time.begin() + static_cast<std::ptrdiff_t>(from), e.time.begin() + static_cast<std::ptrdiff_t>(to));
    p.input.assign(e.input.begin() + static_cast<std::ptrdiff_t>(from), e.input.begin() + static_cast<std::ptrdiff_t>(to));
    p.output.assign(e.output.begin() + static_cast<std::ptrdiff_t>(from),
                    e.output.begin() + static_cast<std::ptrdiff_t>(to));
    out.push_back(std::move(p));
  }
  return out;
}

struct Estimate {
  bool ok = false;
  std::string why;
  double value[2] = {0, 0}, linearized[2] = {0, 0}, reported[2] = {0, 0}, empirical[2] = {0, 0};
  std::size_t groups = 0;
};

Estimate fit(const std::vector<Experiment>& experiments, const IdentifyOptions& options) {
  Estimate e;
  try {
    const IdentifyResult r = identify(experiments, options);
    for (int i = 0; i < 2; ++i) {
      const auto at = static_cast<std::size_t>(i);
      e.value[i] = r.values[at];
      e.linearized[i] = r.stddev_linearized[at];
      e.empirical[i] = r.stddev_empirical[at];
      e.reported[i] = r.stddev[at];
    }
    e.groups = r.stddev_groups;
    e.ok = std::isfinite(e.reported[0]) && std::isfinite(e.reported[1]);
    if (!e.ok) e.why = "no stddev";
  } catch (const Error& error) {
    e.why = error.what();
  }
  return e;
}

double z(double a, double sa, double b, double sb) { return std::fabs(a - b) / std::hypot(sa, sb); }

struct Tally {
  int parts = 0, covered_linearized = 0, covered_reported = 0;
};

void compare(const char* label, const Estimate& part, const Estimate& whole, Tally& tally) {
  if (!part.ok) {
    std::printf("  %-22s  not fitted (%s)\n", label, part.why.substr(0, 80).c_str());
    return;
  }
  double zl[2], zr[2];
  for (int i = 0; i < 2; ++i) {
    zl[i] = z(part.value[i], part.linearized[i], whole.value[i], whole.linearized[i]);
    zr[i] = z(part.value[i], part.reported[i], whole.value[i], whole.reported[i]);
  }
  std::printf("  %-22s  K %-11.5g ± %-9.2g z_lin %7.2f z_rep %6.2f | tau %-11.5g ± %-9.2g z_lin %7.2f z_rep %6.2f\n",
              label, part.value[0], part.reported[0], zl[0], zr[0], part.value[1], part.reported[1], zl[1], zr[1]);
  ++tally.parts;
  tally.covered_linearized += zl[0] <= kCovered && zl[1] <= kCovered;
  tally.covered_reported += zr[0] <= kCovered && zr[1] <= kCovered;
}

void dataset(const char* name, const char* needs, const std::function<std::vector<Experiment>()>& experiments,
             const IdentifyOptions& options, const std::function<std::vector<Experiment>()>& pair_a = nullptr,
             const std::function<std::vector<Experiment>()>& pair_b = nullptr) {
  if (!std::filesystem::exists(g_shared + needs)) {
    std::printf("%s: skipped (%s%s absent)\n", name, g_shared.c_str(), needs);
    return;
  }
  const std::vector<Experiment> all = experiments();
  const Estimate whole = fit(all, options);
  if (!whole.ok) {
    std::printf("%s: whole log not fitted (%s)\n", name, whole.why.c_str());
    return;
  }
  std::printf("%s: whole log K %.6g (σ linearized %.2g, empirical %.2g, reported %.2g), tau %.6g (σ %.2g, %.2g, "
              "%.2g), %zu groups\n", name, whole.value[0], whole.linearized[0], whole.empirical[0], whole.reported[0],
              whole.value[1], whole.linearized[1], whole.empirical[1], whole.reported[1], whole.groups);
  Tally tally;
  for (int parts : {2, 4})
    for (int k = 0; k < parts; ++k) {
      const std::string label = (parts == 2 ? "half " : "quarter ") + std::to_string(k + 1);
      compare(label.c_str(), fit(piece(all, k, parts), options), whole, tally);
    }
  std::printf("  covered (z ≤ %.0f for K and tau) of %d parts: linearized %d, reported %d\n", kCovered, tally.parts,
              tally.covered_linearized, tally.covered_reported);
  if (pair_a && pair_b) {
    const Estimate one = fit(pair_a(), options), other = fit(pair_b(), options);
    if (!one.ok || !other.ok) {
      std::printf("  pair: not fitted (%s)\n", (one.ok ? other.why : one.why).c_str());
      return;
    }
    double zl[2], zr[2];
    for (int i = 0; i < 2; ++i) {
      zl[i] = z(other.value[i], other.linearized[i], one.value[i], one.linearized[i]);
      zr[i] = z(other.value[i], other.reported[i], one.value[i], one.reported[i]);
    }
    std::printf("  pair: K %.6g ± %.2g vs %.6g ± %.2g z_lin %.2f z_rep %.2f | tau %.6g ± %.2g vs %.6g ± %.2g z_lin "
                "%.2f z_rep %.2f: covered linearized %s, reported %s\n", one.value[0], one.reported[0], other.value[0],
                other.reported[0], zl[0], zr[0], one.value[1], one.reported[1], other.value[1], other.reported[1], zl[1],
                zr[1], zl[0] <= kCovered && zl[1] <= kCovered ? "yes" : "no",
                zr[0] <= kCovered && zr[1] <= kCovered ? "yes" : "no");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) g_shared = std::string(argv[1]) + "/";
  dataset("frc-sysidopt-simple (four runs; pair: slow vs fast runs)", "frc-sysidopt-simple/sysid_data.csv",
          [] { return frc({"slow-forward", "slow-backward", "fast-forward", "fast-backward"}); }, {},
          [] { return frc({"slow-forward", "slow-backward"}); }, [] { return frc({"fast-forward", "fast-backward"}); });
  dataset("gkeiel-dc-motor-position pid_step (pair: relay)", "gkeiel-dc-motor-position/pid_step_data.csv",
          [] { return gkeiel("pid_step_data.csv"); }, {}, [] { return gkeiel("pid_step_data.csv"); },
          [] { return gkeiel("relay_data.csv"); });
  dataset("gkeiel-dc-motor-position relay", "gkeiel-dc-motor-position/relay_data.csv",
          [] { return gkeiel("relay_data.csv"); }, {});
  for (const char* column : {"vel1_in_per_s", "vel2_in_per_s", "vel3_in_per_s"}) {
    const std::string name = std::string("rob421-drive-pwm-steps ") + column + " (first 60 s)";
    dataset(name.c_str(), "rob421-drive-pwm-steps/steps.csv", [column] { return rob421(column); }, rob421_options());
  }
  return 0;
}
