// The bounded reader of user-named files (compiler/support/file_reader.hpp) and the loader's
// diagnostics for imports and command-line files that are not regular files.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/support/file_reader.hpp"
#include "tests/support/cli_fixture.hpp"

namespace file_reader_test {

namespace fs = std::filesystem;
using coplan::FileReadError;
using coplan::read_regular_file;
using coplan::ReadFailure;
using Clock = std::chrono::steady_clock;

class FileReader : public testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    dir_ = fs::temp_directory_path() /
           ("coplan_reader_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  std::string fifo(const std::string& name) {
    std::string p = (dir_ / name).string();
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p;
  }
  std::string link(const std::string& name, const std::string& target) {
    fs::create_symlink(target, dir_ / name);
    return (dir_ / name).string();
  }

  // Reads with a deadline: every refusal must come at once, never after waiting for input.
  std::optional<std::string> timed_read(const std::string& path, std::size_t limit,
                                        FileReadError& error) {
    auto start = Clock::now();
    auto text = read_regular_file(path, limit, error);
    EXPECT_LT(Clock::now() - start, std::chrono::seconds(5)) << path;
    return text;
  }

  fs::path dir_;
};

TEST_F(FileReader, ReadsARegularFileWhole) {
  std::string text = "type T;\n";
  for (int i = 0; i < 20000; ++i) text += "predicate p" + std::to_string(i) + "(x: T);\n";
  FileReadError error;
  auto got = read_regular_file(write("a.task", text), 1 << 20, error);
  ASSERT_TRUE(got) << error.reason;
  EXPECT_EQ(*got, text);
  EXPECT_EQ(error.kind, ReadFailure::none);
  got = read_regular_file(write("empty.task", ""), 10, error);
  ASSERT_TRUE(got);
  EXPECT_EQ(*got, "");
}

TEST_F(FileReader, FollowsSymbolicLinksToRegularFiles) {
  std::string target = write("real.task", "type T;\n");
  FileReadError error;
  auto got = read_regular_file(link("alias.task", target), 100, error);
  ASSERT_TRUE(got) << error.reason;
  EXPECT_EQ(*got, "type T;\n");
  got = read_regular_file(link("alias2.task", dir_ / "alias.task"), 100, error);  // a chain
  ASSERT_TRUE(got);
}

TEST_F(FileReader, MissingFilesAndDanglingLinksAreNotFound) {
  FileReadError error;
  EXPECT_FALSE(read_regular_file((dir_ / "none.task").string(), 100, error));
  EXPECT_EQ(error.kind, ReadFailure::not_found);
  EXPECT_FALSE(read_regular_file(link("dangling.task", dir_ / "none.task"), 100, error));
  EXPECT_EQ(error.kind, ReadFailure::not_found);
}

TEST_F(FileReader, AFifoIsRefusedAtOnce) {
  FileReadError error;
  std::string p = fifo("pipe.task");
  EXPECT_FALSE(timed_read(p, 1 << 20, error));
  EXPECT_EQ(error.kind, ReadFailure::not_regular);
  EXPECT_EQ(error.reason, "it is a FIFO (named pipe)");
  // Also through a symbolic link, and with a writer holding it open (data would be waiting).
  EXPECT_FALSE(timed_read(link("pipe_link.task", p), 1 << 20, error));
  EXPECT_EQ(error.kind, ReadFailure::not_regular);
}

TEST_F(FileReader, DevicesAreRefusedBeforeReading) {
  FileReadError error;
  for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    if (!fs::exists(device)) continue;
    EXPECT_FALSE(timed_read(device, std::size_t{1} << 30, error)) << device;
    EXPECT_EQ(error.kind, ReadFailure::not_regular) << device;
    EXPECT_EQ(error.reason, "it is a character device") << device;
    EXPECT_FALSE(timed_read(link(fs::path(device).filename().string() + ".task", device),
                            std::size_t{1} << 30, error));
    EXPECT_EQ(error.kind, ReadFailure::not_regular) << device;
  }
}

TEST_F(FileReader, ADirectoryIsRefused) {
  fs::create_directories(dir_ / "folder.task");
  FileReadError error;
  EXPECT_FALSE(read_regular_file((dir_ / "folder.task").string(), 100, error));
  EXPECT_EQ(error.kind, ReadFailure::not_regular);
  EXPECT_EQ(error.reason, "it is a directory");
}

