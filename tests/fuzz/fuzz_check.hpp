// motortune fuzz targets — shared helpers.
//
// Each fuzz_<target>.cpp defines LLVMFuzzerTestOneInput. A motortune::Error (DataError,
// InvalidArgument) is the reader's documented answer to bad input and is caught; anything else that
// escapes (std::out_of_range, a nlohmann exception, std::bad_alloc) or a failed FUZZ_CHECK is a finding.
// The same files build as the libFuzzer binaries (clang, MOTORTUNE_BUILD_FUZZERS) and as replay tests
// linked with replay_main.cpp (any compiler), which feed them the corpus and the regressions.
#pragma once

#include <cstdio>
#include <cstdlib>

/// Invariant of a successful read; a violation aborts (also in Release builds, unlike assert).
#define FUZZ_CHECK(condition)                                                                  \
  do {                                                                                         \
    if (!(condition)) {                                                                        \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                            \
    }                                                                                          \
  } while (false)
