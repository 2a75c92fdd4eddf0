#include "compiler/support/file_io.hpp"

#include "compiler/support/file_reader.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace coplan {

namespace {

// Links followed before giving up, as the kernel does (ELOOP).
constexpr int kMaxLinks = 40;
// Longest part of the target's name kept in a temporary's name, so that it stays within NAME_MAX.
constexpr std::size_t kMaxNameInTemp = 200;

std::string errno_text() {
  return std::strerror(errno);
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string name_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string temp_prefix(const std::string& target) {
  return "." + name_of(target).substr(0, kMaxNameInTemp) + ".tmp.";
}

// The file a chain of symbolic links starting at `path` ends at (`path` itself when it is not a
// link); it need not exist (a new file, or a dangling link's target). "" and `error` on failure.
std::string follow_links(const std::string& path, std::string& error) {
  std::string current = path;
  for (int hops = 0; hops <= kMaxLinks; ++hops) {
    struct stat st {};
    if (::lstat(current.c_str(), &st) != 0) {
      if (errno == ENOENT) return current;
      error = "cannot look up " + current + ": " + errno_text();
      return "";
    }
    if (!S_ISLNK(st.st_mode)) return current;
    std::vector<char> buffer(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1);
    ssize_t n = ::readlink(current.c_str(), buffer.data(), buffer.size());
    if (n < 0) {
      error = "cannot read the symbolic link " + current + ": " + errno_text();
      return "";
    }
    if (static_cast<std::size_t>(n) >= buffer.size()) {  // the link changed under us
      error = "the symbolic link " + current + " changed while it was read";
      return "";
    }
    std::string link(buffer.data(), static_cast<std::size_t>(n));
    if (link.empty()) {
      error = "the symbolic link " + current + " is empty";
      return "";
    }
    current = link[0] == '/' ? link : dir_of(current) + "/" + link;
  }
  error = "too many levels of symbolic links from " + path;
  return "";
}

// The temporary being written: closed and removed unless it was renamed into place, also when an
// exception leaves the writer.
struct Temporary {
  std::string path;
  int fd = -1;
  bool renamed = false;
  ~Temporary() {
    if (fd >= 0) ::close(fd);
    if (!renamed && !path.empty()) ::unlink(path.c_str());
  }
};

bool write_all(int fd, std::string_view data) {
  std::size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {
      errno = EIO;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// A file that exists but is not a regular file (a pipe, a terminal, /dev/null): there is nothing
// to rename over, so it is written directly.
std::string write_in_place(const std::string& path, std::string_view data) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return "cannot write " + path + ": " + errno_text();
  bool ok = write_all(fd, data);
  std::string error = ok ? "" : "cannot write " + path + ": " + errno_text();
  if (::close(fd) != 0 && ok) error = "cannot write " + path + ": " + errno_text();
  return error;
}

// The pid in a temporary's name after the prefix ("1234.7"), or 0.
pid_t pid_of_temporary(std::string_view rest) {
  const auto dot = rest.find('.');
  if (dot == 0 || dot == std::string_view::npos) return 0;
  pid_t pid = 0;
  for (char c : rest.substr(0, dot)) {
    if (c < '0' || c > '9' || pid > 100'000'000) return 0;
    pid = pid * 10 + (c - '0');
  }
  for (char c : rest.substr(dot + 1)) {
    if (c < '0' || c > '9') return 0;
  }
  return dot + 1 < rest.size() ? pid : 0;
}

std::size_t remove_stale_of(const std::string& target) {
  const std::string dir = dir_of(target);
  const std::string prefix = temp_prefix(target);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    std::string_view name = e->d_name;
    if (!name.starts_with(prefix)) continue;
    const pid_t pid = pid_of_temporary(name.substr(prefix.size()));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    stale.emplace_back(name);
  }
  ::closedir(d);
  std::size_t removed = 0;
  for (const std::string& name : stale) removed += ::unlink((dir + "/" + name).c_str()) == 0;
  return removed;
}

}  // namespace

std::optional<std::string> read_text_file(const std::string& path, std::string& error) {
  // Regular files only, opened without blocking, within the size limit (file_reader.hpp).
  FileReadError failure;
  auto text = read_regular_file(path, kDefaultMaxFileBytes, failure);
  if (!text) {
    error = path + ": cannot read";
    if (failure.kind != ReadFailure::not_found) error += ": " + read_error_reason(failure);
  }
  return text;
}

std::string write_file_atomic(const std::string& path, std::string_view data) {
  if (path.empty()) return "cannot write a file without a name";
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) return "cannot write " + path + ": it is a directory";
  if (exists && !S_ISREG(st.st_mode)) return write_in_place(path, data);

  std::string error;
  const std::string target = follow_links(path, error);
  if (target.empty()) return "cannot write " + path + ": " + error;
  const std::string shown = target == path ? path : path + " (-> " + target + ")";
  auto fail = [&](const std::string& step) {
    return "cannot write " + shown + ": " + step + ": " + errno_text();
  };

  const std::string dir = dir_of(target);
  static std::atomic<unsigned> counter{0};
  Temporary tmp;
  const std::string base = dir + "/" + temp_prefix(target) + std::to_string(::getpid()) + ".";
  for (int tries = 0; tmp.fd < 0; ++tries) {
    tmp.path = base + std::to_string(counter.fetch_add(1));
    // 0666: the kernel takes the umask off (and applies a default ACL), as for any new file.
    tmp.fd = ::open(tmp.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (tmp.fd < 0 && (errno != EEXIST || tries >= 100)) {
      std::string message = fail("cannot create a temporary file in " + dir);
      tmp.path.clear();  // nothing of ours to remove
      return message;
    }
  }
  if (!write_all(tmp.fd, data)) return fail("cannot write the temporary file " + tmp.path);
  if (exists) {
    // The replaced file's owner (where permitted) and mode; chown first, as it clears set-id bits.
    // Best effort: another user's file in a directory we may write becomes ours, with its mode.
    if (::fchown(tmp.fd, st.st_uid, st.st_gid) != 0) errno = 0;
    if (::fchmod(tmp.fd, st.st_mode & 07777) != 0) return fail("cannot set the file's mode");
  }
  if (::fsync(tmp.fd) != 0) return fail("cannot flush the temporary file to disk");
  const int fd = tmp.fd;
  tmp.fd = -1;
  if (::close(fd) != 0) return fail("cannot close the temporary file");
  if (::rename(tmp.path.c_str(), target.c_str()) != 0) return fail("cannot rename over it");
  tmp.renamed = true;
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    const bool synced = ::fsync(dfd) == 0 || errno == EINVAL;  // EINVAL: not supported here
    std::string message = synced ? "" : fail("written, but syncing the directory failed");
    ::close(dfd);
    if (!message.empty()) return message;
  }
  remove_stale_of(target);
  return "";
}

std::size_t remove_stale_temporaries(const std::string& path) {
  std::string error;
  const std::string target = follow_links(path, error);
  return target.empty() ? 0 : remove_stale_of(target);
}

}  // namespace coplan
