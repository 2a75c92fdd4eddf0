// The process backend: an external program performs the operators and speaks newline-delimited
// JSON on its stdin/stdout (protocol in docs/backends.md). A malformed message or a dying
// process loses the backend: running operators fail with reason "backend-lost" and the trace
// names the cause; later starts fail at once. Needs the real clock.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "runtime/executor/backend.hpp"

namespace coplan::backends {

class ProcessBackend : public exec::Backend {
 public:
  explicit ProcessBackend(std::string command) : command_(std::move(command)) {}
  ~ProcessBackend() override;

  std::string name() const override { return "process"; }
  std::string open(exec::EventLoop& loop, const exec::Plan& plan) override;
  void start(const exec::Operator& op, int attempt) override;
  void cancel(int op, int attempt) override;
  void ask(const exec::AskPoint& ask) override;
  void close() override;

 private:
  void send(const std::string& line);
  void read_loop();
  void handle_line(const std::string& line, int number);
  void lose(const std::string& message);
  std::string exit_description();

  std::string command_;
  exec::EventLoop* loop_ = nullptr;
  const exec::Plan* plan_ = nullptr;
  std::atomic<pid_t> pid_{-1};
  int to_child_ = -1, from_child_ = -1;
  std::mutex write_mutex_;
  std::thread reader_;
  std::atomic<bool> lost_{false}, closing_{false};
};

}  // namespace coplan::backends
