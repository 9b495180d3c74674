#pragma once
// Shared helpers for tests: running the real edgep4 binary, and scratch directories.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace edgep4::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A fresh directory per test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("edgep4-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Runs a shell command line; stdout and stderr are captured separately.
inline CommandResult run_shell(const std::string& command_line) {
  ScratchDir tmp;
  const auto out = tmp / "stdout";
  const auto err = tmp / "stderr";
  std::string full = command_line + " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
  int status = std::system(full.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Runs the edgep4 binary under test with the given arguments.
inline CommandResult run_edgep4(const std::vector<std::string>& args) {
  std::string line = shell_quote(EDGEP4_BINARY);
  for (const auto& a : args) {
    line += ' ';  // separate appends: `" " + shell_quote(a)` trips a GCC 12 -Wrestrict false positive
    line += shell_quote(a);
  }
  return run_shell(line);
}

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(EDGEP4_SOURCE_DIR) / relative;
}

}  // namespace edgep4::testing
