// motortune — the vocabulary of logged runs: an Experiment (time, input, output samples and where they
// came from) and what its output measures. Plain value types below every algorithm: the log readers
// (io/log_reader.hpp) make them, identification (identify.hpp) and the report use them.
//
// Units: the log's own after scaling — input [in] (default V), output [out] (default rad, or rad/s
// for velocity logs), time [s].
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace motortune {

/// What the output column measures: a position θ [out] or a velocity ω [out/s].
enum class OutputKind { kPosition, kVelocity };

/// "position" | "velocity". The parser returns false for an unknown name (`kind` unchanged).
inline const char* to_string(OutputKind kind) { return kind == OutputKind::kVelocity ? "velocity" : "position"; }
inline bool parse_output_kind(const std::string& name, OutputKind& kind) {
  if (name == "position") kind = OutputKind::kPosition;
  else if (name == "velocity") kind = OutputKind::kVelocity;
  else return false;
  return true;
}

/// One experiment: a contiguous run with its own initial state.
struct Experiment {
  std::string source;               ///< name used in messages, e.g. "run.csv" or "run.csv [test=fast]"
  std::vector<double> time;         ///< t_k, strictly increasing [s]
  std::vector<double> input;        ///< u_k, held until t_{k+1} [in]
  std::vector<double> output;       ///< y_k: θ [out] or ω [out/s] per OutputKind
  std::vector<std::size_t> line;    ///< 1-based file line of each sample (empty: messages use the index)
  std::size_t time_column = 0;      ///< 1-based column of t in the file (0: generated / unknown)
  std::size_t input_column = 0;     ///< 1-based column of u (0: unknown)
  std::size_t output_column = 0;    ///< 1-based column of y (0: unknown)
};

}  // namespace motortune
