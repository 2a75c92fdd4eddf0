#include "runtime/executor/trace.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace coplan::exec {

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

std::string format_seconds(Micros us) {
  std::string out = us < 0 ? "-" : "";
  if (us < 0) us = -us;
  out += std::to_string(us / 1'000'000);
  Micros frac = us % 1'000'000;
  if (frac == 0) return out;
  char buf[8];
  std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(frac));
  std::string digits(buf);
  while (digits.back() == '0') digits.pop_back();
  return out + "." + digits;
}

TraceLine::TraceLine(Micros t, std::string_view event) {
  text_.reserve(128);
  text_ = "{\"t\":" + format_seconds(t) + ",\"event\":";
  append_json_string(text_, event);
}

void TraceLine::key(std::string_view k) {
  text_ += ',';
  append_json_string(text_, k);
  text_ += ':';
}

TraceLine& TraceLine::num(std::string_view k, std::int64_t value) {
  key(k);
  text_ += std::to_string(value);
  return *this;
}

TraceLine& TraceLine::real(std::string_view k, double value) {
  key(k);
  if (!std::isfinite(value)) value = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", value);
  text_ += buf;
  return *this;
}

TraceLine& TraceLine::seconds(std::string_view k, Micros value) {
  key(k);
  text_ += format_seconds(value);
  return *this;
}

TraceLine& TraceLine::str(std::string_view k, std::string_view value) {
  key(k);
  append_json_string(text_, value);
  return *this;
}

TraceLine& TraceLine::flag(std::string_view k, bool value) {
  key(k);
  text_ += value ? "true" : "false";
  return *this;
}

TraceLine& TraceLine::strs(std::string_view k, const std::vector<std::string>& values) {
  key(k);
  text_ += '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) text_ += ',';
    append_json_string(text_, values[i]);
  }
  text_ += ']';
  return *this;
}

TraceLine& TraceLine::raw(std::string_view k, std::string_view json) {
  key(k);
  text_ += json;
  return *this;
}

std::string TraceLine::finish() && {
  text_ += "}\n";
  return std::move(text_);
}

void Trace::add(TraceLine line) {
  if (!enabled_) return;
  std::string text = std::move(line).finish();
  if (echo_) *echo_ << text << std::flush;
  if (listener_) listener_(text);
  text_ += text;
  ++lines_;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ULL;
  for (char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string content_digest(std::string_view bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx",
                static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

RunInput digest_input(std::string role, const std::string& path) {
  std::error_code ec;
  std::filesystem::path abs = std::filesystem::absolute(path, ec);
  RunInput in{std::move(role), (ec ? std::filesystem::path(path) : abs).lexically_normal().string(),
              "absent"};
  std::string error;
  if (std::filesystem::is_regular_file(in.path, ec)) {
    if (auto text = read_text_file(in.path, error)) in.digest = content_digest(*text);
  }
  return in;
}

std::string inputs_json(const std::vector<RunInput>& inputs) {
  nlohmann::json a = nlohmann::json::array();
  for (const RunInput& i : inputs) {
    a.push_back({{"role", i.role}, {"path", i.path}, {"digest", i.digest}});
  }
  return a.dump();
}

std::vector<RunInput> inputs_from_json(std::string_view text, std::string& error) {
  std::vector<RunInput> out;
  nlohmann::json a = nlohmann::json::parse(text, nullptr, false);
  if (!a.is_array()) {
    error = "inputs: expected a list of {role, path, digest}";
    return out;
  }
  for (const nlohmann::json& i : a) {
    if (!i.is_object() || !i.contains("path") || !i["path"].is_string() || !i.contains("digest") ||
        !i["digest"].is_string()) {
      error = "inputs: expected a list of {role, path, digest}";
      return {};
    }
    out.push_back(
        {i.value("role", ""), i["path"].get<std::string>(), i["digest"].get<std::string>()});
  }
  return out;
}

std::vector<std::string> changed_inputs(const std::vector<RunInput>& recorded) {
  std::vector<std::string> out;
  for (const RunInput& r : recorded) {
    RunInput now = digest_input(r.role, r.path);
    if (now.digest == r.digest) continue;
    std::string what = r.role + " " + r.path;
    if (now.digest == "absent") {
      out.push_back(what + " no longer exists; the run used " + r.digest);
    } else if (r.digest == "absent") {
      out.push_back(what + " exists now (digest " + now.digest + "); the run had no such file");
    } else {
      out.push_back(what + " changed since the run (digest now " + now.digest + "); the run used " +
                    r.digest);
    }
  }
  return out;
}

std::string Trace::save(const std::string& path) const {
  return write_file_atomic(path, text_);
}

}  // namespace coplan::exec