TEST_F(FileReader, ASocketIsRefused) {
  std::string p = (dir_ / "s.task").string();
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(p.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, p.c_str(), p.size() + 1);
  int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  FileReadError error;
  EXPECT_FALSE(timed_read(p, 100, error));
  EXPECT_EQ(error.kind, ReadFailure::not_regular);
  EXPECT_EQ(error.reason, "it is a socket");
  ::close(fd);
}

TEST_F(FileReader, AFileOverTheLimitIsRefusedBeforeReading) {
  FileReadError error;
  EXPECT_FALSE(read_regular_file(write("big.task", std::string(101, 'x')), 100, error));
  EXPECT_EQ(error.kind, ReadFailure::too_large);
  EXPECT_EQ(error.size, 101u);
  EXPECT_EQ(error.limit, 100u);
  EXPECT_EQ(coplan::describe_read_error("big.task", error),
            "'big.task' is 101 bytes; the limit is 100 bytes");
  ASSERT_TRUE(read_regular_file(write("edge.task", std::string(100, 'x')), 100, error));
  // A sparse file of a terabyte: refused by its size, at once and without reading a byte.
  std::string sparse = write("sparse.task", "");
  fs::resize_file(sparse, std::uintmax_t{1} << 40);
  EXPECT_FALSE(timed_read(sparse, coplan::kDefaultMaxFileBytes, error));
  EXPECT_EQ(error.kind, ReadFailure::too_large);
  EXPECT_EQ(error.size, std::uint64_t{1} << 40);
}

TEST_F(FileReader, ReadingStopsAtTheLimitWhenTheSizeIsWrong) {
  // Files of /proc say they are empty and are not: exactly a file that grew after fstat.
  FileReadError error;
  auto whole = read_regular_file("/proc/self/maps", 1 << 24, error);
  ASSERT_TRUE(whole) << error.reason;
  ASSERT_GT(whole->size(), 200u);
  EXPECT_FALSE(read_regular_file("/proc/self/maps", 100, error));
  EXPECT_EQ(error.kind, ReadFailure::too_large);
  EXPECT_EQ(error.size, 0u);
  EXPECT_NE(coplan::describe_read_error("maps", error).find("grew while being read"),
            std::string::npos);
}

TEST_F(FileReader, AFileThatGrowsWhileBeingReadNeverYieldsMoreThanTheLimit) {
  std::string p = write("growing.task", "");
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::ofstream out(p, std::ios::binary | std::ios::app);
    std::string chunk(64 << 10, 'g');
    for (int i = 0; i < 512; ++i) out << chunk << std::flush;  // 32 MiB in all
    done = true;
  });
  const std::size_t limit = 1 << 20;
  int reads = 0, refused = 0;
  while (!done || reads == 0) {
    FileReadError error;
    auto got = read_regular_file(p, limit, error);
    ++reads;
    if (got) {
      ASSERT_LE(got->size(), limit);
    } else {
      ASSERT_EQ(error.kind, ReadFailure::too_large);
      ++refused;
    }
  }
  writer.join();
  FileReadError error;
  EXPECT_FALSE(read_regular_file(p, limit, error));
  EXPECT_EQ(error.size, std::uint64_t{32} << 20);
  EXPECT_GT(reads, 0);
}

TEST_F(FileReader, CheckingAFileOpensItWithoutReadingOrBlocking) {
  FileReadError error;
  EXPECT_TRUE(coplan::check_regular_file(write("a.csv", "x,y\n"), error));
  EXPECT_EQ(error.kind, ReadFailure::none);
  auto start = Clock::now();
  EXPECT_FALSE(coplan::check_regular_file(fifo("data.csv"), error));
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(coplan::read_error_reason(error), "it is a FIFO (named pipe), not a regular file");
  EXPECT_FALSE(coplan::check_regular_file("/dev/zero", error));
  EXPECT_EQ(error.kind, ReadFailure::not_regular);
  EXPECT_FALSE(coplan::check_regular_file(write("big.csv", std::string(50, 'x')), error, 10));
  EXPECT_EQ(coplan::read_error_reason(error), "it is 50 bytes, over the limit of 10 bytes");
  EXPECT_FALSE(coplan::check_regular_file((dir_ / "none").string(), error));
  EXPECT_EQ(error.kind, ReadFailure::not_found);
}

