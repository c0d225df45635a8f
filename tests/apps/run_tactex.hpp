#pragma once
// Runs the `tactex` command (TACTEX_BINARY, set by tests/CMakeLists.txt) for the app tests.

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace tactex {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

/// Runs `tactex ARGS`, capturing stdout and stderr.
inline CommandResult tactex(const std::string& args) {
  const std::string command = std::string(TACTEX_BINARY) + " " + args + " 2>&1";
  CommandResult run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

}  // namespace tactex
