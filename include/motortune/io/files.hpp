// motortune I/O — whole-file reads and atomic writes.
//
// Outputs are written to a temporary file in the destination's folder and renamed into place only
// when complete, so a failure never leaves a half-written file that looks valid.
#pragma once

#include <string>

namespace motortune::io {

/// Reads a whole file. Throws DataError naming the file when it is missing or unreadable.
std::string read_text_file(const std::string& path);

/// Writes `content` to `path` atomically (temporary file + rename). Throws DataError on failure,
/// leaving no temporary file behind.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace motortune::io
