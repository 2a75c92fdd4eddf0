// The process backend: an external program performs the operators and speaks newline-delimited
// JSON on its stdin/stdout (protocol in docs/backends.md). The program runs in a process group of
// its own; it must first say {"type":"ready"}. One I/O thread reads and writes its pipes, which
// are non-blocking on this side with bounded buffers, so the executor's thread never waits on
// the program. A message that cannot be used, an over-long line, a stdin the program does not
// read or a program that exits or closes its stdout loses the backend: running operators fail
// with reason "backend-lost" and the trace names the cause; later starts fail at once. close()
// asks the program to shut down and kills its process group after a grace period. Needs the real
// clock.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>

#include "runtime/executor/backend.hpp"

namespace coplan::backends {

// The protocol version this executor speaks; a ready message may name it ("protocol":1).
inline constexpr int kProcessProtocol = 1;

struct ProcessOptions {
  exec::Micros ready_timeout = 10'000'000;       // from start-up to {"type":"ready"}
  exec::Micros kill_grace = 1'000'000;           // from shutdown (or loss) to SIGKILL of the group
  std::size_t max_line = std::size_t{1} << 20;   // bytes of one message, newline excluded
  std::size_t max_input = std::size_t{1} << 20;  // bytes waiting for the program's stdin
};

// One message from the program, decoded and checked against the plan.
struct BackendMessage {
  enum class Kind { ready, done, world };
  Kind kind = Kind::world;
  int protocol = kProcessProtocol;  // ready
  int op = -1;                      // done
  int attempt = 0;                  // done
  bool ok = false;                  // done
  std::string reason;               // done, failures only ("" = none given)
  exec::WorldEvent world;           // world
};

// The outcome of decoding one line: a message, or the field that is wrong ("line" when the line
// is not a JSON object) and what is wrong with it.
struct DecodedMessage {
  std::optional<BackendMessage> message;
  std::string field;
  std::string error;
  explicit operator bool() const { return message.has_value(); }
};

// Decodes one line (without its newline). Operator ids must be below `op_count` (-1: the plan's
// operator count), agents must be agents of `plan`. Pure: no I/O, no state.
DecodedMessage decode_backend_message(std::string_view line, const exec::Plan& plan,
                                      int op_count = -1);

class ProcessBackend : public exec::Backend {
 public:
  explicit ProcessBackend(std::string command, ProcessOptions options = {})
      : command_(std::move(command)), options_(options) {}
  ~ProcessBackend() override;

  std::string name() const override { return "process"; }
  // Starts the program and waits for its ready message (at most options.ready_timeout). A
  // program that fails to start up loses the backend (the run then fails with the reason in its
  // trace); only a failure to create the process is returned as an error.
  std::string open(exec::EventLoop& loop, const exec::Plan& plan) override;
  void start(const exec::Operator& op, int attempt) override;
  void cancel(int op, int attempt) override;
  void ask(const exec::AskPoint& ask) override;
  void retract(const exec::Retraction& r) override;
  // Sends {"type":"release","op":N,"attempt":A,"agent":ARM}: the person pulled the part of a
  // pass; the program opens the gripper and answers `done`.
  std::string release(const exec::Operator& op, int attempt) override;
  void close() override;

  // Thread-safe, for a SIGINT handler: every backend waiting in open() for its ready message
  // stops waiting (and its later starts fail at once).
  static void interrupt_start_up();

 private:
  void send(std::string line);
  void io_loop();
  bool read_available();  // true when more may be waiting
  void write_available();
  void handle_line(std::string_view line);
  void lose(const std::string& message);
  void lose_locked(const std::string& message);
  void note_exit(int code, int signal);
  void wake();

  std::string command_;
  ProcessOptions options_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  pid_t pid_ = -1;  // the program, leader of its own process group
  int pidfd_ = -1;  // -1 when the kernel has no pidfd_open: exits are then polled
  int to_child_ = -1, from_child_ = -1;
  int wake_read_ = -1, wake_write_ = -1;
  std::thread io_;

  std::mutex mutex_;  // everything below
  std::condition_variable changed_;
  std::string outbox_;          // bytes for the program's stdin
  bool close_input_ = false;    // close its stdin once the outbox is written
  bool ready_ = false;          // it said ready
  bool interrupted_ = false;    // interrupt_start_up() during open()
  bool exited_ = false;         // the program has ended (not yet reaped)
  bool stdout_closed_ = false;  // EOF on its stdout
  std::string exit_text_;       // "exited with status 3", once exited_
  std::string pending_loss_;    // stdout or stdin closed: lost unless it exits first
  exec::Micros pending_since_ = 0;
  std::string buffer_;  // unread bytes of its stdout
  std::size_t scanned_ = 0;
  int messages_ = 0;
  int op_count_ = 0;  // highest operator id started + 1, at least the plan's count
  // Passes started and not yet released: a success for one of them breaks the protocol.
  std::set<std::pair<int, int>> unreleased_;  // (op, attempt)
  std::atomic<bool> lost_{false}, stopping_{false}, closed_{false};
};

}  // namespace coplan::backends
