#include "runtime/backends/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>

namespace coplan::backends {

using nlohmann::json;

ProcessBackend::~ProcessBackend() {
  close();
}

std::string ProcessBackend::open(exec::EventLoop& loop, const exec::Plan& plan) {
  loop_ = &loop;
  plan_ = &plan;
  int in[2], out[2];
  if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0) {
    return std::string("process backend: pipe: ") + std::strerror(errno);
  }
  signal(SIGPIPE, SIG_IGN);
  pid_ = fork();
  if (pid_ < 0) return std::string("process backend: fork: ") + std::strerror(errno);
  if (pid_ == 0) {
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    std::string exec_command = "exec " + command_;
    execl("/bin/sh", "sh", "-c", exec_command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  to_child_ = in[1];
  from_child_ = out[0];
  reader_ = std::thread([this] { read_loop(); });
  return "";
}

void ProcessBackend::send(const std::string& line) {
  std::lock_guard lock(write_mutex_);
  if (to_child_ < 0) return;
  std::string data = line + "\n";
  std::size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(to_child_, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      if (!closing_) lose(std::string("process backend: cannot write: ") + std::strerror(errno));
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

void ProcessBackend::start(const exec::Operator& op, int attempt) {
  if (lost_) {
    loop_->post(exec::completion(op.id, attempt, false, "backend-lost"));
    return;
  }
  json agents = json::array(), params = json::object();
  for (int a : op.agents) agents.push_back(plan_->agents[static_cast<std::size_t>(a)]);
  for (const auto& [k, v] : op.params) params[k] = v;
  json msg = {{"type", "start"},    {"op", op.id},
              {"attempt", attempt}, {"operator", op.name},
              {"label", op.label},  {"agents", agents},
              {"params", params},   {"duration", static_cast<double>(op.duration) / 1e6}};
  send(msg.dump());
}

void ProcessBackend::cancel(int op, int attempt) {
  if (!lost_) send(json{{"type", "cancel"}, {"op", op}, {"attempt", attempt}}.dump());
}

void ProcessBackend::ask(const exec::AskPoint& ask) {
  send(json{
      {"type", "ask"}, {"task", ask.task}, {"chosen", ask.chosen}, {"candidates", ask.candidates}}
           .dump());
}

void ProcessBackend::lose(const std::string& message) {
  if (lost_.exchange(true)) return;
  loop_->post(exec::backend_lost(message));
}

std::string ProcessBackend::exit_description() {
  int status = 0;
  pid_t pid = pid_.exchange(-1);
  if (pid <= 0 || waitpid(pid, &status, 0) != pid) return "the process ended";
  if (WIFEXITED(status))
    return "the process exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "the process was killed by signal " + std::to_string(WTERMSIG(status));
  return "the process ended";
}

void ProcessBackend::read_loop() {
  std::string buffer;
  char chunk[4096];
  int number = 0;
  for (;;) {
    ssize_t n = ::read(from_child_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    buffer.append(chunk, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = buffer.find('\n')) != std::string::npos;) {
      std::string line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      if (!line.empty() && !lost_) handle_line(line, ++number);
    }
  }
  if (!closing_) lose("process backend: " + exit_description());
}

namespace {

exec::WorldEvent world_from(const json& j, const std::string& type) {
  exec::WorldEvent w;
  if (type == "error_button") {
    w.kind = exec::WorldKind::error_button;
    w.agent = j.value("agent", "");
    w.op = j.value("op", -1);
  } else if (type == "force") {
    w.kind = exec::WorldKind::force;
    w.agent = j.value("agent", "");
    w.value = j.value("pattern", "");
  } else if (type == "feedback") {
    w.kind = exec::WorldKind::preference;
    w.network = j.at("network").get<std::string>();
    w.node = j.at("node").get<std::string>();
    w.value = j.at("preferred").get<std::string>();
    for (auto& [k, v] : j.value("given", json::object()).items()) {
      w.given.emplace_back(k, v.get<std::string>());
    }
  } else if (type == "answer") {
    w.kind = exec::WorldKind::answer;
    w.task = j.at("task").get<std::string>();
    w.value = j.at("value").get<std::string>();
  } else {
    w.kind = exec::WorldKind::note;
    w.value = j.value("text", "");
  }
  return w;
}

}  // namespace

void ProcessBackend::handle_line(const std::string& line, int number) {
  std::string where = "process backend: message " + std::to_string(number) + ": ";
  json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("type") || !j["type"].is_string()) {
    lose(where + "malformed (expected a JSON object with a \"type\"): " + line.substr(0, 80));
    return;
  }
  std::string type = j["type"].get<std::string>();
  try {
    if (type == "done") {
      loop_->post(exec::completion(j.at("op").get<int>(), j.at("attempt").get<int>(),
                                   j.at("ok").get<bool>(), j.value("reason", "")));
    } else if (type == "error_button" || type == "force" || type == "feedback" ||
               type == "answer" || type == "note") {
      loop_->post(exec::world_event(world_from(j, type)));
    } else {
      lose(where + "unknown message type '" + type + "'");
    }
  } catch (const std::exception& e) {
    lose(where + "bad '" + type + "' message: " + e.what());
  }
}

void ProcessBackend::close() {
  if (closing_.exchange(true)) return;
  if (pid_ > 0 && !lost_) send(R"({"type":"shutdown"})");
  {
    std::lock_guard lock(write_mutex_);
    if (to_child_ >= 0) ::close(to_child_);
    to_child_ = -1;
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  for (pid_t pid = pid_.load(); pid > 0 && waitpid(pid, nullptr, WNOHANG) == 0; pid = pid_.load()) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      break;
    }
    usleep(5000);
  }
  pid_ = -1;
  if (reader_.joinable()) reader_.join();
  if (from_child_ >= 0) ::close(from_child_);
  from_child_ = -1;
}

}  // namespace coplan::backends
