// Test support: runs the built motortune executable and captures exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace motortune::testing {

struct CliRun {
  int exit_code = -1;  ///< process exit code; -1 when it did not exit normally (a crash)
  std::string out;     ///< stdout
  std::string err;     ///< stderr
};

/// A fresh scratch folder per test program and name, removed by the caller if wanted.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("motortune_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
}

/// Runs `motortune ARGUMENTS` through the shell (arguments are shell words, quote as needed).
inline CliRun run_cli(const std::string& arguments) {
  static int counter = 0;
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() /
      ("motortune_stderr_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".txt");
  const std::string command =
      std::string("'") + MOTORTUNE_CLI + "' " + arguments + " 2>'" + err_file.string() + "' </dev/null";
  CliRun r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  std::filesystem::remove(err_file);
  return r;
}

}  // namespace motortune::testing
