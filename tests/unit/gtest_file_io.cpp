// The one atomic writer (compiler/support/file_io.hpp): modes of new and replaced files, writing
// through symbolic links, errors with the path and strerror, no temporaries left after failures,
// stale temporaries of killed writers removed, and a seeded randomized check of these rules over
// many generated situations.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compiler/support/file_io.hpp"

namespace coplan::file_io_test {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

// Names in `dir` that look like a writer's temporaries (".NAME.tmp.").
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos) {
      out.push_back(name);
    }
  }
  return out;
}

// Sets the umask for one test and restores it.
struct Umask {
  explicit Umask(mode_t m) : old(::umask(m)) {}
  ~Umask() { ::umask(old); }
  mode_t old;
};

// A pid that belonged to a process that has exited and been reaped.
pid_t dead_pid() {
  pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

struct FileIo : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    static int counter = 0;
    dir = fs::temp_directory_path() /
          ("coplan_file_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(FileIo, ANewFileGetsTheDefaultModeLessTheUmask) {
  for (mode_t mask : {022, 027, 002, 077}) {
    Umask scoped(mask);
    fs::path p = dir / ("new" + std::to_string(mask));
    ASSERT_EQ(write_file_atomic(p.string(), "x\n"), "");
    EXPECT_EQ(mode_of(p), 0666 & ~mask) << std::oct << mask;
    EXPECT_EQ(slurp(p), "x\n");
  }
}

TEST_F(FileIo, AReplacedFileKeepsItsMode) {
  Umask scoped(022);
  for (mode_t mode : {0600, 0640, 0755, 0444, 0664}) {
    fs::path p = dir / ("old" + std::to_string(mode));
    spit(p, "old");
    ASSERT_EQ(::chmod(p.c_str(), mode), 0);
    ASSERT_EQ(write_file_atomic(p.string(), "new"), "");
    EXPECT_EQ(mode_of(p), mode) << std::oct << mode;
    EXPECT_EQ(slurp(p), "new");
  }
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST_F(FileIo, ASymbolicLinkIsWrittenThroughAndStaysALink) {
  fs::create_directories(dir / "real");
  spit(dir / "real" / "robot.json", "old");
  ASSERT_EQ(::chmod((dir / "real" / "robot.json").c_str(), 0640), 0);
  fs::create_symlink("real/robot.json", dir / "link.json");   // relative to the link
  fs::create_symlink(dir / "link.json", dir / "link2.json");  // a chain, absolute
  ASSERT_EQ(write_file_atomic((dir / "link2.json").string(), "new"), "");
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_TRUE(fs::is_symlink(dir / "link2.json"));
  EXPECT_EQ(slurp(dir / "real" / "robot.json"), "new");
  EXPECT_EQ(mode_of(dir / "real" / "robot.json"), 0640u);
  // The temporary was made beside the target, not beside the link.
  EXPECT_TRUE(temporaries(dir).empty());
  EXPECT_TRUE(temporaries(dir / "real").empty());
}

TEST_F(FileIo, ADanglingLinkCreatesItsTarget) {
  fs::create_symlink("made.txt", dir / "dangling");
  ASSERT_EQ(write_file_atomic((dir / "dangling").string(), "made"), "");
  EXPECT_TRUE(fs::is_symlink(dir / "dangling"));
  EXPECT_EQ(slurp(dir / "made.txt"), "made");
}

TEST_F(FileIo, ALinkLoopIsAnError) {
  fs::create_symlink("b", dir / "a");
  fs::create_symlink("a", dir / "b");
  std::string error = write_file_atomic((dir / "a").string(), "x");
  EXPECT_NE(error.find((dir / "a").string()), std::string::npos) << error;
  EXPECT_NE(error.find("symbolic links"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_symlink(dir / "a"));
}

TEST_F(FileIo, ErrorsNameThePathAndTheSystemsReason) {
  std::string missing = (dir / "no" / "such" / "plan.json").string();
  std::string error = write_file_atomic(missing, "x");
  EXPECT_NE(error.find("cannot write " + missing), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  fs::create_directories(dir / "adir");
  error = write_file_atomic((dir / "adir").string(), "x");
  EXPECT_NE(error.find("is a directory"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_directory(dir / "adir"));
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST_F(FileIo, AFileThatIsNotRegularIsWrittenInPlace) {
  EXPECT_EQ(write_file_atomic("/dev/null", "discarded"), "");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

// A write that fails half-way (the file size limit, as a full disk would) leaves the old file and
// no temporary. In a child, so that the limit does not touch the test runner.
TEST_F(FileIo, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path p = dir / "model.json";
  spit(p, "old contents");
  pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit limit {};
    limit.rlim_cur = limit.rlim_max = 64;
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::string error = write_file_atomic(p.string(), std::string(4096, 'x'));
    const bool named = error.find(p.string()) != std::string::npos;
    const bool reason = error.find(std::strerror(EFBIG)) != std::string::npos;
    ::_exit(named && reason ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the error did not name the path and strerror(EFBIG)";
  EXPECT_EQ(slurp(p), "old contents");
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST_F(FileIo, StaleTemporariesOfDeadWritersAreRemovedLiveOnesKept) {
  const fs::path p = dir / "robot.json";
  const pid_t dead = dead_pid();
  const std::string stale = ".robot.json.tmp." + std::to_string(dead) + ".3";
  const std::string live = ".robot.json.tmp." + std::to_string(::getppid()) + ".0";
  const std::string other = ".human.json.tmp." + std::to_string(dead) + ".0";
  for (const auto& name : {stale, live, other}) spit(dir / name, "{");
  EXPECT_EQ(remove_stale_temporaries(p.string()), 1u);
  EXPECT_FALSE(fs::exists(dir / stale));
  EXPECT_TRUE(fs::exists(dir / live));   // its writer may still rename it
  EXPECT_TRUE(fs::exists(dir / other));  // another file's
  spit(dir / stale, "{");
  ASSERT_EQ(write_file_atomic(p.string(), "{}"), "");  // a successful write cleans up too
  EXPECT_FALSE(fs::exists(dir / stale));
  EXPECT_TRUE(fs::exists(dir / live));
}

// The rules over generated situations: what the target is (missing, a file of some mode, a link
// or a chain of links to one, a dangling link, a directory, in a missing directory), the umask and
// the data. Invariants: success exactly when the target can be a file; then the path reads back
// the data, a link stays a link, the mode is the old one or 0666 & ~umask; on failure the error
// names the path and nothing changed; never a temporary left anywhere.
TEST_F(FileIo, RandomizedSituationsKeepTheRules) {
  std::mt19937 rng(20261217);
  const mode_t masks[] = {0, 002, 022, 027, 077};
  const mode_t modes[] = {0600, 0640, 0644, 0660, 0664, 0700, 0755, 0444};
  for (int round = 0; round < 300; ++round) {
    const fs::path root = dir / ("r" + std::to_string(round));
    fs::create_directories(root / "sub");
    const mode_t mask = masks[rng() % 5];
    Umask scoped(mask);
    std::string data(rng() % 3000, '\0');
    for (char& c : data) c = static_cast<char>(rng() % 256);
    const int kind = static_cast<int>(rng() % 6);
    fs::path path = root / "target";
    fs::path file = path;  // where the data should end up
    std::string old;
    mode_t old_mode = 0;
    auto make_file = [&](const fs::path& p) {
      old = "old " + std::to_string(round);
      spit(p, old);
      old_mode = modes[rng() % 8];
      ASSERT_EQ(::chmod(p.c_str(), old_mode), 0);
    };
    switch (kind) {
      case 0:  // missing
        break;
      case 1:  // a regular file
        make_file(path);
        break;
      case 2: {  // a chain of 1-3 links to a file in sub/
        file = root / "sub" / "real";
        make_file(file);
        fs::path next = file;
        const int links = 1 + static_cast<int>(rng() % 3);
        for (int i = 0; i < links; ++i) {
          fs::path link = i + 1 == links ? path : root / ("link" + std::to_string(i));
          if (rng() % 2) {
            fs::create_symlink(fs::relative(next, link.parent_path()), link);
          } else {
            fs::create_symlink(next, link);
          }
          next = link;
        }
        break;
      }
      case 3:  // a dangling link
        file = root / "sub" / "new";
        fs::create_symlink("sub/new", path);
        break;
      case 4:  // a directory
        fs::create_directories(path);
        break;
      case 5:  // in a directory that does not exist
        path = file = root / "missing" / "target";
        break;
    }
    const bool link = fs::is_symlink(path);
    const std::string error = write_file_atomic(path.string(), data);
    const bool should_work = kind <= 3;
    SCOPED_TRACE("round " + std::to_string(round) + ", kind " + std::to_string(kind));
    if (should_work) {
      ASSERT_EQ(error, "");
      EXPECT_EQ(slurp(path), data);
      EXPECT_EQ(slurp(file), data);
      EXPECT_EQ(fs::is_symlink(path), link);
      EXPECT_EQ(mode_of(file), old.empty() ? (0666 & ~mask) : old_mode);
    } else {
      EXPECT_NE(error.find(path.string()), std::string::npos) << error;
      EXPECT_EQ(kind == 4, fs::is_directory(path));
    }
    for (const fs::path& d : {root, root / "sub"}) {
      EXPECT_TRUE(temporaries(d).empty()) << d;
    }
  }
}

}  // namespace
}  // namespace coplan::file_io_test
