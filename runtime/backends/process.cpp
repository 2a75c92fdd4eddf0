#include "runtime/backends/process.hpp"
#include "compiler/support/json_text.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

namespace coplan::backends {

using nlohmann::json;

// ---- decoding ----------------------------------------------------------------------------------

namespace {

// At most `max` bytes of `text` as printable ASCII: other bytes become \xNN, so that a line of
// any bytes can be quoted in a trace.
std::string process_excerpt(std::string_view text, std::size_t max = 80) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (text.size() > max) out += "...";
  return out;
}

std::string process_value_text(const json& v) {
  return process_excerpt(v.dump(-1, ' ', false, json::error_handler_t::replace), 40);
}

std::string process_kind(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    default:
      return "a number";
  }
}

// Reads the fields of one message; the first problem is kept.
class MessageReader {
 public:
  MessageReader(const json& j, const exec::Plan& plan, int op_count)
      : j_(j), plan_(plan), op_count_(op_count) {}

  bool failed() const { return !field_.empty(); }
  DecodedMessage result(BackendMessage m) const {
    DecodedMessage d;
    if (failed()) {
      d.field = field_;
      d.error = error_;
    } else {
      d.message = std::move(m);
    }
    return d;
  }
  void fail(std::string field, std::string error) {
    if (failed()) return;
    field_ = std::move(field);
    error_ = std::move(error);
  }

  const json* find(const char* field, bool required, const std::string& what) {
    if (failed()) return nullptr;
    auto it = j_.find(field);
    if (it == j_.end()) {
      if (required) fail(field, std::string("'") + field + "' is missing; it must be " + what);
      return nullptr;
    }
    return &*it;
  }

  // A whole number from lo to hi; `out` is left alone when the field is absent and optional.
  void integer(const char* field, long long lo, long long hi, const std::string& what, int& out,
               bool required = true) {
    const json* v = find(field, required, what);
    if (!v) return;
    auto bad = [&](const std::string& why) {
      fail(field, std::string("'") + field + "' must be " + what + why + ", got " +
                      process_value_text(*v));
    };
    if (!v->is_number_integer()) return bad(v->is_number() ? " (a whole number)" : "");
    if (v->is_number_unsigned()) {  // every integer from 0 up is read as unsigned
      auto u = v->get<unsigned long long>();
      if (u > static_cast<unsigned long long>(hi) ||
          (lo > 0 && u < static_cast<unsigned long long>(lo)))
        return bad("");
      out = static_cast<int>(u);
      return;
    }
    auto s = v->get<long long>();
    if (s < lo || s > hi) return bad("");
    out = static_cast<int>(s);
  }

  void text(const char* field, std::string& out, bool required = true, bool allow_empty = false) {
    const std::string what = allow_empty ? "a string" : "a non-empty string";
    const json* v = find(field, required, what);
    if (!v) return;
    if (!v->is_string()) {
      fail(field, std::string("'") + field + "' must be " + what + ", got " + process_kind(*v));
      return;
    }
    out = v->get<std::string>();
    if (out.empty() && !allow_empty) fail(field, std::string("'") + field + "' must not be empty");
  }

  void boolean(const char* field, bool& out) {
    const json* v = find(field, true, "true or false");
    if (!v) return;
    if (!v->is_boolean()) {
      fail(field,
           std::string("'") + field + "' must be true or false, got " + process_value_text(*v));
      return;
    }
    out = v->get<bool>();
  }

  void agent(const char* field, std::string& out) {
    std::string known;
    for (const auto& a : plan_.agents) known += (known.empty() ? "" : ", ") + a;
    text(field, out);
    if (failed()) return;
    if (plan_.find_agent(out) < 0) {
      fail(field, std::string("'") + field + "' must be an agent of the plan (" + known +
                      "), got '" + process_excerpt(out, 40) + "'");
    }
  }

  void op(const char* field, int& out, bool required) {
    if (op_count_ <= 0) {
      if (find(field, required, "an operator id") != nullptr) {
        fail(field, std::string("'") + field + "' names an operator, but the plan has none");
      }
      return;
    }
    integer(field, 0, op_count_ - 1,
            "an operator id of the plan, from 0 to " + std::to_string(op_count_ - 1), out,
            required);
  }