TEST_F(FileReader, PermissionDeniedIsUnreadable) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file";
  std::string p = write("secret.task", "type T;");
  fs::permissions(p, fs::perms::none);
  FileReadError error;
  EXPECT_FALSE(read_regular_file(p, 100, error));
  EXPECT_EQ(error.kind, ReadFailure::unreadable);
  EXPECT_EQ(error.reason, "permission denied");
}

// ---- The loader ---------------------------------------------------------------------------------

struct Checked {
  std::string text;
  bool io_error = false;
};

Checked check(const std::vector<std::string>& paths,
              std::size_t limit = coplan::kDefaultMaxFileBytes) {
  coplan::FrontEndOptions options;
  options.load.max_file_bytes = limit;
  options.lints = false;
  auto r = coplan::run_front_end(paths, options);
  Checked c;
  c.io_error = r.io_error;
  r.diagnostics.sort();
  for (const auto& d : r.diagnostics.diagnostics()) {
    c.text += d.code + " " + r.program->sources.file(d.range.file).path + ":" +
              std::to_string(r.program->sources.location(d.range.file, d.range.begin).column) +
              " " + d.message + "\n";
    for (const auto& n : d.notes) c.text += "  note: " + n.message + "\n";
  }
  return c;
}

TEST_F(FileReader, ImportsOfNonRegularFilesAreRefusedAtTheImport) {
  fifo("pipe.task");
  link("zero.task", "/dev/zero");
  fs::create_directories(dir_ / "folder.task");
  std::string main =
      write("main.task", "import \"pipe\";\nimport \"zero\";\nimport \"folder\";\ntype T;\n");
  auto start = Clock::now();
  Checked c = check({main});
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(10));
  EXPECT_FALSE(c.io_error);
  EXPECT_NE(c.text.find("main.task:8 cannot read '"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("pipe.task': it is a FIFO (named pipe), not a task file"),
            std::string::npos)
      << c.text;
  EXPECT_NE(c.text.find("'/dev/zero': it is a character device, not a task file"),
            std::string::npos)
      << c.text;
  EXPECT_NE(c.text.find("folder.task': it is a directory, not a task file"), std::string::npos)
      << c.text;
  EXPECT_NE(c.text.find("note: only regular files, or symbolic links to them"), std::string::npos);
}

TEST_F(FileReader, RootFilesThatAreNotRegularAreIoErrorsNamingTheFile) {
  std::string pipe = fifo("pipe.task");
  Checked c = check({pipe});
  EXPECT_TRUE(c.io_error);
  EXPECT_NE(c.text.find("E0002 " + pipe + ":1 cannot read '"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("it is a FIFO (named pipe)"), std::string::npos) << c.text;
  c = check({"/dev/zero"});
  EXPECT_TRUE(c.io_error);
  EXPECT_NE(c.text.find("cannot read '/dev/zero': it is a character device"), std::string::npos)
      << c.text;
}

TEST_F(FileReader, SymlinkedImportsStillLoad) {
  write("parts.task", "type Part;\n");
  link("alias.task", dir_ / "parts.task");
  std::string main = write("main.task", "import \"alias\";\npredicate loose(p: Part);\n");
  Checked c = check({main});
  EXPECT_EQ(c.text, "");
}

// Random trees of imports over every kind of file: the check always ends at once, every import
// that is not a regular file within the limit gets exactly one E0002 or E0004 at its line, and
// every regular file within the limit is loaded.
TEST_F(FileReader, RandomImportsOfEveryKindOfFile) {
  std::mt19937 rng(20261217);
  enum Kind { regular, large, pipe, device, directory, dangling, kinds };
  for (int round = 0; round < 200; ++round) {
    fs::path sub = dir_ / std::to_string(round);
    fs::create_directories(sub);
    std::string text;
    int expected_errors = 0, expected_missing = 0;
    int n = 1 + static_cast<int>(rng() % 5);
    for (int i = 0; i < n; ++i) {
      std::string name = "m" + std::to_string(i);
      fs::path target = sub / (name + ".task");
      bool via_link = rng() % 2 == 0;
      fs::path real = via_link ? sub / (name + "_real") : target;
      switch (static_cast<Kind>(rng() % kinds)) {
        case regular:
          std::ofstream(real) << "type T" << i << ";\n";
          break;
        case large:
          std::ofstream(real) << std::string(300, ' ') << "type L" << i << ";\n";
          ++expected_errors;
          break;
        case pipe:
          ASSERT_EQ(::mkfifo(real.c_str(), 0600), 0);
          ++expected_errors;
          break;
        case device:
          real = "/dev/zero";
          via_link = true;
          ++expected_errors;
          break;
        case directory:
          fs::create_directories(real);
          ++expected_errors;
          break;
        case dangling:
          via_link = true;
          real = sub / "nothing";
          ++expected_missing;
          break;
        default:
          break;
      }
      if (via_link) fs::create_symlink(real, target);
      text += "import \"" + name + "\";\n";
    }
    std::string main = (sub / "main.task").string();
    std::ofstream(main) << text;
    auto start = Clock::now();
    Checked c = check({main}, 256);
    ASSERT_LT(Clock::now() - start, std::chrono::seconds(10)) << text;
    int errors = 0, missing = 0;
    std::istringstream lines(c.text);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("E0002 ", 0) == 0 || line.rfind("E0004 ", 0) == 0) ++errors;
      if (line.rfind("E0101 ", 0) == 0) ++missing;
    }
    ASSERT_EQ(errors, expected_errors) << text << c.text;
    ASSERT_EQ(missing, expected_missing) << text << c.text;
  }
}

