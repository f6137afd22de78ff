// "Same figures" check of identify() (issue 14 acceptance: every bundled and shared dataset gives the
// same figures before and after the split of identification into stages).
//
// The pinned values were recorded from the code before the split (commit 2845a4a, the single-file
// src/identify/identify.cpp), Release build, gcc 12, x86-64, and reproduced bit for bit by the split;
// one row was re-recorded after a deliberate change (noted at the row). Run this program with
// MOTORTUNE_GOLDEN_PRINT=1 to print the current figures in the table's own syntax.
//
// Re-recorded for issue 15 (sampling as logged): the rows of the shared FRC log (its position is held,
// refreshed every 20 ms: fitted on the fresh samples, rmse 0.193 -> 0.133) and the rob421 logs (non-
// uniform time stamps: the delay in seconds between rows, gaps by max(2 tau, 5 intervals)); every
// other row is unchanged.
//
// Re-recorded for issue 12 item 1 (uncertainty that sees model error): the stddev column only (every
// value, delay and rmse unchanged). It is now per parameter the larger of the linearized σ and the
// time-block sandwich's (src/identify/empirical_covariance.hpp): unchanged where the linearized one
// is the larger (the open-loop staircase rows with their own model, pd_z06_wn15, σ(K) of rob421),
// wider where the residuals show model error, e.g. σ(K) "open_loop_staircase none" (no friction fitted
// to a log with friction) 0.00204 -> 0.038, pid_p0_2 0.0185 -> 0.147, frc four runs 0.0415 -> 0.0798,
// gkeiel pid step 0.000418 -> 0.000958; the full old -> new list is in that commit's message.
//
// Re-recorded for issue 12 item 3 (the default horizon from the fitted τ: stages 3–5 once more on it
// where it differs from the guess's by more than 1.5×, kept where the refit's τ asks for that horizon
// again and its residual there is not worse): one row, every other unchanged. gkeiel pid step, old ->
// new: K 0.027087 -> 0.026277 (0.85 σ), τ 0.10799 -> 0.09016 (σ 0.0227 -> 0.0512), Vc 11.114 ->
// 10.193, offset 0.849 -> 1.833, rmse 0.0197 -> 0.0257 (segments of 0.2 -> 0.54 s: rmse is not
// comparable across horizons). The disturbance logs' refits run away with the horizon and are not kept.
//
// Tolerance: 1e-6 relative. The refactoring keeps every floating-point operation and its order, so
// the figures are expected to agree to the last bit; 1e-6 leaves room for a harmless re-association
// (a sum taken in another order moves a converged fit by ~1e-10 relative) and is still far below
// any change of behaviour: the smallest deliberate change of a stage (a tolerance, a sub-step count,
// the delay preference) moved these figures by 1e-4 relative or more.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "motortune/identify.hpp"
#include "support/dataset_logs.hpp"

