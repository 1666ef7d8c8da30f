// Runs a program as a user runs it (a shell command line) and returns its
// exit status and its output, stdout and stderr together. For the tests of
// the command-line programs (apps/).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace wheelins {
namespace test {

struct ProgramResult {
  std::string output;  // stdout and stderr
  int status = -1;     // exit status; -1 when killed by a signal or not started
};

inline ProgramResult RunProgram(const std::string& command) {
  ProgramResult r;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace test
}  // namespace wheelins
