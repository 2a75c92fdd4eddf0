#include "runtime/executor/trace.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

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

std::string Trace::save(const std::string& path) const {
  return write_file_atomic(path, text_);
}

}  // namespace coplan::exec
