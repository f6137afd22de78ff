// A crash smoke test, not fuzzing: replays the corpus and the regression inputs of one fuzz target
// through its entry function, so that every CI build (any compiler, no libFuzzer) runs them. It finds
// only what makes a known input crash, abort or throw; new inputs come from scripts/fuzz.sh. Folders: MOTORTUNE_FUZZ_CORPUS and
// MOTORTUNE_FUZZ_REGRESSIONS (compile definitions; a missing folder is skipped). A crash, an abort from
// FUZZ_CHECK or an escaping exception fails the test program.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size);

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> input_files() {
  std::vector<fs::path> files;
  for (const char* folder : {MOTORTUNE_FUZZ_CORPUS, MOTORTUNE_FUZZ_REGRESSIONS}) {
    if (!fs::is_directory(folder)) continue;
    for (const auto& entry : fs::directory_iterator(folder))
      if (entry.is_regular_file() && entry.path().filename().string().front() != '.') files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzCrashSmoke, CorpusAndRegressionsDoNotCrash) {
  const std::vector<fs::path> files = input_files();
  ASSERT_FALSE(files.empty()) << "no inputs in " << MOTORTUNE_FUZZ_CORPUS;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
  std::printf("replayed %zu inputs\n", files.size());
}

}  // namespace
