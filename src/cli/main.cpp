// motortune — command-line entry point: parses, dispatches, maps errors to exit codes (app.cpp), and
// makes sure that what was printed on stdout arrived (a full disk, a closed stdout: exit 1).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <streambuf>

#if defined(MOTORTUNE_HAVE_GLOG)
#include <glog/logging.h>
#endif

#include "app.hpp"
#include "cli_common.hpp"

namespace {

/// std::cout's buffer: writes to file descriptor 1 with write(2) and keeps the first error, so the
/// exit code can say that the output was lost ("stdout: cannot write: No space left on device").
/// After an error the rest is dropped (the result is lost anyway) rather than retried.
class CheckedStdout : public std::streambuf {
 public:
  explicit CheckedStdout(bool closed) : error_(0), closed_(closed) { setp(buffer_, buffer_ + sizeof buffer_); }
  ~CheckedStdout() override { (void)flush(); }
  CheckedStdout(const CheckedStdout&) = delete;
  CheckedStdout& operator=(const CheckedStdout&) = delete;

  /// Writes what is buffered; returns the first error (errno) seen so far, 0 if none.
  int flush() {
    const char* data = pbase();
    std::size_t left = static_cast<std::size_t>(pptr() - pbase());
    if (closed_ && left > 0 && error_ == 0) error_ = EBADF;  // stdout was closed when the program started
    while (left > 0 && error_ == 0) {
      const ssize_t n = ::write(STDOUT_FILENO, data, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        break;
      }
      data += n;
      left -= static_cast<std::size_t>(n);
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return error_;
  }

 protected:
  int_type overflow(int_type c) override {
    (void)flush();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override {
    (void)flush();
    return 0;
  }

 private:
  char buffer_[1 << 16];
  int error_;
  bool closed_;
};

/// A standard descriptor closed at start (`motortune … >&-`) would be reused by the first file opened,
/// and the command's output would land in it: it is pointed at /dev/null instead. Returns whether
/// `fd` was closed.
bool occupy_if_closed(int fd) {
  if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) return false;
  const int opened = ::open("/dev/null", fd == STDIN_FILENO ? O_RDONLY : O_WRONLY);
  if (opened >= 0 && opened != fd) {
    ::dup2(opened, fd);
    ::close(opened);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(MOTORTUNE_HAVE_GLOG)
  FLAGS_minloglevel = google::GLOG_FATAL;  // solver chatter would interleave with the command's output
  FLAGS_logtostderr = true;                // (no log files) and, initialized, glog never prints its
  google::InitGoogleLogging(argv[0]);      // "Logging before InitGoogleLogging()" line
#endif
  occupy_if_closed(STDIN_FILENO);
  const bool stdout_closed = occupy_if_closed(STDOUT_FILENO);
  occupy_if_closed(STDERR_FILENO);
  static CheckedStdout checked(stdout_closed);
  std::streambuf* const original = std::cout.rdbuf(&checked);
  motortune::cli::set_stdout_check([] { return checked.flush(); });
  if (::isatty(STDOUT_FILENO) == 1) std::cout << std::unitbuf;  // a terminal sees each line as it is printed
  int code = motortune::cli::run_cli(argc, argv, std::cout, std::cerr);
  std::cout.flush();
  const int error = checked.flush();
  std::cout.rdbuf(original);
  // A command that reported the failure itself (flush_stdout) has exit code 1 already.
  if (error != 0 && (code == motortune::cli::kExitOk || code == motortune::cli::kExitInfeasible)) {
    std::cerr << "motortune: error: stdout: cannot write: " << std::strerror(error) << "\n";
    code = motortune::cli::kExitDataError;
  }
  return code;
}
