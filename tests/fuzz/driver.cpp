// The standalone driver of the fuzz targets, for builds without libFuzzer (the test suite):
// runs every input given (files, or directories searched recursively), then a fixed number of
// seeded mutations of them, so a regression on the corpus or near it fails the suite with the
// same property checks that tools/fuzz runs coverage-guided.
//
//   fuzz_task [--mutations N] [--seed S] [--max-len BYTES] [--dict FILE] [--ext .task] PATH...
//
// --ext keeps only the files of a directory whose names end so (files named directly are kept).
//
// A failing input (a failed property, a crash) is written to ./fuzz-failure-<target>-<n> first.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz.hpp"

namespace {

namespace fs = std::filesystem;

// The input being run, for the signal handler.
const std::string* g_current = nullptr;
char g_failure_path[256] = "fuzz-failure";

void on_fatal_signal(int sig) {
  if (g_current != nullptr) {
    int fd = ::open(g_failure_path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const char* p = g_current->data();
      std::size_t left = g_current->size();
      while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n <= 0) break;
        p += n;
        left -= static_cast<std::size_t>(n);
      }
      ::close(fd);
      const char msg[] = "fuzz: the failing input was written to ";
      [[maybe_unused]] auto r1 = ::write(2, msg, sizeof msg - 1);
      [[maybe_unused]] auto r2 = ::write(2, g_failure_path, std::strlen(g_failure_path));
      [[maybe_unused]] auto r3 = ::write(2, "\n", 1);
    }
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

bool read_file(const fs::path& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

// libFuzzer's dictionary format: one `name="value"` per line, with \\, \" and \xNN escapes.
std::vector<std::string> read_dictionary(const fs::path& path) {
  std::vector<std::string> words;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    auto open = line.find('"');
    auto close = line.rfind('"');
    if (line.empty() || line[0] == '#' || open == std::string::npos || close <= open) continue;
    std::string word;
    for (std::size_t i = open + 1; i < close; ++i) {
      if (line[i] == '\\' && i + 1 < close) {
        char c = line[++i];
        if (c == 'x' && i + 2 < close) {
          word += static_cast<char>(std::stoi(line.substr(i + 1, 2), nullptr, 16));
          i += 2;
        } else {
          word += c;
        }
      } else {
        word += line[i];
      }
    }
    words.push_back(word);
  }
  return words;
}

struct Mutator {
  std::mt19937_64 rng;
  const std::vector<std::string>& inputs;
  const std::vector<std::string>& words;
  std::size_t max_len;

  std::size_t pick(std::size_t n) { return n == 0 ? 0 : rng() % n; }

  void once(std::string& s) {
    switch (pick(8)) {
      case 0:  // flip a bit
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << pick(8));
        break;
      case 1:  // replace a byte
        if (!s.empty()) s[pick(s.size())] = static_cast<char>(pick(256));
        break;
      case 2:  // insert a byte, often a structural one
        s.insert(pick(s.size() + 1), 1, "{}();:=,\"\n 0-.e/*"[pick(17)]);
        break;
      case 3: {  // delete a stretch
        if (s.empty()) break;
        std::size_t at = pick(s.size());
        s.erase(at, 1 + pick(std::min<std::size_t>(16, s.size() - at)));
        break;
      }
      case 4: {  // duplicate a stretch
        if (s.empty()) break;
        std::size_t at = pick(s.size());
        std::string part = s.substr(at, 1 + pick(32));
        s.insert(pick(s.size() + 1), part);
        break;
      }
      case 5: {  // splice in a piece of another input
        const std::string& other = inputs[pick(inputs.size())];
        if (other.empty()) break;
        std::size_t at = pick(other.size());
        s.insert(pick(s.size() + 1), other.substr(at, 1 + pick(64)));
        break;
      }
      case 6:  // a dictionary word
        if (!words.empty()) s.insert(pick(s.size() + 1), words[pick(words.size())]);
        break;
      default: {  // an interesting number
        static const char* numbers[] = {"0",     "-1",   "1e400", "nan",       "4294967297",
                                        "1e-320", "2.9", "65537", "1e20",      "-0",
                                        "9223372036854775807", "inf", "0x10", "1e308"};
        s.insert(pick(s.size() + 1), numbers[pick(std::size(numbers))]);
        break;
      }
    }
    if (s.size() > max_len) s.resize(max_len);
  }
};

bool ends_with_any(const std::string& name, const std::vector<std::string>& suffixes) {
  if (suffixes.empty()) return true;
  for (const auto& s : suffixes) {
    if (name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) return true;
  }
  return false;
}

void collect(const fs::path& path, const std::vector<std::string>& suffixes,
             std::vector<std::string>& inputs) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(path, ec)) {
      if (e.is_regular_file() && ends_with_any(e.path().filename().string(), suffixes)) {
        files.push_back(e.path());
      }
    }
    std::sort(files.begin(), files.end());  // the order, and so the mutations, are reproducible
    for (const auto& f : files) collect(f, {}, inputs);
    return;
  }
  std::string text;
  if (!read_file(path, text)) {
    std::cerr << "fuzz: cannot read " << path.string() << "\n";
    std::exit(2);
  }
  inputs.push_back(std::move(text));
}

void run(const std::string& input) {
  g_current = &input;
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  g_current = nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  long mutations = 0;
  unsigned long long seed = 1;
  std::size_t max_len = 64 * 1024;
  std::vector<std::string> words;
  std::vector<std::string> inputs;
  std::vector<std::string> suffixes;
  std::vector<std::string> paths;
  std::string target = fs::path(argv[0]).filename().string();
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "fuzz: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << "usage: " << target
                << " [--mutations N] [--seed S] [--max-len BYTES] [--dict FILE] [--ext SUFFIX] PATH...\n";
      return 0;
    }
    if (a == "--mutations") {
      mutations = std::stol(value());
    } else if (a == "--seed") {
      seed = std::stoull(value());
    } else if (a == "--max-len") {
      max_len = std::stoul(value());
    } else if (a == "--dict") {
      words = read_dictionary(value());
    } else if (a == "--ext") {
      suffixes.push_back(value());
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "fuzz: unknown option " << a
                << " (usage: " << target
                << " [--mutations N] [--seed S] [--max-len BYTES] [--dict FILE] [--ext SUFFIX] PATH...)\n";
      return 2;
    } else {
      paths.push_back(a);
    }
  }
  for (const auto& p : paths) collect(p, suffixes, inputs);
  if (inputs.empty()) {
    std::cerr << "fuzz: no inputs\n";
    return 2;
  }
  std::snprintf(g_failure_path, sizeof g_failure_path, "fuzz-failure-%s", target.c_str());
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, on_fatal_signal);

  for (const auto& input : inputs) run(input);
  Mutator m{std::mt19937_64(seed), inputs, words, max_len};
  for (long n = 0; n < mutations; ++n) {
    std::string s = inputs[m.pick(inputs.size())];
    for (std::size_t k = 1 + m.pick(4); k > 0; --k) m.once(s);
    run(s);
  }
  std::cout << target << ": " << inputs.size() << " inputs and " << mutations
            << " mutations (seed " << seed << ") ran clean\n";
  return 0;
}
