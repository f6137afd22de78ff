// The bundled datasets are reproducible: re-running the documented commands gives the same bytes.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/cli_run.hpp"

namespace motortune {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::slurp;

const fs::path kDatasets = fs::path(MOTORTUNE_SOURCE_DIR) / "datasets";

// Byte equality, reported as the first line that differs (a whole log in a failure message helps no one).
::testing::AssertionResult same_bytes(const fs::path& made, const fs::path& bundled) {
  const std::string a = slurp(made), b = slurp(bundled);
  if (a == b) return ::testing::AssertionSuccess();
  std::size_t line = 1, start = 0, i = 0;
  for (; i < a.size() && i < b.size() && a[i] == b[i]; ++i)
    if (a[i] == '\n') {
      ++line;
      start = i + 1;
    }
  auto line_of = [&](const std::string& s) { return s.substr(start, s.find('\n', start) - start); };
  return ::testing::AssertionFailure() << bundled.filename() << " differs from a fresh run at line " << line
                                       << ":\n  fresh:   " << line_of(a) << "\n  bundled: " << line_of(b)
                                       << "\n(regenerate with datasets/make_datasets.sh if the simulator changed on purpose)";
}

TEST(Datasets, DesignCommandReproducesTheBundledGains) {
  const fs::path out = testing::scratch_dir("datasets") / "pd_z06_wn15.json";
  const auto r = run_cli("design pd --K 4.9 --tau 0.085 --zeta 0.6 --wn 15 --Ts 0.001 --u-max 12 --Tf 0 -o '" +
                         out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(same_bytes(out, kDatasets / "gains" / "pd_z06_wn15.json"));
}

TEST(Datasets, ClosedLoopDisturbanceLogIsReproduced) {
  const fs::path out = testing::scratch_dir("datasets") / "disturbance_pid.csv";
  const auto r = run_cli("simulate --model '" + (kDatasets / "lab_plant.model.json").string() + "' --gains '" +
                         (kDatasets / "gains" / "pid_p0_2.json").string() +
                         "' --step 1 --duration 6 --disturbance 3,-1.5 -o '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(same_bytes(out, kDatasets / "disturbance_pid.csv"));
}

TEST(Datasets, NoisyOpenLoopStaircaseIsReproduced) {
  const fs::path out = testing::scratch_dir("datasets") / "open_loop_staircase.csv";
  const auto r = run_cli("simulate --model '" + (kDatasets / "lab_plant.model.json").string() +
                         "' --sample-time 0.001 --duration 8 --input "
                         "'staircase:levels=1/-1/2/-2/3/-3/4/-4/6/-6/8/-8/0,hold=0.6' --noise 0.002 --seed 7 -o '" +
                         out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(same_bytes(out, kDatasets / "open_loop_staircase.csv"));
}

}  // namespace
}  // namespace motortune