namespace motortune {
namespace {

constexpr double kRelativeTolerance = 1e-6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kBundled = std::string(MOTORTUNE_SOURCE_DIR) + "/datasets";
const std::string kShared = MOTORTUNE_SHARED_DATASETS;

struct Golden {
  const char* name;
  double K, tau, coulomb, static_friction, offset;
  int delay_samples;
  double rmse;
  std::vector<double> stddev;  // IdentifyResult::stddev, in its order (NaN: unavailable)
};

struct Case {
  const char* name;
  const char* needs;  // file that must exist (shared datasets may be absent)
  std::function<std::vector<Experiment>()> experiments;
  IdentifyOptions options;
};

IdentifyOptions with_friction(FrictionModel friction) {
  IdentifyOptions o;
  o.friction = friction;
  return o;
}

IdentifyOptions rob421_options() {
  IdentifyOptions o;
  o.output_kind = OutputKind::kVelocity;
  o.window_end = 60.0;
  return o;
}

std::vector<Case> cases() {
  auto bundled = [](const char* file) { return [file] { return test_support::bundled_log(kBundled, file); }; };
  auto rob421 = [](const char* column) { return [column] { return test_support::rob421_log(kShared, column); }; };
  auto gkeiel = [](const char* file) { return [file] { return test_support::gkeiel_log(kShared, file); }; };
  const char* staircase = "open_loop_staircase.csv";
  std::vector<Case> c = {
      {"open_loop_staircase", staircase, bundled(staircase), {}},
      {"open_loop_staircase none", staircase, bundled(staircase), with_friction(FrictionModel::kNone)},
      {"open_loop_staircase stiction", staircase, bundled(staircase), with_friction(FrictionModel::kStiction)},
      {"open_loop_staircase asymmetric", staircase, bundled(staircase), with_friction(FrictionModel::kAsymmetric)},
      {"pd_z08_wn10", "pd_z08_wn10.csv", bundled("pd_z08_wn10.csv"), {}},
      {"pd_z06_wn15", "pd_z06_wn15.csv", bundled("pd_z06_wn15.csv"), {}},
      {"pid_p0_1", "pid_p0_1.csv", bundled("pid_p0_1.csv"), {}},
      {"pid_p0_2", "pid_p0_2.csv", bundled("pid_p0_2.csv"), {}},
      {"root_locus", "root_locus.csv", bundled("root_locus.csv"), {}},
      {"disturbance_pd", "disturbance_pd.csv", bundled("disturbance_pd.csv"), {}},
      {"disturbance_pid", "disturbance_pid.csv", bundled("disturbance_pid.csv"), {}},
      {"frc four runs",
       "frc-sysidopt-simple/sysid_data.csv",
       [] {
         return test_support::frc_log(kShared, {"slow-forward", "slow-backward", "fast-forward", "fast-backward"});
       },
       {}},
      {"rob421 vel1", "rob421-drive-pwm-steps/steps.csv", rob421("vel1_in_per_s"), rob421_options()},
      {"rob421 vel2", "rob421-drive-pwm-steps/steps.csv", rob421("vel2_in_per_s"), rob421_options()},
      {"rob421 vel3", "rob421-drive-pwm-steps/steps.csv", rob421("vel3_in_per_s"), rob421_options()},
      {"gkeiel pid step", "gkeiel-dc-motor-position/pid_step_data.csv", gkeiel("pid_step_data.csv"), {}},
      {"gkeiel relay", "gkeiel-dc-motor-position/relay_data.csv", gkeiel("relay_data.csv"), {}},
  };
  return c;
}

// Recorded at 2845a4a (see the file comment).
const std::vector<Golden>& golden() {
  static const std::vector<Golden> table = {
      {"open_loop_staircase", 4.8997283776536475, 0.084993439365934231, 0.29979464713054726, 0.29979464713054726, 2.9003888962151531e-05, 0, 0.0026594100536422196, {0.00026340775779542418, 7.2327816354904871e-06, 0.00021443556537187856, 0.0001056572392266309}},
      {"open_loop_staircase none", 4.61208762160995, 0.081353610772863211, 0, 0, 0.0075630063407502064, 0, 0.038099980884903094, {0.037961134565676159, 0.00081739978136714537, 0.027026424448589378}},
      // Re-recorded after issue 12's model choice (stiction never fits worse than Coulomb): here the
      // stiction fit's exact-model rmse was 0.00265946 against Coulomb's 0.00265941, so the Coulomb fit
      // is reported in stiction terms (static = coulomb, its σ widened by the static probe). Every
      // other row is unchanged by the issue-12 changes (the time snapping included).
      {"open_loop_staircase stiction", 4.8997283776536475, 0.084993439365934231, 0.29979464713054726, 0.29979464713054726, 2.9003888962151531e-05, 0, 0.0026594100536422196, {0.00026340775779542418, 7.2327816354904871e-06, 0.00021443556537187856, 0.14989732356527363, 0.0001056572392266309}},
      {"open_loop_staircase asymmetric", 4.8997283832558356, 0.084993439436301874, 0.29979465259958382, 0.29979465259958382, 2.9005518359465077e-05, 0, 0.0026594100536419664, {0.00026340775817731217, 7.232781643512909e-06, 0.00025231325648542892, 0.00022501144028942312}},
      {"pd_z08_wn10", 4.898174009640142, 0.08498059354862382, 0.023471205697493287, 0.023471205697493287, 0.27648402260195615, 0, 0.0007228540474264073, {0.022208834011276428, 0.00073214887908690381, kNaN, kNaN}},
      {"pd_z06_wn15", 4.9007126570143251, 0.085428510598988788, 0.34918531566292549, 0.34918531566292549, -0.048621647436370027, 0, 0.00051507397627046595, {0.0080562046412749576, 0.00023574505875428671, kNaN, kNaN}},
      {"pid_p0_1", 4.9206740286735915, 0.085515355263729234, 0.30302965678832283, 0.30302965678832283, 0.0030755028374203977, 0, 0.0014677363327135582, {0.024310752169100707, 0.00070780686060519676, 0.0033329774881676539, 0.0032791993775785652}},
      {"pid_p0_2", 4.8994702592593935, 0.086025505762951648, 0.3014758276631101, 0.3014758276631101, 0.00045694016445366019, 0, 0.0014931982805108455, {0.14653497960915732, 0.0040660615434726464, 0.021481202555271063, 0.020354512624210331}},
      {"root_locus", 4.7026085801964896, 0.084610587157150002, 0.30179650915568168, 0.30179650915568168, 0.0038090873853655837, 5, 0.0011895508108516249, {0.014625985786116917, 0.00053788816629502933, 0.0017812195577732559, 0.0012976460570957406}},
      {"disturbance_pd", 83627.600510296528, 5943.3350260319576, 1.1681975684552464, 1.1681975684552464, 1.1221294896930218, 8, 0.0042352521635367589, {1616395187.3888061, 114869664.64359832, 1.0954961963878254, 1.0925631533542302}},
      {"disturbance_pid", 11.55838851245251, 0.86089677100197315, 1.0693767096196698, 1.0693767096196698, 0.7852135134496977, 5, 0.0053886915764096406, {7.3055141538364801, 0.7812352351274463, 0.010633266018499685, 0.015828594911847096}},
      {"frc four runs", 9.1174845588153133, 0.060256451632137858, 0.72627572590376266, 0.72627572590376266, 0.027706533641710804, 0, 0.1332447201241316, {0.079817731697779989, 0.0073038788860565213, 0.017840366006869786, 0.011927107753187845}},
      {"rob421 vel1", 15.58411514459994, 0.11735569747737475, 0.62012870832797218, 0.62012870832797218, -0.0033534493048491269, 1, 0.55673052969638148, {2.5161904260398327, 0.027371474101861845, 0.025803456035611464, 0.0092407566203080334}},
      {"rob421 vel2", 17.168485142728517, 0.14946912371060472, 0.46036057298998651, 0.46036057298998651, -0.0067948011492135621, 0, 0.67600430248839416, {2.6839290484296967, 0.050856757845617495, 0.018862785824055612, 0.0095479576190941849}},
      {"rob421 vel3", 17.152620794551076, 0.13528096148343835, 0.38445731487752499, 0.38445731487752499, -0.016494038091613143, 0, 0.8214517979619349, {3.4647722586842633, 0.042254578089132716, 0.031214087069968574, 0.012419863454583834}},
      {"gkeiel pid step", 0.026277209103138219, 0.090164555343207275, 10.192966335788849, 10.192966335788849, 1.8332298062630163, 0, 0.025736251494869043, {0.00089694722784723494, 0.051168315274726012, 0.58868591888455402, 0.77279503146790074}},
      {"gkeiel relay", 0.28399363423620572, 0.007015406669866984, 65.045164834913749, 65.045164834913749, -0.099619049757961542, 0, 0.024334880119886222, {0.064287166806670681, 0.00058327694928638353, 7.8941751844245589, 0.15285133772365778}},
  };
  return table;
}

bool close(double actual, double expected) {
  if (std::isnan(expected)) return std::isnan(actual);
  if (expected == 0.0) return actual == 0.0;
  return std::fabs(actual - expected) <= kRelativeTolerance * std::fabs(expected);
}

void print_row(const char* name, const IdentifyResult& r) {
  std::printf("      {\"%s\", %.17g, %.17g, %.17g, %.17g, %.17g, %d, %.17g, {", name, r.plant.K, r.plant.tau,
              r.plant.coulomb, r.plant.static_friction, r.plant.offset, r.delay_samples, r.fit.rmse);
  for (std::size_t i = 0; i < r.stddev.size(); ++i) {
    if (std::isnan(r.stddev[i])) std::printf("%skNaN", i ? ", " : "");
    else std::printf("%s%.17g", i ? ", " : "", r.stddev[i]);
  }
  std::printf("}},\n");
}

TEST(IdentifyGolden, EveryDatasetGivesThePinnedFigures) {
  const bool print = std::getenv("MOTORTUNE_GOLDEN_PRINT") != nullptr;
  std::size_t run = 0, skipped = 0;
  for (const Case& c : cases()) {
    const bool shared = std::string(c.needs).find('/') != std::string::npos;
    if (!std::filesystem::exists((shared ? kShared : kBundled) + "/" + c.needs)) {
      ++skipped;
      continue;
    }
    const IdentifyResult r = identify(c.experiments(), c.options);
    ++run;
    if (print) {
      print_row(c.name, r);
      continue;
    }
    const Golden* g = nullptr;
    for (const Golden& row : golden())
      if (std::string(row.name) == c.name) g = &row;
    ASSERT_NE(g, nullptr) << c.name << ": no pinned figures";
    SCOPED_TRACE(c.name);
    EXPECT_PRED2(close, r.plant.K, g->K);
    EXPECT_PRED2(close, r.plant.tau, g->tau);
    EXPECT_PRED2(close, r.plant.coulomb, g->coulomb);
    EXPECT_PRED2(close, r.plant.static_friction, g->static_friction);
    EXPECT_PRED2(close, r.plant.offset, g->offset);
    EXPECT_EQ(r.delay_samples, g->delay_samples);
    EXPECT_PRED2(close, r.fit.rmse, g->rmse);
    ASSERT_EQ(r.stddev.size(), g->stddev.size());
    for (std::size_t i = 0; i < r.stddev.size(); ++i) EXPECT_PRED2(close, r.stddev[i], g->stddev[i]) << r.names[i];
  }
  if (skipped > 0 && run > 0 && !print)
    std::printf("  %zu case(s) skipped: shared datasets absent from %s\n", skipped, kShared.c_str());
  if (run == 0) GTEST_SKIP() << "no dataset found (bundled in " << kBundled << ", shared in " << kShared << ")";
}

}  // namespace
}  // namespace motortune
