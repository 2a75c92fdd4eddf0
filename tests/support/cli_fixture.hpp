// Runs the `coplan` executable as a user would, in a fresh temporary directory per test, and
// captures its exit status, standard output and standard error.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace coplan::testing_cli {

namespace fs = std::filesystem;

// The shipped domains, for tests that run them (one definition: the unit tests are a unity build).
inline const std::string kStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

struct Result {
  int status = -1;  // exit code, or -1 when killed by a signal
  std::string out;
  std::string err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

class CliTest : public testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    dir_ = fs::temp_directory_path() /
           ("coplan_cli_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path file(const std::string& name, const std::string& text) {
    spit(dir_ / name, text);
    return dir_ / name;
  }

  // `args` is passed through the shell unquoted; tests quote what needs quoting. `input` is the
  // command's standard input. A command that hangs is killed after a minute (status 124).
  Result coplan(const std::string& args, const std::string& input = "") {
    spit(dir_ / "stdin", input);
    std::string cmd = "timeout 60 " + std::string(COPLAN_BINARY) + " " + args + " <" +
                      (dir_ / "stdin").string() + " >" + (dir_ / "out").string() + " 2>" +
                      (dir_ / "err").string();
    Result r;
    int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(dir_ / "out");
    r.err = slurp(dir_ / "err");
    return r;
  }

  fs::path dir_;
};

}  // namespace coplan::testing_cli