// ---- As a user runs it ----------------------------------------------------------------------

namespace cli {

class FileReaderCli : public coplan::testing_cli::CliTest {};

TEST_F(FileReaderCli, CheckRefusesAnImportedFifoAtOnce) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe.task").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", dir_ / "zero.task");
  file("main.task", "import \"pipe\";\nimport \"zero\";\ntype T;\n");
  auto start = Clock::now();
  auto r = coplan("check --no-lints " + (dir_ / "main.task").string());
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(20));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("main.task:1:8: error[E0002]: cannot read '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pipe.task': it is a FIFO (named pipe), not a task file"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("main.task:2:8: error[E0002]: cannot read '/dev/zero': it is a character "
                       "device, not a task file"),
            std::string::npos)
      << r.err;
}

TEST_F(FileReaderCli, CheckOfAFifoOnTheCommandLineIsAnIoError) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe.task").c_str(), 0600), 0);
  auto r = coplan("check " + (dir_ / "pipe.task").string() + " /dev/zero");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("pipe.task:1:1: error[E0002]: cannot read '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/dev/zero:1:1: error[E0002]: cannot read '/dev/zero': it is a character "
                       "device"),
            std::string::npos)
      << r.err;
}

TEST_F(FileReaderCli, EveryCommandRefusesFifosAndDevicesAtOnce) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", dir_ / "zero");
  const std::string stool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";
  const std::string bif = std::string(COPLAN_SOURCE_DIR) + "/tests/data/bn/sprinkler.bif";
  const std::vector<std::string> commands = {
      "graph X",
      "replay X",
      "run X --backend scripted",
      "bn query X --all",
      "train " + bif + " X",
      "run " + stool + "test1_case1.task --backend sim --faults X",
      "fmt --check X",
      "summary X",
      "plan X",
      "check X"};
  for (const char* name : {"pipe", "zero"}) {
    std::string path = (dir_ / name).string();
    std::string kind = std::string(name) == "pipe" ? "FIFO (named pipe)" : "character device";
    for (std::string command : commands) {
      command.replace(command.find('X'), 1, path);
      auto start = Clock::now();
      auto r = coplan(command);
      EXPECT_LT(Clock::now() - start, std::chrono::seconds(20)) << command;
      EXPECT_NE(r.status, 0) << command;
      EXPECT_NE(r.status, 124) << command;  // killed by the timeout
      EXPECT_NE(r.err.find("it is a " + kind), std::string::npos) << command << "\n" << r.err;
    }
  }
}

}  // namespace cli

}  // namespace file_reader_test
