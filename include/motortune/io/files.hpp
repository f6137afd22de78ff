// motortune I/O — whole-file reads and the output layer every command writes through.
//
// Inputs (read_text_file):
//   * a regular file, read whole, at most `max_bytes` (refused up front by its size);
//   * a FIFO or pipe (`<(zcat log.gz)`), read until it ends or passes `max_bytes`;
//   * anything else — a character or block device (/dev/zero never ends), a socket, a folder — is
//     refused with "PATH: cannot read: …".
// Outputs (write_file_atomic, OutputSet), after following a symbolic link to what it names (so the
// link is kept and its target replaced):
//   * a regular file, or a path that does not exist yet: written to a temporary file in the same
//     folder, flushed to disk and renamed into place only when complete (the permissions of a file it
//     replaces are kept), so a failure never leaves a half-written file that looks valid;
//   * an existing character device or FIFO: written straight to it, never unlinked or replaced
//     (a FIFO must already have a reader: opening it never blocks);
//   * a folder, a block device or a socket: refused ("PATH: cannot write: …").
// An OutputSet writes several files as one set: every temporary first, then the renames, under an
// exclusive flock(2) of each folder, restoring what was there if a rename fails — a failure leaves
// the old set, and concurrent writers of one folder never mix their sets.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace motortune::io {

/// Largest JSON document (model.json, gains.json, spec.json) read_text_file accepts by default.
inline constexpr std::uintmax_t kMaxDocumentBytes = 16u << 20;  // 16 MiB
/// Largest CSV log the readers accept (about 10^7 rows of three columns).
inline constexpr std::uintmax_t kMaxLogBytes = 256u << 20;  // 256 MiB

/// Reads a whole file (see above). Throws DataError naming the file when it is missing, unreadable,
/// not a file or a FIFO, or larger than `max_bytes`.
std::string read_text_file(const std::string& path, std::uintmax_t max_bytes = kMaxDocumentBytes);

/// Writes `content` to `path` (see above: atomically for a regular file, straight to a device or
/// FIFO, through a symbolic link to its target). Throws DataError "PATH: cannot write: …" on failure,
/// leaving no temporary file behind and an existing file as it was.
void write_file_atomic(const std::string& path, const std::string& content);

/// Checks, before any work is done, that `path` could be written: after following symbolic links,
/// its folder exists, is a folder and is writable, and the path itself is not a folder, a block
/// device or a socket. Throws DataError "PATH: cannot write: …" so a run with several outputs fails
/// before it writes the first one.
void check_output_path(const std::string& path);

/// The same for a folder that a command creates (with its parents): the nearest existing ancestor must
/// be a writable folder and `path`, if it exists, a folder. Throws DataError "PATH: cannot write: …".
void check_output_folder(const std::string& path);

/// A file a command reads or writes, with what names it in a message ("--model-out", "the log").
struct NamedPath {
  std::string role;
  std::string path;
};

/// Refuses (InvalidArgument, exit code 2) an output that is the same file as an input or as another
/// output — std::filesystem::equivalent for files that exist, the same resolved path for outputs
/// still to be created — naming both: "--model-out 'log.csv' is the log 'log.csv': …". Character
/// devices (/dev/null) may be named by several outputs. Empty paths and "-" (stdout) are skipped.
void check_distinct_paths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

/// Several outputs written as one set (autotune's model.json, gains.json and report.html; identify's
/// model and fit data; tune's gains and export). add() them, then commit(): every path is checked,
/// every temporary written and synced, and only then are they renamed into place, under an exclusive
/// lock of each folder; if anything fails, the temporaries are removed and files already renamed are
/// put back as they were. Devices and FIFOs in the set are written after the temporaries, before the
/// renames. Throws DataError "PATH: cannot write: …".
class OutputSet {
 public:
  void add(const std::string& path, std::string content);
  void commit();
  bool empty() const { return entries_.empty(); }

 private:
  struct Entry {
    std::string path;
    std::string content;
  };
  std::vector<Entry> entries_;
};

/// `text` for an error message, without the quotes around it: at most `max_chars` bytes of it (a
/// longer text is cut, followed by "… (N bytes)"), control characters, other non-printable bytes and
/// invalid UTF-8 escaped as \n, \r, \t, \xNN (valid UTF-8 is kept).
std::string quote_for_message(std::string_view text, std::size_t max_chars = 80);

}  // namespace motortune::io
