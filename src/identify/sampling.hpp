// Identification: how the log was sampled, told truthfully, and the hints about its units.
//
// sampling_summary — In: the fit data on its final segments. Out: SamplingSummary (identify_types.hpp):
//   median, range and a log-spaced histogram of the row intervals, the gap rule's threshold and the
//   gaps it found, the refresh period of a held output.
// sampling_warnings — In: the fit data and the result. Out: typed warnings appended to the result:
//   kHeldSamples when the output was held (fitted on the fresh samples, fit_data.hpp), and
//   kImplausibleUnits when a fitted constant is absurd in the stated units — τ above kTauAbsurd
//   (a DC motor's mechanical time constant is milliseconds to seconds: a log's time in ms or µs read
//   as seconds, e.g. τ = 6.2e5 s from micros()), or τ below kTauTiny with a median interval below
//   1 µs (time in s read as µs is rarer but named too). The hint names the --time-scale that brings the
//   median interval and τ into the plausible ranges.
#pragma once

#include "fit_data.hpp"

namespace motortune::identification {

constexpr double kTauAbsurd = 100.0;  // [s]
constexpr double kTauTiny = 1e-5;     // [s]
constexpr int kHistogramBins = 8;

SamplingSummary sampling_summary(const FitData& data);

void sampling_warnings(const FitData& data, IdentifyResult& result);

}  // namespace motortune::identification
