#include "motortune/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#include "motortune/error.hpp"
#include "motortune/format.hpp"

namespace motortune::io {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxLinkHops = 40;  // as the kernel's MAXSYMLINKS

std::string errno_text(int error) { return std::strerror(error); }

[[noreturn]] void cannot_write(const std::string& path, const std::string& reason) {
  throw DataError(path + ": cannot write: " + reason);
}

std::string size_text(std::uintmax_t bytes) {
  if (bytes >= (1u << 20)) return format_fixed(static_cast<double>(bytes) / static_cast<double>(1u << 20), 1) + " MiB";
  return std::to_string(bytes) + " bytes";
}

/// What a path names, the way the output layer treats it.
enum class Kind { kMissing, kRegular, kFolder, kCharDevice, kFifo, kBlockDevice, kSocket, kError };

struct Target {
  fs::path path;        ///< the file finally named, symbolic links followed
  Kind kind = Kind::kMissing;
  struct stat status{};
  int error = 0;        ///< errno of stat() for kError
};

/// Follows the symbolic links of the last component (a link to a link to …). Stops where the chain
/// ends, also at a dangling link's target (to be created). `loop` is set after kMaxLinkHops hops.
fs::path follow_links(const std::string& path, bool& loop) {
  fs::path p(path);
  loop = false;
  for (int hops = 0; hops < kMaxLinkHops; ++hops) {
    struct stat st{};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::error_code ec;
    fs::path target = fs::read_symlink(p, ec);
    if (ec || target.empty()) return p;
    if (target.is_relative()) target = p.parent_path() / target;
    p = target;
  }
  loop = true;
  return p;
}

Kind kind_of(mode_t m) {
  return S_ISREG(m) ? Kind::kRegular
         : S_ISDIR(m) ? Kind::kFolder
         : S_ISCHR(m) ? Kind::kCharDevice
         : S_ISFIFO(m) ? Kind::kFifo
         : S_ISBLK(m) ? Kind::kBlockDevice
                      : Kind::kSocket;
}

Target inspect(const std::string& path) {
  Target t;
  bool loop = false;
  const fs::path followed = follow_links(path, loop);
  if (::stat(path.c_str(), &t.status) == 0) {
    t.kind = kind_of(t.status.st_mode);
    // A device, FIFO or folder is opened by the name given: the kernel follows links, including the
    // "magic" ones of /dev/stdout and /dev/fd/N (`-o >(gzip > run.csv.gz)`) whose text is no path.
    t.path = path;
    if (t.kind != Kind::kRegular) return t;
    // A regular file is replaced where it lives, so a link to it stays a link.
    struct stat there{};
    if (!loop && ::stat(followed.c_str(), &there) == 0 && there.st_dev == t.status.st_dev &&
        there.st_ino == t.status.st_ino) {
      t.path = followed;
      return t;
    }
    t.kind = Kind::kError;  // a link whose text does not name its file (a deleted file's /proc link)
    t.error = ENOENT;
    return t;
  }
  t.error = errno;
  t.path = followed;
  if (loop) t.error = ELOOP;
  // Missing, or a dangling link: the file is created where the (last) link points.
  t.kind = t.error == ENOENT ? Kind::kMissing : Kind::kError;
  return t;
}

/// The folder a regular output is created in ("." for a bare file name).
fs::path folder_of(const fs::path& target) {
  return target.parent_path().empty() ? fs::path(".") : target.parent_path();
}

/// " (the target of the symbolic link)" when `path` was reached through a link.
std::string via_link(const std::string& path, const Target& t) {
  return t.path == fs::path(path) ? std::string() : " (the target '" + t.path.string() + "' of the symbolic link)";
}

/// Writes all of `content` to `fd`; false with errno set on failure.
bool write_all(int fd, const std::string& content) {
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (n == 0) {
      errno = EIO;
      return false;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

/// Unique in the folder: per process (pid) and per call (counter), so concurrent writers of the same
/// destination, in threads or processes, never share a temporary file.
fs::path sibling_path(const fs::path& destination, const char* what) {
  static std::atomic<unsigned long> counter{0};
  const unsigned long call = counter.fetch_add(1);
  std::string name = ".";  // hidden, so a directory listing does not show half-written outputs
  name += destination.filename().string();
  name += std::string(".") + what + "." + std::to_string(::getpid()) + "." + std::to_string(call);
  return destination.parent_path() / name;
}

/// An exclusive flock(2) of a folder, released on destruction. Best effort: a folder that cannot be
/// opened for reading is written unlocked.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& folder) {
    fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) return;
    while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

void sync_folder(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

/// Writes straight to an existing character device or FIFO: no O_CREAT, no O_TRUNC, never unlinked.
void write_straight(const std::string& path, const Target& t, const std::string& content) {
  const bool fifo = t.kind == Kind::kFifo;
  // A FIFO is opened without blocking: with no reader that fails (ENXIO) instead of waiting forever.
  const int fd = ::open(t.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | (fifo ? O_NONBLOCK : 0));
  if (fd < 0) {
    const int error = errno;
    if (fifo && error == ENXIO) cannot_write(path, "a FIFO with no reader" + via_link(path, t));
    cannot_write(path, errno_text(error) + via_link(path, t));
  }
  if (fifo) {
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0) (void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  }
  const bool written = write_all(fd, content);
  const int error = errno;
  const bool closed = ::close(fd) == 0;
  if (!written) cannot_write(path, errno_text(error) + via_link(path, t));
  if (!closed) cannot_write(path, errno_text(errno) + via_link(path, t));
}

}  // namespace

std::string read_text_file(const std::string& path, std::uintmax_t max_bytes) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) throw DataError(path + ": cannot open: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw DataError(path + ": cannot open: " + errno_text(EISDIR));
  if (S_ISCHR(st.st_mode))
    throw DataError(path + ": cannot read: a character device, not a file (a device such as /dev/zero never ends)");
  if (S_ISBLK(st.st_mode)) throw DataError(path + ": cannot read: a block device, not a file");
  if (S_ISSOCK(st.st_mode)) throw DataError(path + ": cannot read: a socket, not a file");
  const bool regular = S_ISREG(st.st_mode);
  const auto too_large = [&](const std::string& size) {
    return DataError(path + ": cannot read: " + size + " is more than the " + size_text(max_bytes) +
                     " this reader accepts");
  };
  if (regular && static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw too_large(size_text(static_cast<std::uintmax_t>(st.st_size)));
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw DataError(path + ": cannot open: " + errno_text(errno));
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(file, &std::fclose);
  std::string content;
  if (regular) content.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  while (true) {
    const std::size_t got = std::fread(buffer, 1, sizeof buffer, file);
    content.append(buffer, got);
    // A FIFO (or a file growing while it is read) is stopped at the limit, not read to exhaustion.
    if (content.size() > max_bytes) throw too_large(regular ? "the file" : "the stream (it may never end)");
    if (got < sizeof buffer) break;
  }
  if (std::ferror(file)) throw DataError(path + ": cannot read: " + errno_text(errno));
  return content;
}

void check_output_path(const std::string& path) {
  const fs::path destination(path);
  if (path.empty() || !destination.has_filename()) cannot_write(path, "not a file name");
  const Target t = inspect(path);
  switch (t.kind) {
    case Kind::kFolder: cannot_write(path, errno_text(EISDIR) + via_link(path, t));
    case Kind::kBlockDevice: cannot_write(path, "a block device: motortune does not write to disks" + via_link(path, t));
    case Kind::kSocket: cannot_write(path, "a socket" + via_link(path, t));
    case Kind::kCharDevice:
    case Kind::kFifo: return;  // written straight to (a FIFO's reader is checked when it is opened)
    case Kind::kError:
      if (t.error == ELOOP) cannot_write(path, errno_text(ELOOP));
      break;  // the folder checks below say more (a path below a file, a folder without permission)
    case Kind::kMissing:
    case Kind::kRegular: break;
  }
  if (!t.path.has_filename()) cannot_write(path, "not a file name" + via_link(path, t));
  const fs::path folder = folder_of(t.path);
  std::error_code ec;
  if (!fs::exists(folder, ec))
    cannot_write(path, "folder '" + folder.string() + "' does not exist" + via_link(path, t));
  if (!fs::is_directory(folder, ec)) {
    std::string reason = "'";  // (built up: GCC 12 warns wrongly about "'" + std::string)
    reason += folder.string();
    reason += "' is not a folder";
    cannot_write(path, reason + via_link(path, t));
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    cannot_write(path, "folder '" + folder.string() + "': " + errno_text(errno) + via_link(path, t));
  if (t.kind == Kind::kError) cannot_write(path, errno_text(t.error) + via_link(path, t));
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

void check_distinct_paths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  struct Resolved {
    const NamedPath* named = nullptr;
    bool exists = false;
    bool device = false;  // a character device: any number of outputs may write to it
    struct stat status{};
    std::string key;      // the absolute path of the file finally named, for files not created yet
  };
  const auto resolve = [](const NamedPath& named) {
    Resolved r;
    r.named = &named;
    r.exists = ::stat(named.path.c_str(), &r.status) == 0;
    r.device = r.exists && S_ISCHR(r.status.st_mode);
    bool loop = false;
    std::error_code ec;
    const fs::path target = follow_links(named.path, loop);
    const fs::path absolute = fs::absolute(target, ec);
    const fs::path canonical = ec ? target : fs::weakly_canonical(absolute, ec);
    r.key = (ec ? absolute : canonical).lexically_normal().string();
    return r;
  };
  const auto skipped = [](const NamedPath& n) { return n.path.empty() || n.path == "-"; };
  const auto same = [](const Resolved& a, const Resolved& b) {
    if (a.exists && b.exists) return a.status.st_dev == b.status.st_dev && a.status.st_ino == b.status.st_ino;
    return !a.exists && !b.exists && a.key == b.key;
  };
  std::vector<Resolved> in, out;
  for (const NamedPath& n : inputs)
    if (!skipped(n)) in.push_back(resolve(n));
  for (const NamedPath& n : outputs)
    if (!skipped(n)) out.push_back(resolve(n));
  for (std::size_t k = 0; k < out.size(); ++k) {
    const NamedPath& o = *out[k].named;
    for (const Resolved& i : in)
      if (same(out[k], i))
        throw InvalidArgument(o.role + " '" + o.path + "' is " + i.named->role + " '" + i.named->path +
                              "': an output must not overwrite an input; write it elsewhere");
    for (std::size_t j = 0; j < k; ++j)
      if (same(out[k], out[j]) && !(out[k].device && out[j].device))
        throw InvalidArgument(o.role + " '" + o.path + "' is the same file as " + out[j].named->role + " '" +
                              out[j].named->path + "': give each output its own path");
  }
}

void OutputSet::add(const std::string& path, std::string content) { entries_.push_back({path, std::move(content)}); }

void OutputSet::commit() {
  struct Staged {
    const Entry* entry = nullptr;
    Target target;
    bool special = false;     // device or FIFO: written straight
    fs::path temporary;
    bool temporary_exists = false;
    fs::path backup;          // a hard link to the file replaced, to put it back on failure
    bool backup_exists = false;
    bool renamed = false;
  };
  std::vector<Staged> staged;
  staged.reserve(entries_.size());
  for (const Entry& e : entries_) {
    check_output_path(e.path);
    Staged s;
    s.entry = &e;
    s.target = inspect(e.path);
    s.special = s.target.kind == Kind::kCharDevice || s.target.kind == Kind::kFifo;
    staged.push_back(std::move(s));
  }
  // One exclusive lock per folder that gets a rename, taken in a fixed order (no deadlock between
  // two sets over the same folders).
  std::vector<std::string> folders;
  for (const Staged& s : staged) {
    if (s.special) continue;
    std::error_code ec;
    const fs::path folder = fs::weakly_canonical(fs::absolute(folder_of(s.target.path), ec), ec);
    folders.push_back(folder.string());
  }
  std::sort(folders.begin(), folders.end());
  folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
  std::vector<std::unique_ptr<FolderLock>> locks;
  for (const std::string& folder : folders) locks.push_back(std::make_unique<FolderLock>(folder));

  const auto clean_up = [&](bool restore) {
    for (auto it = staged.rbegin(); it != staged.rend(); ++it) {
      Staged& s = *it;
      if (restore && s.renamed) {
        if (s.backup_exists) {
          if (::rename(s.backup.c_str(), s.target.path.c_str()) == 0) s.backup_exists = false;
        } else if (s.target.kind == Kind::kMissing) {
          (void)::unlink(s.target.path.c_str());
        }
      }
      if (s.temporary_exists) (void)::unlink(s.temporary.c_str());
      if (s.backup_exists) (void)::unlink(s.backup.c_str());
      s.temporary_exists = s.backup_exists = false;
    }
  };
  try {
    // 1. Every temporary, complete and on disk, before anything becomes visible.
    for (Staged& s : staged) {
      if (s.special) continue;
      const std::string& path = s.entry->path;
      s.temporary = sibling_path(s.target.path, "tmp");
      // O_EXCL: never truncates a file that happens to have the temporary's name.
      const int fd = ::open(s.temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd < 0)
        cannot_write(path, "cannot create " + s.temporary.string() + ": " + errno_text(errno));
      s.temporary_exists = true;
      // A file that is replaced keeps its permissions.
      if (s.target.kind == Kind::kRegular) (void)::fchmod(fd, s.target.status.st_mode & 07777);
      const bool written = write_all(fd, s.entry->content);
      int error = errno;
      // The data must be on disk before the rename makes it visible, or a crash could leave an empty
      // file under the final name.
      const bool synced = written && ::fsync(fd) == 0;
      if (written && !synced) error = errno;
      const bool closed = ::close(fd) == 0;
      if (written && synced && !closed) error = errno;
      if (!(written && synced && closed)) cannot_write(path, errno_text(error) + via_link(path, s.target));
    }
    // 2. Devices and FIFOs, which cannot be taken back: only once every file is ready.
    for (const Staged& s : staged)
      if (s.special) write_straight(s.entry->path, s.target, s.entry->content);
    // 3. The renames, each old file kept as a hard link until the whole set is in place.
    for (Staged& s : staged) {
      if (s.special) continue;
      if (s.target.kind == Kind::kRegular) {
        s.backup = sibling_path(s.target.path, "bak");
        s.backup_exists = ::link(s.target.path.c_str(), s.backup.c_str()) == 0;
      }
      if (::rename(s.temporary.c_str(), s.target.path.c_str()) != 0)
        cannot_write(s.entry->path, errno_text(errno) + via_link(s.entry->path, s.target));
      s.temporary_exists = false;
      s.renamed = true;
    }
  } catch (...) {
    clean_up(true);
    throw;
  }
  clean_up(false);
  for (const std::string& folder : folders) sync_folder(folder);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  OutputSet set;
  set.add(path, content);
  set.commit();
}

std::string quote_for_message(std::string_view text, std::size_t max_chars) {
  std::string out;
  const auto escape = [&](unsigned char c) {
    switch (c) {
      case '\n': out += "\\n"; return;
      case '\r': out += "\\r"; return;
      case '\t': out += "\\t"; return;
      default: {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02X", static_cast<unsigned>(c));
        out += hex;
      }
    }
  };
  std::size_t i = 0;
  while (i < text.size() && i < max_chars) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(static_cast<char>(c));
      ++i;
      continue;
    }
    // A whole, valid UTF-8 sequence (no overlong forms, no surrogates) is kept as it is.
    std::size_t length = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
    if (length > 0 && i + length <= text.size() && i + length <= max_chars) {
      bool valid = true;
      for (std::size_t k = 1; k < length; ++k)
        valid = valid && (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
      const auto second = static_cast<unsigned char>(text[i + 1]);
      if (c == 0xE0 && second < 0xA0) valid = false;
      if (c == 0xED && second > 0x9F) valid = false;
      if (c == 0xF0 && second < 0x90) valid = false;
      if (c == 0xF4 && second > 0x8F) valid = false;
      if (valid) {
        out.append(text.substr(i, length));
        i += length;
        continue;
      }
    }
    escape(c);
    ++i;
  }
  if (i < text.size()) out += "… (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace motortune::io
