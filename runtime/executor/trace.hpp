// The run trace: JSON lines, one event per line (schema in docs/trace.md). Lines are built
// directly as text (fixed key order, integers and shortest decimal forms) so that equal runs
// give byte-identical traces. The trace is kept in memory and written atomically at the end.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/executor/file_io.hpp"
#include "runtime/executor/plan.hpp"

namespace coplan::exec {

class TraceLine {
 public:
  TraceLine(Micros t, std::string_view event);
  TraceLine& num(std::string_view key, std::int64_t value);
  TraceLine& real(std::string_view key, double value);
  TraceLine& seconds(std::string_view key, Micros value);
  TraceLine& str(std::string_view key, std::string_view value);
  TraceLine& flag(std::string_view key, bool value);
  TraceLine& strs(std::string_view key, const std::vector<std::string>& values);
  TraceLine& raw(std::string_view key, std::string_view json);  // an already-encoded JSON value
  std::string finish() &&;

 private:
  void key(std::string_view k);
  std::string text_;
};

void append_json_string(std::string& out, std::string_view s);
std::string format_seconds(Micros us);  // 12500000 -> "12.5"

// A file a run depended on, as the run header records it (docs/trace.md, "Inputs"): what it was
// for, its path and a digest of its contents, so that a replay can say which input changed.
struct RunInput {
  std::string role;    // "task", "plan", "fault script", "scene", "human model", "model"
  std::string path;    // absolute
  std::string digest;  // content_digest(), or "absent" when there was no such file
};

// 64-bit FNV-1a (offset basis 14695981039346656037, prime 1099511628211) over the bytes.
std::uint64_t fnv1a64(std::string_view bytes);
// "fnv1a64:" and the 16 hex digits of fnv1a64(bytes).
std::string content_digest(std::string_view bytes);
// The input as it is on disk now (the path made absolute; "absent" when it cannot be read).
RunInput digest_input(std::string role, const std::string& path);
// The header's "inputs" value (a JSON array of {role, path, digest}) and back.
std::string inputs_json(const std::vector<RunInput>& inputs);
std::vector<RunInput> inputs_from_json(std::string_view json, std::string& error);
// For every recorded input whose file differs now: "scene /x/stool.json changed since the run
// (digest now fnv1a64:...); the run used fnv1a64:..." (or "... no longer exists").
std::vector<std::string> changed_inputs(const std::vector<RunInput>& recorded);

class Trace {
 public:
  void add(TraceLine line);
  void set_enabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }
  void set_echo(std::ostream* out) { echo_ = out; }  // also print each line as it is added
  // Also hands each line (JSON text with its newline) to `listener` as it is added.
  void set_listener(std::function<void(std::string_view)> listener) {
    listener_ = std::move(listener);
  }
  const std::string& text() const { return text_; }
  std::size_t lines() const { return lines_; }
  // Temporary file in the same directory, flushed and renamed over `path`. "" or an error.
  std::string save(const std::string& path) const;

 private:
  std::string text_;
  std::size_t lines_ = 0;
  bool enabled_ = true;
  std::ostream* echo_ = nullptr;
  std::function<void(std::string_view)> listener_;
};

}  // namespace coplan::exec
