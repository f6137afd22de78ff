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

/// Checks, before any work is done, that `path` could be written: its folder exists and is a folder,
/// is writable, and `path` itself is not a folder. Throws DataError "PATH: cannot write: …" so a run
/// with several outputs fails before it writes the first one.
void check_output_path(const std::string& path);

/// The same for a folder that a command creates (with its parents): the nearest existing ancestor must
/// be a writable folder and `path`, if it exists, a folder. Throws DataError "PATH: cannot write: …".
void check_output_folder(const std::string& path);

}  // namespace motortune::io
