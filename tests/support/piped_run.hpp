// Runs `coplan ARGS` through the shell and captures its exit code and its standard output and
// standard error together, for tests that check what a person would see in the terminal.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace coplan::testing_cli {

struct PipedRun {
  int code = -1;    // exit code, or -1 when killed by a signal or not started
  std::string out;  // stdout and stderr
};

// `args` is passed through the shell unquoted; tests quote what needs quoting.
inline PipedRun run_piped(const std::string& args) {
  PipedRun r;
  FILE* p = ::popen((std::string(COPLAN_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace coplan::testing_cli