  void given(std::vector<std::pair<std::string, std::string>>& out) {
    const json* v = find("given", false, "");
    if (!v) return;
    if (!v->is_object()) {
      fail("given", "'given' must be an object of node names and values, got " + process_kind(*v));
      return;
    }
    for (const auto& [k, value] : v->items()) {
      if (!value.is_string() || value.get_ref<const std::string&>().empty()) {
        fail("given." + k, "'given." + process_excerpt(k, 40) +
                               "' must be a non-empty string (a value of the node), got " +
                               process_value_text(value));
        return;
      }
      out.emplace_back(k, value.get<std::string>());
    }
  }

 private:
  const json& j_;
  const exec::Plan& plan_;
  int op_count_;
  std::string field_, error_;
};

}  // namespace

DecodedMessage decode_backend_message(std::string_view line, const exec::Plan& plan, int op_count) {
  if (op_count < 0) op_count = static_cast<int>(std::min<std::size_t>(plan.ops.size(), INT_MAX));
  const bool nul = json_nul_offset(line) != std::string_view::npos;
  json j = nul ? json() : json::parse(line.begin(), line.end(), nullptr, false);
  if (nul || j.is_discarded() || !j.is_object()) {
    DecodedMessage d;
    d.field = "line";
    d.error = "malformed (expected one JSON object per line): " + process_excerpt(line);
    return d;
  }
  MessageReader r(j, plan, op_count);
  std::string type;
  r.text("type", type);
  BackendMessage m;
  if (r.failed()) return r.result(std::move(m));
  exec::WorldEvent& w = m.world;
  if (type == "ready") {
    m.kind = BackendMessage::Kind::ready;
    r.integer("protocol", kProcessProtocol, kProcessProtocol,
              "the protocol version this executor speaks, " + std::to_string(kProcessProtocol),
              m.protocol, false);
  } else if (type == "done") {
    m.kind = BackendMessage::Kind::done;
    r.op("op", m.op, true);
    r.integer("attempt", 1, INT_MAX, "an attempt number from 1 up", m.attempt);
    r.boolean("ok", m.ok);
    r.text("reason", m.reason, false);
  } else if (type == "error_button") {
    w.kind = exec::WorldKind::error_button;
    r.agent("agent", w.agent);
    r.op("op", w.op, false);
  } else if (type == "force") {
    w.kind = exec::WorldKind::force;
    r.agent("agent", w.agent);
    r.text("pattern", w.value);
  } else if (type == "feedback") {
    w.kind = exec::WorldKind::preference;
    r.text("network", w.network);
    r.text("node", w.node);
    r.text("preferred", w.value);
    r.given(w.given);
  } else if (type == "answer") {
    w.kind = exec::WorldKind::answer;
    r.text("task", w.task);
    r.text("value", w.value);
  } else if (type == "note") {
    w.kind = exec::WorldKind::note;
    r.text("text", w.value, true, true);
  } else {
    r.fail("type", "'type' is '" + process_excerpt(type, 40) +
                       "', not a message type (ready, done, error_button, force, feedback, "
                       "answer, note)");
  }
  return r.result(std::move(m));
}

// ---- the process -------------------------------------------------------------------------------

namespace {

exec::Micros process_clock() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string process_seconds(exec::Micros us) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", static_cast<double>(us) / 1e6);
  return buf;
}

// How long a closed stdout or stdin may precede the program's exit before it counts as a
// program that closed it and kept running.
constexpr exec::Micros kSettle = 100'000;

// Backends waiting for their ready message, for interrupt_start_up().
std::mutex process_starting_mutex;
std::vector<std::pair<std::mutex*, std::condition_variable*>> process_starting;
std::atomic<bool> process_start_up_interrupted{false};

}  // namespace

void ProcessBackend::interrupt_start_up() {
  std::lock_guard registry(process_starting_mutex);
  process_start_up_interrupted = true;
  for (auto [mutex, cv] : process_starting) {
    std::lock_guard lock(*mutex);
    cv->notify_all();
  }
}

ProcessBackend::~ProcessBackend() {
  close();
}

