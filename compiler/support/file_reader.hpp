// The one reader of files that users name: task files and their imports, plans, traces, fault
// scripts, scenes, networks, models and robot descriptions. It cannot be made to hang or to
// exhaust memory: the file is opened without blocking (O_NONBLOCK, so a FIFO without a writer
// does not wait), the opened descriptor is checked (fstat, not the path, so nothing can be
// swapped in between), anything but a regular file is refused (directories, FIFOs, devices such
// as /dev/zero, sockets), a file larger than the limit is refused before a byte is read, and
// reading stops at the limit even when the file grows meanwhile. Symbolic links to regular files
// are followed. Header-only, so that every library (the runtime's too) can use it.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

namespace coplan {

// The default limit for files read whole (task files: LoadOptions::max_file_bytes).
inline constexpr std::size_t kDefaultMaxFileBytes = std::size_t{512} << 20;

enum class ReadFailure {
  none,
  not_found,    // no such file (or a symbolic link to nothing)
  not_regular,  // a directory, FIFO, device or socket
  too_large,    // larger than the limit, found by fstat or while reading
  unreadable,   // permissions, I/O errors
};

struct FileReadError {
  ReadFailure kind = ReadFailure::none;
  // What is wrong, without the path: "it is a FIFO (named pipe)", "permission denied".
  std::string reason;
  // too_large: the size fstat gave, or 0 when the file grew past the limit while being read.
  std::uint64_t size = 0;
  std::size_t limit = 0;
};

namespace file_reader_detail {

inline const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "it is a directory";
  if (S_ISFIFO(mode)) return "it is a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "it is a character device";
  if (S_ISBLK(mode)) return "it is a block device";
  if (S_ISSOCK(mode)) return "it is a socket";
  return "it is not a regular file";
}

inline std::optional<std::string> fail(FileReadError& error, ReadFailure kind, std::string reason,
                                       std::uint64_t size = 0, std::size_t limit = 0) {
  error = {kind, std::move(reason), size, limit};
  return std::nullopt;
}

struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace file_reader_detail

namespace file_reader_detail {

// Opens `path` for reading without blocking and checks the opened file: a descriptor of a
// regular file within the limit (its fstat size in `size`), or -1 with `error` set.
inline int open_regular(const std::string& path, std::size_t max_bytes, FileReadError& error,
                        std::uint64_t& size) {
  error = {};
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    int e = errno;
    struct stat st {};
    switch (e) {
      case ENOENT:
        fail(error, ReadFailure::not_found, "no such file");
        return -1;
      case EACCES:
      case EPERM:
        fail(error, ReadFailure::unreadable, "permission denied");
        return -1;
      case ENXIO:  // a socket, or a device without a driver: neither can be opened
        if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
          fail(error, ReadFailure::not_regular, file_kind(st.st_mode));
          return -1;
        }
        break;
      default:
        break;
    }
    fail(error, ReadFailure::unreadable, std::strerror(e));
    return -1;
  }
  Descriptor file{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    fail(error, ReadFailure::unreadable, std::strerror(errno));
    return -1;
  }
  if (!S_ISREG(st.st_mode)) {
    fail(error, ReadFailure::not_regular, file_kind(st.st_mode));
    return -1;
  }
  size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    fail(error, ReadFailure::too_large, "larger than the limit", size, max_bytes);
    return -1;
  }
  file.fd = -1;  // handed to the caller
  return fd;
}

}  // namespace file_reader_detail

// Whether `path` is a regular file within the limit that can be opened, without reading it (and
// without blocking: for checking the arguments of a command before starting the work).
inline bool check_regular_file(const std::string& path, FileReadError& error,
                               std::size_t max_bytes = kDefaultMaxFileBytes) {
  std::uint64_t size = 0;
  file_reader_detail::Descriptor file{
      file_reader_detail::open_regular(path, max_bytes, error, size)};
  return file.fd >= 0;
}

// The whole content of the regular file at `path`, at most `max_bytes` long; or nullopt with
// `error` saying why not.
inline std::optional<std::string> read_regular_file(const std::string& path, std::size_t max_bytes,
                                                    FileReadError& error) {
  namespace d = file_reader_detail;
  std::uint64_t stat_size = 0;
  d::Descriptor file{d::open_regular(path, max_bytes, error, stat_size)};
  if (file.fd < 0) return std::nullopt;
  // One byte more than the limit is room enough to see that the file grew past it.
  const std::size_t room = max_bytes == SIZE_MAX ? max_bytes : max_bytes + 1;
  std::string text;
  text.resize(std::min<std::uint64_t>(stat_size + 1, room));
  std::size_t length = 0;
  for (;;) {
    if (length == text.size()) {
      if (text.size() >= room) break;
      text.resize(std::min<std::size_t>(room, std::max<std::size_t>(text.size() * 2, 64 << 10)));
    }
    ssize_t n = ::read(file.fd, text.data() + length, text.size() - length);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return d::fail(error, ReadFailure::unreadable, std::strerror(errno));
    if (n == 0) break;
    length += static_cast<std::size_t>(n);
  }
  if (length > max_bytes) {
    return d::fail(error, ReadFailure::too_large, "grew past the limit while being read", 0,
                   max_bytes);
  }
  text.resize(length);
  return text;
}

// What is wrong, without the path: "it is a FIFO (named pipe), not a regular file", "permission
// denied", "it is 700 bytes, over the limit of 512 bytes".
inline std::string read_error_reason(const FileReadError& error) {
  if (error.kind == ReadFailure::too_large) {
    if (error.size > 0) {
      return "it is " + std::to_string(error.size) + " bytes, over the limit of " +
             std::to_string(error.limit) + " bytes";
    }
    return "it grew past the limit of " + std::to_string(error.limit) + " bytes while being read";
  }
  if (error.kind == ReadFailure::not_regular) return error.reason + ", not a regular file";
  return error.reason;
}

// "cannot read 'PATH': it is a FIFO (named pipe), not a regular file", or for a file over the
// limit "'PATH' is 700 bytes; the limit is 512 bytes", naming the path as `shown`.
inline std::string describe_read_error(const std::string& shown, const FileReadError& error) {
  if (error.kind == ReadFailure::too_large) {
    if (error.size > 0) {
      return "'" + shown + "' is " + std::to_string(error.size) + " bytes; the limit is " +
             std::to_string(error.limit) + " bytes";
    }
    return "'" + shown + "' is larger than the limit of " + std::to_string(error.limit) +
           " bytes (it grew while being read)";
  }
  return "cannot read '" + shown + "': " + read_error_reason(error);
}

// read_regular_file with the default limit and the message of describe_read_error.
inline std::optional<std::string> read_regular_file(const std::string& path, std::string& message,
                                                    std::size_t max_bytes = kDefaultMaxFileBytes) {
  FileReadError error;
  auto text = read_regular_file(path, max_bytes, error);
  if (!text) message = describe_read_error(path, error);
  return text;
}

}  // namespace coplan
