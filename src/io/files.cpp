#include "motortune/io/files.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "motortune/error.hpp"

namespace motortune::io {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int error) { return std::strerror(error); }

/// Closes the stream on scope exit unless released; the stream is closed at most once.
class FileCloser {
 public:
  explicit FileCloser(std::FILE* file) : file_(file) {}
  ~FileCloser() {
    if (file_ != nullptr) std::fclose(file_);
  }
  FileCloser(const FileCloser&) = delete;
  FileCloser& operator=(const FileCloser&) = delete;
  /// Closes now and returns whether the close succeeded (a deferred write error shows up here).
  bool close() {
    const int status = std::fclose(file_);
    file_ = nullptr;
    return status == 0;
  }

 private:
  std::FILE* file_;
};

/// Unique in the folder: per process (pid) and per call (counter), so concurrent writers of the same
/// destination, in threads or processes, never share a temporary file.
fs::path temporary_path_for(const fs::path& destination) {
  static std::atomic<unsigned long> counter{0};
  const unsigned long call = counter.fetch_add(1);
  std::string name = ".";  // hidden, so a directory listing does not show half-written outputs
  name += destination.filename().string();
  name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(call);
  return destination.parent_path() / name;
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw DataError(path + ": cannot open: " + errno_text(EISDIR));
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw DataError(path + ": cannot open: " + errno_text(errno));
  FileCloser closer(file);
  std::string content;
  const auto size = fs::file_size(path, ec);
  if (!ec) content.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  while (true) {
    const std::size_t got = std::fread(buffer, 1, sizeof buffer, file);
    content.append(buffer, got);
    if (got < sizeof buffer) break;
  }
  if (std::ferror(file)) throw DataError(path + ": cannot read: " + errno_text(errno));
  return content;
}

void check_output_path(const std::string& path) {
  const fs::path destination(path);
  if (path.empty() || !destination.has_filename())
    throw DataError(path + ": cannot write: not a file name");
  std::error_code ec;
  if (fs::is_directory(destination, ec)) throw DataError(path + ": cannot write: " + errno_text(EISDIR));
  const fs::path folder = destination.parent_path().empty() ? fs::path(".") : destination.parent_path();
  if (!fs::exists(folder, ec))
    throw DataError(path + ": cannot write: folder '" + folder.string() + "' does not exist");
  if (!fs::is_directory(folder, ec))
    throw DataError(path + ": cannot write: '" + folder.string() + "' is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw DataError(path + ": cannot write: folder '" + folder.string() + "': " + errno_text(errno));
}

void check_output_folder(const std::string& path) {
  if (path.empty()) throw DataError(path + ": cannot write: not a folder name");
  std::error_code ec;
  fs::path folder(path);
  if (fs::exists(folder, ec)) {
    if (!fs::is_directory(folder, ec)) throw DataError(path + ": cannot write: not a folder");
  } else {
    // The nearest existing ancestor is where the new folders will be created.
    while (!folder.empty() && folder.has_relative_path() && !fs::exists(folder, ec)) folder = folder.parent_path();
    if (folder.empty()) folder = ".";
    if (!fs::is_directory(folder, ec))
      throw DataError(path + ": cannot write: '" + folder.string() + "' is not a folder");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw DataError(path + ": cannot write: folder '" + folder.string() + "': " + errno_text(errno));
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const fs::path destination(path);
  if (path.empty() || !destination.has_filename())
    throw DataError(path + ": cannot write: not a file name");
  const fs::path temporary = temporary_path_for(destination);
  const auto fail = [&](const std::string& reason) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw DataError(path + ": cannot write: " + reason);
  };

  // "x": exclusive creation, never truncates a file that happens to have the temporary's name.
  std::FILE* file = std::fopen(temporary.c_str(), "wbx");
  if (file == nullptr) {
    const int error = errno;
    throw DataError(path + ": cannot write: cannot create " + temporary.string() + ": " + errno_text(error));
  }
  FileCloser closer(file);
  if (std::fwrite(content.data(), 1, content.size(), file) != content.size()) fail(errno_text(errno));
  if (std::fflush(file) != 0) fail(errno_text(errno));
  // The data must be on disk before the rename makes it visible, or a crash could leave an empty
  // file under the final name.
  if (::fsync(::fileno(file)) != 0) fail(errno_text(errno));
  if (!closer.close()) fail(errno_text(errno));

  std::error_code ec;
  fs::rename(temporary, destination, ec);
  if (ec) fail(ec.message());
}

}  // namespace motortune::io