std::string ProcessBackend::open(exec::EventLoop& loop, const exec::Plan& plan) {
  loop_ = &loop;
  plan_ = &plan;
  op_count_ = static_cast<int>(std::min<std::size_t>(plan.ops.size(), INT_MAX));
  int in[2] = {-1, -1}, out[2] = {-1, -1}, wk[2] = {-1, -1};
  auto close_all = [&] {
    for (int fd : {in[0], in[1], out[0], out[1], wk[0], wk[1]})
      if (fd >= 0) ::close(fd);
  };
  if (pipe2(in, O_CLOEXEC) != 0 || pipe2(out, O_CLOEXEC) != 0 ||
      pipe2(wk, O_CLOEXEC | O_NONBLOCK) != 0) {
    std::string error = std::string("process backend: pipe: ") + std::strerror(errno);
    close_all();
    return error;
  }
  fcntl(in[1], F_SETFL, O_NONBLOCK);
  fcntl(out[0], F_SETFL, O_NONBLOCK);
  signal(SIGPIPE, SIG_IGN);  // a closed stdin is reported by write(), not by a signal
  std::string exec_command = "exec " + command_;
  sigset_t none;
  sigemptyset(&none);
  pid_t pid = fork();
  if (pid < 0) {
    std::string error = std::string("process backend: fork: ") + std::strerror(errno);
    close_all();
    return error;
  }
  if (pid == 0) {
    // The program gets a process group of its own (so that it and whatever it starts can be
    // killed together, and a Ctrl-C on the terminal reaches only coplan) and default signals.
    setpgid(0, 0);
    signal(SIGPIPE, SIG_DFL);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    execl("/bin/sh", "sh", "-c", exec_command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);  // as well, so that the group exists before any kill
  pid_ = pid;
#ifdef SYS_pidfd_open
  pidfd_ = static_cast<int>(syscall(SYS_pidfd_open, pid, 0));
#endif
  ::close(in[0]);
  ::close(out[1]);
  to_child_ = in[1];
  from_child_ = out[0];
  wake_read_ = wk[0];
  wake_write_ = wk[1];
  {
    std::lock_guard registry(process_starting_mutex);
    process_starting.emplace_back(&mutex_, &changed_);
  }
  io_ = std::thread([this] { io_loop(); });
  std::unique_lock lock(mutex_);
  changed_.wait_until(
      lock, std::chrono::steady_clock::now() + std::chrono::microseconds(options_.ready_timeout),
      [&] { return ready_ || lost_ || process_start_up_interrupted; });
  lock.unlock();
  {
    std::lock_guard registry(process_starting_mutex);
    std::erase(process_starting, std::make_pair(&mutex_, &changed_));
  }
  lock.lock();
  if (ready_ || lost_) return "";
  if (process_start_up_interrupted) {
    // The run is being stopped: no loss to report, starts fail at once.
    interrupted_ = true;
    lost_ = true;
    close_input_ = true;
    wake();
    return "";
  }
  lose_locked("the process did not say {\"type\":\"ready\"} within " +
              process_seconds(options_.ready_timeout) +
              " (a process backend writes it once it can take operators; "
              "see --process-ready-timeout)");
  return "";
}

void ProcessBackend::wake() {
  char c = 1;
  if (wake_write_ >= 0) (void)!::write(wake_write_, &c, 1);
}

void ProcessBackend::send(std::string line) {
  line += '\n';
  std::lock_guard lock(mutex_);
  if (lost_ || close_input_) return;
  if (outbox_.size() + line.size() > options_.max_input) {
    lose_locked("the process does not read its stdin: " + std::to_string(outbox_.size()) +
                " bytes are waiting for it (at most " + std::to_string(options_.max_input) + ")");
    return;
  }
  outbox_ += line;
  wake();
}

void ProcessBackend::start(const exec::Operator& op, int attempt) {
  {
    std::lock_guard lock(mutex_);
    op_count_ = std::max(op_count_, op.id + 1);
    if (exec::completes_on_release(*plan_, op)) unreleased_.insert({op.id, attempt});
  }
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
  send(msg.dump(-1, ' ', false, json::error_handler_t::replace));
}

std::string ProcessBackend::release(const exec::Operator& op, int attempt) {
  if (lost_) return "the process backend is lost";
  {
    std::lock_guard lock(mutex_);
    unreleased_.erase({op.id, attempt});
  }
  int arm = exec::release_arm(*plan_, op);
  send(json{{"type", "release"},
            {"op", op.id},
            {"attempt", attempt},
            {"agent", plan_->agents[static_cast<std::size_t>(arm)]}}
           .dump(-1, ' ', false, json::error_handler_t::replace));
  return "";
}

void ProcessBackend::cancel(int op, int attempt) {
  {
    std::lock_guard lock(mutex_);
    unreleased_.erase({op, attempt});
  }
  if (!lost_) send(json{{"type", "cancel"}, {"op", op}, {"attempt", attempt}}.dump());
}

void ProcessBackend::ask(const exec::AskPoint& ask) {
  send(json{
      {"type", "ask"}, {"task", ask.task}, {"chosen", ask.chosen}, {"candidates", ask.candidates}}
           .dump(-1, ' ', false, json::error_handler_t::replace));
}

// The executor undid work (docs/backends.md, `retract`): which operators, which it still counts
// as running, and its world state fact by fact, for the program to make its world agree.
void ProcessBackend::retract(const exec::Retraction& r) {
  if (lost_) return;
  json state = json::object();
  for (std::size_t f = 0; f < r.state.size() && f < r.plan.facts.size(); ++f) {
    state[r.plan.facts[f]] = r.plan.values[static_cast<std::size_t>(r.state[f])];
  }
  send(json{{"type", "retract"}, {"ops", r.ops}, {"running", r.running}, {"state", state}}.dump());
}

void ProcessBackend::lose(const std::string& message) {
  std::lock_guard lock(mutex_);
  lose_locked(message);
}

void ProcessBackend::lose_locked(const std::string& message) {
  if (lost_.exchange(true)) return;
  outbox_.clear();
  close_input_ = true;
  wake();
  loop_->post(exec::backend_lost("process backend: " + message));
  changed_.notify_all();
}

void ProcessBackend::handle_line(std::string_view line) {
  int number = ++messages_;
  DecodedMessage d = decode_backend_message(line, *plan_, [&] {
    std::lock_guard lock(mutex_);
    return op_count_;
  }());
  std::string where = "message " + std::to_string(number) + ": ";
  std::unique_lock lock(mutex_);
  if (lost_) return;
  if (!d) {
    lose_locked(where + d.error);
    return;
  }
  const BackendMessage& m = *d.message;
  if (m.kind == BackendMessage::Kind::ready) {
    if (ready_) {
      lose_locked(where + "a second {\"type\":\"ready\"}; the process says ready once");
      return;
    }
    ready_ = true;
    changed_.notify_all();
    return;
  }
  if (!ready_) {
    lose_locked(where + "expected {\"type\":\"ready\"} first, got " + process_excerpt(line));
    return;
  }
  if (m.kind == BackendMessage::Kind::done && unreleased_.erase({m.op, m.attempt}) && m.ok) {
    lose_locked(where + "operator " + std::to_string(m.op) + " attempt " +
                std::to_string(m.attempt) +
                " is a pass, done before the person's release: a pass waits at the pass pose "
                "for {\"type\":\"release\"} and answers done after it (docs/backends.md)");
    return;
  }
  lock.unlock();
  if (m.kind == BackendMessage::Kind::done) {
    loop_->post(exec::completion(m.op, m.attempt, m.ok, m.reason));
  } else {
    loop_->post(exec::world_event(m.world));
  }
}

bool ProcessBackend::read_available() {
  char chunk[1 << 16];
  for (int round = 0; round < 64; ++round) {
    ssize_t n = ::read(from_child_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;  // EAGAIN: nothing more for now
    if (n == 0) {
      std::lock_guard lock(mutex_);
      stdout_closed_ = true;
      if (!exited_ && pending_loss_.empty()) {
        pending_loss_ = "the process closed its stdout but is still running";
        pending_since_ = process_clock();
      }
      return false;
    }
    if (lost_) continue;  // read and dropped, so that the program is not blocked on us
    buffer_.append(chunk, static_cast<std::size_t>(n));
    // Each byte is looked at once: `scanned_` is where the search for a newline goes on.
    std::size_t begin = 0;
    while (!lost_) {
      std::size_t nl = buffer_.find('\n', scanned_);
      if (nl == std::string::npos) {
        scanned_ = buffer_.size();
        break;
      }
      if (nl - begin > options_.max_line) {
        scanned_ = nl;
        break;
      }
      if (nl > begin) handle_line(std::string_view(buffer_).substr(begin, nl - begin));
      begin = nl + 1;
      scanned_ = begin;
    }
    if (lost_) {
      buffer_.clear();
      scanned_ = 0;
      continue;
    }
    buffer_.erase(0, begin);
    scanned_ -= begin;
    if (buffer_.size() > options_.max_line) {
      lose("message " + std::to_string(messages_ + 1) + ": longer than " +
           std::to_string(options_.max_line) +
           " bytes (a message is one line of at most that many bytes)");
      buffer_.clear();
      scanned_ = 0;
    }
  }
  return true;
}

void ProcessBackend::write_available() {
  std::lock_guard lock(mutex_);
  while (!outbox_.empty() && to_child_ >= 0) {
    ssize_t n = ::write(to_child_, outbox_.data(), outbox_.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n < 0) {
      // EPIPE: nobody reads its stdin any more.
      outbox_.clear();
      ::close(to_child_);
      to_child_ = -1;
      if (!exited_ && pending_loss_.empty() && !closed_) {
        pending_loss_ = "the process closed its stdin";
        pending_since_ = process_clock();
      }
      return;
    }
    outbox_.erase(0, static_cast<std::size_t>(n));
  }
}

void ProcessBackend::note_exit(int code, int signal) {
  std::lock_guard lock(mutex_);
  exit_text_ = signal > 0 ? "the process was killed by signal " + std::to_string(signal)
                          : "the process exited with status " + std::to_string(code);
  exited_ = true;
  pending_loss_.clear();
  changed_.notify_all();
  if (lost_ || closed_) return;
  std::string message = exit_text_;
  if (!ready_) message += " before it said {\"type\":\"ready\"}";
  if (!buffer_.empty()) {
    message += ", after an unfinished message of " + std::to_string(buffer_.size()) +
               " bytes (no newline): " + process_excerpt(buffer_);
  }
  if (!stdout_closed_) message += "; a process it started still holds its stdout";
  lose_locked(message);
}

void ProcessBackend::io_loop() {
  for (;;) {
    pollfd fds[4];
    nfds_t n = 0;
    int read_at = -1, write_at = -1;
    int timeout_ms = -1;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      if (close_input_ && outbox_.empty() && to_child_ >= 0) {
        ::close(to_child_);
        to_child_ = -1;
      }
      if (!pending_loss_.empty()) {
        exec::Micros left = pending_since_ + kSettle - process_clock();
        if (left <= 0) {
          std::string message = pending_loss_;
          pending_loss_.clear();
          lose_locked(message);
        } else {
          timeout_ms = static_cast<int>(left / 1000) + 1;
        }
      }
      if (!exited_ && pidfd_ < 0) timeout_ms = timeout_ms < 0 ? 50 : std::min(timeout_ms, 50);
      fds[n++] = {wake_read_, POLLIN, 0};
      if (!stdout_closed_) {
        read_at = static_cast<int>(n);
        fds[n++] = {from_child_, POLLIN, 0};
      }
      if (!outbox_.empty() && to_child_ >= 0) {
        write_at = static_cast<int>(n);
        fds[n++] = {to_child_, POLLOUT, 0};
      }
      if (!exited_ && pidfd_ >= 0) fds[n++] = {pidfd_, POLLIN, 0};
    }
    int ready = ::poll(fds, n, timeout_ms);
    if (ready < 0 && errno != EINTR) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (fds[0].revents & POLLIN) {
      char drain[64];
      while (::read(wake_read_, drain, sizeof drain) > 0) {
      }
    }
    if (read_at >= 0 && fds[read_at].revents != 0) read_available();
    if (write_at >= 0 && fds[write_at].revents != 0) write_available();
    bool exited;
    {
      std::lock_guard lock(mutex_);
      exited = exited_;
    }
    if (!exited) {
      siginfo_t info{};
      if (waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
          info.si_pid == pid_) {
        // What it wrote before it ended is read first: its last messages count. (Bounded: a
        // process it started may go on writing.)
        for (int i = 0; i < 16 && !stdout_closed_ && read_available(); ++i) {
        }
        bool by_signal = info.si_code == CLD_KILLED || info.si_code == CLD_DUMPED;
        note_exit(by_signal ? 0 : info.si_status, by_signal ? info.si_status : 0);
      }
    }
  }
}

void ProcessBackend::close() {
  if (closed_.exchange(true)) return;
  if (pid_ > 0) {
    std::unique_lock lock(mutex_);
    if (!lost_ && ready_) outbox_ += "{\"type\":\"shutdown\"}\n";
    close_input_ = true;
    wake();
    changed_.wait_until(
        lock, std::chrono::steady_clock::now() + std::chrono::microseconds(options_.kill_grace),
        [&] { return exited_; });
    lock.unlock();
    // The program and whatever it started and left running.
    kill(-pid_, SIGKILL);
    kill(pid_, SIGKILL);
  }
  stopping_ = true;
  wake();
  if (io_.joinable()) io_.join();
  if (pid_ > 0) {
    while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
  }
  for (int* fd : {&to_child_, &from_child_, &wake_read_, &wake_write_, &pidfd_}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

}  // namespace coplan::backends
